#include "form/curvature.hpp"

#include <algorithm>

namespace form {

bool is_usable(const Scan& scan, int index, const Config& config) {
  const size_t i = static_cast<size_t>(index);
  if (scan.valid[i] == 0) return false;
  const Eigen::Vector3d p = scan.points[i].cast<double>();
  if (!p.allFinite()) return false;
  const double r2 = p.squaredNorm();
  return r2 >= config.min_range * config.min_range && r2 <= config.max_range * config.max_range;
}

void compute_row_validity(const Scan& scan, int row, const Config& config, std::span<std::uint8_t> usable,
                          std::span<std::uint8_t> planar_valid, std::span<std::uint8_t> point_valid) {
  const int cols = scan.cols;
  const int n = config.neighbor_points;
  const int base = scan.index(row, 0);
  for (int c = 0; c < cols; ++c) usable[c] = is_usable(scan, base + c, config) ? 1 : 0;
  std::fill(planar_valid.begin(), planar_valid.end(), std::uint8_t{0});
  std::fill(point_valid.begin(), point_valid.end(), std::uint8_t{0});
  // Sweep k over the row; once k = c + N is reached, the window [c-N, c+N] is known.
  int last_unusable = -1;
  for (int k = 0; k < cols; ++k) {
    if (!usable[k]) last_unusable = k;
    const int c = k - n;
    if (c < n) continue;  // also keeps c <= cols - 1 - N, since k <= cols - 1
    planar_valid[c] = last_unusable < c - n ? 1 : 0;
    point_valid[c] = usable[c];
  }
}

namespace {
Eigen::Vector3d loam_sum(const Scan& scan, int row, int col, int n) {
  const Eigen::Vector3d p = scan.at(row, col).cast<double>();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int j = 1; j <= n; ++j) {
    sum += scan.at(row, col + j).cast<double>() + scan.at(row, col - j).cast<double>();
  }
  return sum - 2.0 * n * p;
}
}  // namespace

double curvature(const Scan& scan, int row, int col, int n) { return loam_sum(scan, row, col, n).norm() / n; }

double planar_score(const Scan& scan, int row, int col, int n) {
  return loam_sum(scan, row, col, n).squaredNorm();
}

}  // namespace form
