#include "form/scan.hpp"

#include <cmath>
#include <string>

#include "form/error.hpp"

namespace form {

Scan make_scan(int rows, int cols, std::vector<Eigen::Vector3f> points, std::vector<float> times) {
  if (rows <= 0 || cols <= 0) {
    throw Error("scan has an empty grid (" + std::to_string(rows) + " x " + std::to_string(cols) + ")");
  }
  const size_t n = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  if (points.size() != n) {
    throw Error("scan has " + std::to_string(points.size()) + " points, expected rows x cols = " +
                std::to_string(rows) + " x " + std::to_string(cols) + " = " + std::to_string(n));
  }
  if (!times.empty() && times.size() != n) {
    throw Error("scan has " + std::to_string(times.size()) + " point times, expected " + std::to_string(n));
  }
  Scan scan;
  scan.rows = rows;
  scan.cols = cols;
  scan.points = std::move(points);
  scan.times = std::move(times);
  scan.valid.resize(n);
  size_t num_valid = 0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = scan.points[i];
    const bool ok = p.allFinite() && !p.isZero(0.0f) && (scan.times.empty() || std::isfinite(scan.times[i]));
    scan.valid[i] = ok ? 1 : 0;
    num_valid += ok ? 1 : 0;
  }
  if (num_valid == 0) throw Error("scan has no valid point (all are NaN, infinite or zero)");
  return scan;
}

Scan make_scan(int rows, int cols, const float* xyz, const float* times) {
  if (rows <= 0 || cols <= 0) {
    throw Error("scan has an empty grid (" + std::to_string(rows) + " x " + std::to_string(cols) + ")");
  }
  if (xyz == nullptr) throw Error("scan buffer is null");
  const size_t n = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  std::vector<Eigen::Vector3f> points(n);
  for (size_t i = 0; i < n; ++i) points[i] = Eigen::Vector3f(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  std::vector<float> t;
  if (times != nullptr) t.assign(times, times + n);
  return make_scan(rows, cols, std::move(points), std::move(t));
}

int count_valid(const Scan& scan) {
  int n = 0;
  for (auto v : scan.valid) n += v ? 1 : 0;
  return n;
}

}  // namespace form
