#pragma once
// Pose covariance files, the companions of poses_*.tum (one row per trajectory row):
//
//   stamp,c00,c01,c02,c03,c04,c05,c11,c12,...,c55
//
// a CSV header line, then the stamp [s] (as in the TUM file) and the 21 upper-triangle
// entries of the symmetric 6x6 covariance, row by row. Order and frame are those of
// form::Estimator::current_covariance(): [rotation (rad) about the pose's sensor axes;
// position (m) in those axes]. Numbers are the shortest text that reads back exactly.
#include <fstream>
#include <string>
#include <vector>

#include "form/lie.hpp"

namespace form::io {

struct StampedCovariance {
  double stamp = 0.0;
  Matrix6d covariance = Matrix6d::Zero();
};

// Writes the header on creation; every row is flushed (a cut file stays valid).
class CovarianceWriter {
 public:
  explicit CovarianceWriter(const std::string& path);
  void write(double stamp, const Matrix6d& covariance);

 private:
  std::string path_;
  std::ofstream file_;
};

// Throws form::Error naming the file and line on a malformed row.
std::vector<StampedCovariance> read_covariances(const std::string& path);

}  // namespace form::io
