#include "form/factors.hpp"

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
