#include "form/factors.hpp"

#include <cmath>

namespace form {

namespace {

// Residual rows stacked in a fixed-size block and folded into (H, g) with one matrix
// product per block: far faster than a rank-1 update per residual, and allocation-free.
// Only H's upper triangle is written. `cost`, when not null, receives 0.5 w |r|^2 per
// block (the plain linearization; the robust one sums rho per residual instead).
template <int kCols>
struct RowStack {
  static constexpr int kRows = 96;
  Eigen::Matrix<double, kRows, kCols> J;
  Eigen::Matrix<double, kRows, 1> r;
  int rows = 0;

  template <class MatH, class VecG>
  void fold(MatH& H, VecG& g, double weight, double* cost) {
    if (rows == 0) return;
    const auto Jb = J.topRows(rows);
    const auto rb = r.head(rows);
    H.template selfadjointView<Eigen::Upper>().rankUpdate(Jb.transpose(), weight);
    g.noalias() += weight * Jb.transpose() * rb;
    if (cost != nullptr) *cost += 0.5 * weight * rb.squaredNorm();
    rows = 0;
  }
};

// One accumulation for the plain and the robust linearization. The planar rows carry only
// J_q (6 columns), from T = X_m^-1 X_q, and their 6x6 sums are mapped to the pair's 12x12
// terms once with relative_adjoint (4x fewer products than 12-column rows); the point rows,
// whose world-frame residual also depends on X_m itself, keep 12 columns. Robust: the rows
// of J and r are scaled by sqrt(rho'(s)) before the fold, so H = sum w rho' J^T J and
// g = sum w rho' J^T r, and the cost is summed from rho directly. Plain: the scale is
// exactly 1 and the cost is folded per block.
template <bool kRobust>
PairLinearization accumulate_pair(std::span<const Match> planar, std::span<const Match> point, const Features& query,
                                  const Features& map, const Pose& Xq, const Pose& Xm, double planar_weight,
                                  double point_weight, const RobustLoss& loss) {
  PairLinearization out;
  double* const folded_cost = kRobust ? nullptr : &out.cost;
  // sqrt of the IRLS weight of a residual with squared whitened norm s (and its cost).
  auto row_scale = [&](double s, double scale) {
    if constexpr (!kRobust) {
      return 1.0;
    } else {
      out.cost += 0.5 * robust_rho(loss.kernel, s, scale);
      return std::sqrt(robust_weight(loss.kernel, s, scale));
    }
  };

  if (!planar.empty()) {
    RowStack<6> stack;
    Matrix6d Hq = Matrix6d::Zero();
    Vector6d gq = Vector6d::Zero();
    Row6 Jq;
    const Pose T = Xm.inverse() * Xq;
    for (size_t i = 0; i < planar.size(); ++i) {
      prefetch_ahead(planar, i, query, map);
      const Match& m = planar[i];
      const double res = planar_residual_relative(T, query.planar_points[m.query], map.planar_points[m.map],
                                                  map.planar_normals[m.map], &Jq);
      const double sw = row_scale(planar_weight * res * res, loss.planar_scale);
      stack.r[stack.rows] = sw * res;
      stack.J.row(stack.rows) = sw * Jq;
      if (++stack.rows == stack.kRows) stack.fold(Hq, gq, planar_weight, folded_cost);
    }
    stack.fold(Hq, gq, planar_weight, folded_cost);
    Hq.triangularView<Eigen::StrictlyLower>() = Hq.transpose();
    // J = J_q [I, -A]: H = [Hq, -Hq A; -A^T Hq, A^T Hq A], g = [gq; -A^T gq].
    const Matrix6d A = relative_adjoint(T);
    const Matrix6d HqA = Hq * A;
    out.H.topLeftCorner<6, 6>() = Hq;
    out.H.topRightCorner<6, 6>() = -HqA;
    out.H.bottomRightCorner<6, 6>() = A.transpose() * HqA;
    out.g.head<6>() = gq;
    out.g.tail<6>() = -A.transpose() * gq;
  }

  if (!point.empty()) {
    RowStack<12> stack;
    Matrix36 Jq3, Jm3;
    for (const Match& m : point) {
      if (stack.rows + 3 > stack.kRows) stack.fold(out.H, out.g, point_weight, folded_cost);
      const Eigen::Vector3d res =
          point_residual(Xq, Xm, query.point_points[m.query], map.point_points[m.map], &Jq3, &Jm3);
      const double sw = row_scale(point_weight * res.squaredNorm(), loss.point_scale);
      stack.r.segment<3>(stack.rows) = sw * res;
      stack.J.block<3, 6>(stack.rows, 0) = sw * Jq3;
      stack.J.block<3, 6>(stack.rows, 6) = sw * Jm3;
      stack.rows += 3;
    }
    stack.fold(out.H, out.g, point_weight, folded_cost);
  }
  out.H.triangularView<Eigen::StrictlyLower>() = out.H.transpose();
  return out;
}

}  // namespace

PairLinearization linearize_pair(std::span<const Match> planar, std::span<const Match> point,
                                 const Features& query, const Features& map, const Pose& Xq, const Pose& Xm,
                                 double planar_weight, double point_weight) {
  return accumulate_pair<false>(planar, point, query, map, Xq, Xm, planar_weight, point_weight, RobustLoss{});
}

double pair_cost(std::span<const Match> planar, std::span<const Match> point, const Features& query,
                 const Features& map, const Pose& Xq, const Pose& Xm, double planar_weight, double point_weight) {
  double cost = 0.0;
  const Pose T = Xm.inverse() * Xq;
  for (size_t i = 0; i < planar.size(); ++i) {
    prefetch_ahead(planar, i, query, map);
    const Match& m = planar[i];
    const double r = planar_residual_relative(T, query.planar_points[m.query], map.planar_points[m.map],
                                              map.planar_normals[m.map]);
    cost += 0.5 * planar_weight * r * r;
  }
  for (const Match& m : point) {
    cost += 0.5 * point_weight * point_residual(Xq, Xm, query.point_points[m.query], map.point_points[m.map]).squaredNorm();
  }
  return cost;
}

// Robust variants: without an active kernel they are the plain functions.
PairLinearization linearize_pair(std::span<const Match> planar, std::span<const Match> point,
                                 const Features& query, const Features& map, const Pose& Xq, const Pose& Xm,
                                 double planar_weight, double point_weight, const RobustLoss& loss) {
  if (!loss.active()) return linearize_pair(planar, point, query, map, Xq, Xm, planar_weight, point_weight);
  return accumulate_pair<true>(planar, point, query, map, Xq, Xm, planar_weight, point_weight, loss);
}

double pair_cost(std::span<const Match> planar, std::span<const Match> point, const Features& query,
                 const Features& map, const Pose& Xq, const Pose& Xm, double planar_weight, double point_weight,
                 const RobustLoss& loss) {
  if (!loss.active()) return pair_cost(planar, point, query, map, Xq, Xm, planar_weight, point_weight);
  double cost = 0.0;
  const Pose T = Xm.inverse() * Xq;
  for (size_t i = 0; i < planar.size(); ++i) {
    prefetch_ahead(planar, i, query, map);
    const Match& m = planar[i];
    const double r = planar_residual_relative(T, query.planar_points[m.query], map.planar_points[m.map],
                                              map.planar_normals[m.map]);
    cost += 0.5 * robust_rho(loss.kernel, planar_weight * r * r, loss.planar_scale);
  }
  for (const Match& m : point) {
    const double s =
        point_weight * point_residual(Xq, Xm, query.point_points[m.query], map.point_points[m.map]).squaredNorm();
    cost += 0.5 * robust_rho(loss.kernel, s, loss.point_scale);
  }
  return cost;
}

void append_whitened_residuals(const PairFactor& f, const Features& query, const Features& map, const Pose& Xq,
                               const Pose& Xm, double planar_sigma, double point_sigma, std::vector<double>& planar,
                               std::vector<double>& point) {
  for (size_t i = 0; i < f.planar.size(); ++i) {
    prefetch_ahead(f.planar, i, query, map);
    const Match& m = f.planar[i];
    const double r = planar_residual(Xq, Xm, query.planar_points[m.query], map.planar_points[m.map],
                                     map.planar_normals[m.map]);
    planar.push_back(std::abs(r) / planar_sigma);
  }
  for (const Match& m : f.point) {
    point.push_back(point_residual(Xq, Xm, query.point_points[m.query], map.point_points[m.map]).norm() / point_sigma);
  }
}

}  // namespace form
