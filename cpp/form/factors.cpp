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
                                 double weight) {
  PairLinearization out;
  // Accumulate J^T J in a 12x12 upper triangle per residual; the pair has thousands of
  // residuals but a fixed, tiny output, so this stays allocation-free.
  Eigen::Matrix<double, 1, 12> J;
  Row6 Jq, Jm;
  for (const Match& m : planar) {
    const double r = planar_residual(Xq, Xm, query.planar_points[m.query], map.planar_points[m.map],
                                     map.planar_normals[m.map], &Jq, &Jm);
    J << Jq, Jm;
    out.H.selfadjointView<Eigen::Upper>().rankUpdate(J.transpose(), weight);
    out.g.noalias() += weight * r * J.transpose();
    out.cost += 0.5 * weight * r * r;
  }
  Eigen::Matrix<double, 3, 12> J3;
  Matrix36 Jq3, Jm3;
  for (const Match& m : point) {
    const Eigen::Vector3d r = point_residual(Xq, Xm, query.point_points[m.query], map.point_points[m.map], &Jq3, &Jm3);
    J3 << Jq3, Jm3;
    out.H.selfadjointView<Eigen::Upper>().rankUpdate(J3.transpose(), weight);
    out.g.noalias() += weight * J3.transpose() * r;
    out.cost += 0.5 * weight * r.squaredNorm();
  }
  out.H.triangularView<Eigen::StrictlyLower>() = out.H.transpose();
  return out;
}

double pair_cost(std::span<const Match> planar, std::span<const Match> point, const Features& query,
                 const Features& map, const Pose& Xq, const Pose& Xm, double weight) {
  double cost = 0.0;
  for (const Match& m : planar) {
    const double r = planar_residual(Xq, Xm, query.planar_points[m.query], map.planar_points[m.map],
                                     map.planar_normals[m.map]);
    cost += 0.5 * weight * r * r;
  }
  for (const Match& m : point) {
    cost += 0.5 * weight * point_residual(Xq, Xm, query.point_points[m.query], map.point_points[m.map]).squaredNorm();
  }
  return cost;
}

}  // namespace form
