#include "form/factors.hpp"

namespace form {

double planar_residual(const Pose& Xq, const Pose& Xm, const Eigen::Vector3d& pq, const Eigen::Vector3d& pm,
                       const Eigen::Vector3d& nm, Row6* Jq, Row6* Jm) {
  const Eigen::Vector3d nw = Xm.linear() * nm;
  const Eigen::Vector3d d = Xq * pq - Xm * pm;
  if (Jq != nullptr) {
    const Eigen::Vector3d nq = Xq.linear().transpose() * nw;  // normal in the query frame
    Jq->head<3>() = pq.cross(nq).transpose();
    Jq->tail<3>() = nq.transpose();
  }
  if (Jm != nullptr) {
    // The map point and its normal both move with X_m; together the rotation part
    // reduces to n x (query point expressed in the map frame).
    const Eigen::Vector3d pqm = pm + Xm.linear().transpose() * d;
    Jm->head<3>() = nm.cross(pqm).transpose();
    Jm->tail<3>() = -nm.transpose();
  }
  return nw.dot(d);
}

Eigen::Vector3d point_residual(const Pose& Xq, const Pose& Xm, const Eigen::Vector3d& pq, const Eigen::Vector3d& pm,
                               Matrix36* Jq, Matrix36* Jm) {
  if (Jq != nullptr) {
    Jq->leftCols<3>() = -Xq.linear() * skew(pq);
    Jq->rightCols<3>() = Xq.linear();
  }
  if (Jm != nullptr) {
    Jm->leftCols<3>() = Xm.linear() * skew(pm);
    Jm->rightCols<3>() = -Xm.linear();
  }
  return Xq * pq - Xm * pm;
}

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
