#include "form/curvature.hpp"

#include <algorithm>
#include <limits>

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
  const int max_broken = config.max_invalid_neighbor_pairs;
  for (int c = n; c < cols - n; ++c) {
    point_valid[c] = usable[c];
    if (!usable[c] || !usable[c - 1] || !usable[c + 1]) continue;
    int broken = 0;
    for (int j = 2; j <= n; ++j) broken += (usable[c - j] & usable[c + j]) ^ 1;
    planar_valid[c] = broken <= max_broken ? 1 : 0;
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

double planar_score(const Scan& scan, int row, int col, int n, std::span<const std::uint8_t> usable) {
  const Eigen::Vector3d p = scan.at(row, col).cast<double>();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int pairs = 0;
  for (int j = 1; j <= n; ++j) {
    if (!usable[static_cast<size_t>(col - j)] || !usable[static_cast<size_t>(col + j)]) continue;
    sum += scan.at(row, col + j).cast<double>() + scan.at(row, col - j).cast<double>();
    ++pairs;
  }
  if (pairs == 0) return std::numeric_limits<double>::infinity();  // never planar
  // The mean pair term times N keeps the unit of planar_threshold (and the same bits
  // as the full sum when every pair is intact).
  const Eigen::Vector3d s = sum - 2.0 * pairs * p;
  return (pairs == n ? s : s * (static_cast<double>(n) / pairs)).squaredNorm();
}

}  // namespace form
