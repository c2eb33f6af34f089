#pragma once
// Keypoints of one scan, in that scan's own (sensor) frame.
#include <Eigen/Core>
#include <vector>

#include "form/config.hpp"
#include "form/scan.hpp"

namespace form {

struct Features {
  std::vector<Eigen::Vector3d> planar_points;
  std::vector<Eigen::Vector3d> planar_normals;  // unit, pointing towards the sensor
  std::vector<Eigen::Vector3d> point_points;
  std::vector<int> planar_index;  // grid index (row * cols + col) of each planar feature
  std::vector<int> point_index;   // grid index of each point feature

  size_t size() const { return planar_points.size() + point_points.size(); }
};

// Sec. III-A: planar features (low curvature, with normals from the scan alone) and
// point features where planar ones are absent.
Features extract_features(const Scan& scan, const Config& config);

// Where extraction spent its time [ms]: validity, curvature and selection, then the
// normals of the planar candidates.
struct ExtractTimes {
  double ms_select = 0.0;
  double ms_normals = 0.0;
};
// The same, also filling `times` when it is not null.
Features extract_features(const Scan& scan, const Config& config, ExtractTimes* times);

}  // namespace form
