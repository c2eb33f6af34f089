#pragma once
// Writes map and keypoint clouds as binary PLY: x, y, z (float), scan (int), type
// (uchar: 0 planar, 1 point), readable by common viewers (CloudCompare, MeshLab, Open3D).
#include <string>
#include <vector>

#include "form/estimator.hpp"

namespace form::io {

void write_map_ply(const std::string& path, const std::vector<form::MapPoint>& points);

}  // namespace form::io
