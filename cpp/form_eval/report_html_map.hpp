#pragma once
// Reading a run's map.ply (as written by form_io/map_writer: binary little-endian vertices
// with float x, y, z, int scan, uchar type) for the report's map preview.
#include <cstddef>
#include <string>
#include <vector>

#include "form/estimator.hpp"

namespace form::eval {

// Any binary_little_endian vertex element with x, y, z; `scan` and `type` are optional
// (0 / planar when absent). Properties may be of any PLY scalar type and in any order.
// Throws form::Error naming the file when it is not such a PLY or is cut short.
std::vector<form::MapPoint> read_map_ply(const std::string& path);

// Every k-th point, k = ceil(size / max_points), so at most max_points remain and the
// spatial spread is kept. max_points == 0 keeps everything.
std::vector<form::MapPoint> subsample(const std::vector<form::MapPoint>& points, std::size_t max_points);

}  // namespace form::eval
