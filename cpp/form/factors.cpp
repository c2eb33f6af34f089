#include "form/factors.hpp"

#include <cmath>

namespace form {

PairLinearization linearize_pair(std::span<const Match> planar, std::span<const Match> point,
                                 const Features& query, const Features& map, const Pose& Xq, const Pose& Xm,
                                 double planar_weight, double point_weight) {
  PairLinearization out;
  double weight = planar_weight;
  // Residual rows are stacked in a fixed-size block and folded into H with one
  // matrix product per block: far faster than a rank-1 update per residual, and
  // allocation-free.
  constexpr int kRows = 96;
  Eigen::Matrix<double, kRows, 12> J;
  Eigen::Matrix<double, kRows, 1> r;
  int rows = 0;
  auto fold = [&] {
    if (rows == 0) return;
    const auto Jb = J.topRows(rows);
    const auto rb = r.head(rows);
    out.H.selfadjointView<Eigen::Upper>().rankUpdate(Jb.transpose(), weight);
    out.g.noalias() += weight * Jb.transpose() * rb;
    out.cost += 0.5 * weight * rb.squaredNorm();
    rows = 0;
  };
  Row6 Jq, Jm;
  for (const Match& m : planar) {
    r[rows] = planar_residual(Xq, Xm, query.planar_points[m.query], map.planar_points[m.map],
                              map.planar_normals[m.map], &Jq, &Jm);
    J.row(rows) << Jq, Jm;
    if (++rows == kRows) fold();
  }
  fold();
  weight = point_weight;
  Matrix36 Jq3, Jm3;
  for (const Match& m : point) {
    if (rows + 3 > kRows) fold();
    r.segment<3>(rows) = point_residual(Xq, Xm, query.point_points[m.query], map.point_points[m.map], &Jq3, &Jm3);
    J.block<3, 6>(rows, 0) = Jq3;
    J.block<3, 6>(rows, 6) = Jm3;
    rows += 3;
  }
  fold();
  out.H.triangularView<Eigen::StrictlyLower>() = out.H.transpose();
  return out;
}

double pair_cost(std::span<const Match> planar, std::span<const Match> point, const Features& query,
                 const Features& map, const Pose& Xq, const Pose& Xm, double planar_weight, double point_weight) {
  double cost = 0.0;
  for (const Match& m : planar) {
    const double r = planar_residual(Xq, Xm, query.planar_points[m.query], map.planar_points[m.map],
                                     map.planar_normals[m.map]);
    cost += 0.5 * planar_weight * r * r;
  }
  for (const Match& m : point) {
    cost += 0.5 * point_weight * point_residual(Xq, Xm, query.point_points[m.query], map.point_points[m.map]).squaredNorm();
  }
  return cost;
}

}  // namespace form

namespace form {

// Robust variants. Kept apart from the plain functions so the default (no kernel) path
// is untouched. The rows of J and r are scaled by sqrt(rho'(s)) before the fold, so
// H = sum w rho' J^T J and g = sum w rho' J^T r; the cost is summed from rho directly.
PairLinearization linearize_pair(std::span<const Match> planar, std::span<const Match> point,
                                 const Features& query, const Features& map, const Pose& Xq, const Pose& Xm,
                                 double planar_weight, double point_weight, const RobustLoss& loss) {
  if (!loss.active()) return linearize_pair(planar, point, query, map, Xq, Xm, planar_weight, point_weight);
  PairLinearization out;
  double weight = planar_weight;
  constexpr int kRows = 96;
  Eigen::Matrix<double, kRows, 12> J;
  Eigen::Matrix<double, kRows, 1> r;
  int rows = 0;
  auto fold = [&] {
    if (rows == 0) return;
    const auto Jb = J.topRows(rows);
    const auto rb = r.head(rows);
    out.H.selfadjointView<Eigen::Upper>().rankUpdate(Jb.transpose(), weight);
    out.g.noalias() += weight * Jb.transpose() * rb;
    rows = 0;
  };
  Row6 Jq, Jm;
  for (const Match& m : planar) {
    const double res = planar_residual(Xq, Xm, query.planar_points[m.query], map.planar_points[m.map],
                                       map.planar_normals[m.map], &Jq, &Jm);
    const double s = planar_weight * res * res;
    out.cost += 0.5 * robust_rho(loss.kernel, s, loss.planar_scale);
    const double sw = std::sqrt(robust_weight(loss.kernel, s, loss.planar_scale));
    r[rows] = sw * res;
    J.row(rows) << sw * Jq, sw * Jm;
    if (++rows == kRows) fold();
  }
  fold();
  weight = point_weight;
  Matrix36 Jq3, Jm3;
  for (const Match& m : point) {
    if (rows + 3 > kRows) fold();
    const Eigen::Vector3d res =
        point_residual(Xq, Xm, query.point_points[m.query], map.point_points[m.map], &Jq3, &Jm3);
    const double s = point_weight * res.squaredNorm();
    out.cost += 0.5 * robust_rho(loss.kernel, s, loss.point_scale);
    const double sw = std::sqrt(robust_weight(loss.kernel, s, loss.point_scale));
    r.segment<3>(rows) = sw * res;
    J.block<3, 6>(rows, 0) = sw * Jq3;
    J.block<3, 6>(rows, 6) = sw * Jm3;
    rows += 3;
  }
  fold();
  out.H.triangularView<Eigen::StrictlyLower>() = out.H.transpose();
  return out;
}

double pair_cost(std::span<const Match> planar, std::span<const Match> point, const Features& query,
                 const Features& map, const Pose& Xq, const Pose& Xm, double planar_weight, double point_weight,
                 const RobustLoss& loss) {
  if (!loss.active()) return pair_cost(planar, point, query, map, Xq, Xm, planar_weight, point_weight);
  double cost = 0.0;
  for (const Match& m : planar) {
    const double r = planar_residual(Xq, Xm, query.planar_points[m.query], map.planar_points[m.map],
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
  for (const Match& m : f.planar) {
    const double r = planar_residual(Xq, Xm, query.planar_points[m.query], map.planar_points[m.map],
                                     map.planar_normals[m.map]);
    planar.push_back(std::abs(r) / planar_sigma);
  }
  for (const Match& m : f.point) {
    point.push_back(point_residual(Xq, Xm, query.point_points[m.query], map.point_points[m.map]).norm() / point_sigma);
  }
}

}  // namespace form
