#include "form/normal_estimation.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace form {

std::optional<Eigen::Vector3d> normal_from_scatter(const Eigen::Matrix3d& sigma, int count, int min_points,
                                                   const Eigen::Vector3d& f) {
  if (count < min_points || !sigma.allFinite()) return std::nullopt;
  // Closed-form 3x3 solve (faster than the iterative one). Its eigenvalue error is
  // tiny relative to l2, far below the ratios tested next.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(sigma);
  if (solver.info() != Eigen::Success) return std::nullopt;
  const Eigen::Vector3d& l = solver.eigenvalues();  // ascending
  if (!(l(1) > 4.0 * l(0)) || !(l(1) > 1e-4 * l(2))) return std::nullopt;
  Eigen::Vector3d normal = solver.eigenvectors().col(0).normalized();
  if (normal.dot(f) > 0.0) normal = -normal;
  return normal;
}

namespace {

// Running Eq. (2) sum; only the 6 distinct entries of the symmetric matrix.
struct Neighbourhood {
  Eigen::Vector3d f;
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  int count = 0;

  void add(const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = p - f;
    xx += d.x() * d.x();
    xy += d.x() * d.y();
    xz += d.x() * d.z();
    yy += d.y() * d.y();
    yz += d.y() * d.z();
    zz += d.z() * d.z();
    ++count;
  }

  Eigen::Matrix3d sigma() const {
    Eigen::Matrix3d s;
    s << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return s;
  }
};

// Adds the row neighbours of `col`, walking outwards in both directions while the
// points are usable and closer than `radius` to `centre`.
void add_row_neighbours(const Scan& scan, std::span<const std::uint8_t> usable, int row, int col,
                        const Eigen::Vector3d& centre, const Config& config, Neighbourhood& hood) {
  const double r2 = config.radius * config.radius;
  const size_t base = static_cast<size_t>(scan.index(row, 0));
  const Eigen::Vector3f* points = scan.points.data() + base;
  const std::uint8_t* ok = usable.data() + base;
  const int n = config.neighbor_points;
  for (int c = col + 1; c <= std::min(col + n, scan.cols - 1) && ok[c]; ++c) {
    const Eigen::Vector3d p = points[c].cast<double>();
    if ((p - centre).squaredNorm() >= r2) break;
    hood.add(p);
  }
  for (int c = col - 1; c >= std::max(col - n, 0) && ok[c]; --c) {
    const Eigen::Vector3d p = points[c].cast<double>();
    if ((p - centre).squaredNorm() >= r2) break;
    hood.add(p);
  }
}

// Column of the nearest usable point to f on `row` within the search window and
// closer than `reach`, or -1. Distances in float: the points are float anyway and
// this loop is the widest part of normal estimation.
int nearest_on_row(const Scan& scan, std::span<const std::uint8_t> usable, int row, int col,
                   const Eigen::Vector3d& f, const Config& config, double reach) {
  int lo = 0;
  int hi = scan.cols - 1;
  if (config.normal_search_columns > 0) {
    lo = std::max(lo, col - config.normal_search_columns);
    hi = std::min(hi, col + config.normal_search_columns);
  }
  const Eigen::Vector3f ff = f.cast<float>();
  const size_t base = static_cast<size_t>(scan.index(row, 0));
  const Eigen::Vector3f* points = scan.points.data() + base;
  const std::uint8_t* ok = usable.data() + base;
  float best = static_cast<float>(reach * reach);
  int best_col = -1;
  for (int c = lo; c <= hi; ++c) {
    const float d2 = (points[c] - ff).squaredNorm();
    if (ok[c] && d2 < best) {  // d2 of an unusable (maybe NaN) point is never used
      best = d2;
      best_col = c;
    }
  }
  return best_col;
}

}  // namespace

std::optional<Eigen::Vector3d> estimate_normal(const Scan& scan, std::span<const std::uint8_t> usable, int row,
                                               int col, const Config& config) {
  Neighbourhood hood;
  hood.f = scan.at(row, col).cast<double>();
  add_row_neighbours(scan, usable, row, col, hood.f, config, hood);
  const double reach = config.normal_adjacent_reach * config.radius;
  bool adjacent = false;
  for (const int r : {row - 1, row + 1}) {
    if (r < 0 || r >= scan.rows) continue;
    const int qc = nearest_on_row(scan, usable, r, col, hood.f, config, reach);
    if (qc < 0) continue;
    adjacent = true;
    const Eigen::Vector3d q = scan.at(r, qc).cast<double>();
    hood.add(q);
    add_row_neighbours(scan, usable, r, qc, q, config, hood);
  }
  if (!adjacent) return std::nullopt;
  return normal_from_scatter(hood.sigma(), hood.count, config.min_points, hood.f);
}

}  // namespace form
