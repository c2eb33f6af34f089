#pragma once
// Sec. III-B, Eqs. (3) and (4): point-to-plane and point-to-point residuals between a
// keypoint of the query scan and its nearest map point from another window scan, with
// analytic Jacobians with respect to both poses (increments as in lie.hpp).
#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <vector>

#include "form/features.hpp"
#include "form/lie.hpp"
#include "form/robust_kernel.hpp"

namespace form {

// One correspondence: a keypoint of the query scan and a keypoint of the map scan, as
// indices into the two scans' Features (planar_* or point_* arrays by type).
struct Match {
  int query = 0;
  int map = 0;
};

// The map side's indices jump around the map scan, so the factor loops stalled on its
// loads (most of their time, measured with perf): they request the keypoints of the match
// kPrefetchAhead places ahead before they need them.
constexpr size_t kPrefetchAhead = 8;
inline void prefetch_planar(const Match& m, const Features& query, const Features& map) {
  __builtin_prefetch(query.planar_points.data() + m.query);
  __builtin_prefetch(query.planar_normals.data() + m.query);
  __builtin_prefetch(map.planar_points.data() + m.map);
  __builtin_prefetch(map.planar_normals.data() + m.map);
}
inline void prefetch_point(const Match& m, const Features& query, const Features& map) {
  __builtin_prefetch(query.point_points.data() + m.query);
  __builtin_prefetch(map.point_points.data() + m.map);
}
inline void prefetch_ahead(std::span<const Match> planar, size_t i, const Features& query, const Features& map) {
  if (i + kPrefetchAhead < planar.size()) prefetch_planar(planar[i + kPrefetchAhead], query, map);
}

// All correspondences from one scan (the query, matched when it was the newest scan)
// to one other window scan. One factor per scan pair, as in the paper's Fig. 3.
struct PairFactor {
  int query_scan = 0;
  int map_scan = 0;
  std::vector<Match> planar;
  std::vector<Match> point;
  int size() const { return static_cast<int>(planar.size() + point.size()); }
};

using Row6 = Eigen::Matrix<double, 1, 6>;
using Matrix36 = Eigen::Matrix<double, 3, 6>;

// Eq. (3): r = (R_m n_m)^T (X_q p_q - X_m p_m). Inline: called once per match.
inline double planar_residual(const Pose& Xq, const Pose& Xm, const Eigen::Vector3d& pq, const Eigen::Vector3d& pm,
                              const Eigen::Vector3d& nm, Row6* Jq = nullptr, Row6* Jm = nullptr) {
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

// The same residual from the relative pose T = X_m^-1 X_q, computed once per pair:
// r = n_m . (T p_q - p_m), J_q = [p_q x n_q, n_q] with n_q = R_T^T n_m (half the products of
// the two-pose form, for the loops over a pair's matches).
inline double planar_residual_relative(const Pose& T, const Eigen::Vector3d& pq, const Eigen::Vector3d& pm,
                                       const Eigen::Vector3d& nm, Row6* Jq = nullptr) {
  if (Jq != nullptr) {
    const Eigen::Vector3d nq = T.linear().transpose() * nm;
    Jq->head<3>() = pq.cross(nq).transpose();
    Jq->tail<3>() = nq.transpose();
  }
  return nm.dot(T * pq - pm);
}

// Eq. (4): r = X_q p_q - X_m p_m.
inline Eigen::Vector3d point_residual(const Pose& Xq, const Pose& Xm, const Eigen::Vector3d& pq,
                                      const Eigen::Vector3d& pm, Matrix36* Jq = nullptr, Matrix36* Jm = nullptr) {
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

// A residual that depends on the two poses only through T = X_m^-1 X_q (the planar one,
// Eq. (3), is n_m . (T p_q - p_m)) has J_m = -J_q Ad(T^-1): perturbing X_m by d moves T by
// -Ad(T^-1) d in T's own increments. One 6x6 map per pair, so a pair's planar terms
// accumulate 6x6 and are mapped to 12x12 once. Returns Ad(T^-1); Ad(S) = [R 0; [t]x R R]
// for S = (R, t) and increments [omega; v].
inline Matrix6d relative_adjoint(const Pose& T) {
  const Pose S = T.inverse();
  Matrix6d A = Matrix6d::Zero();
  A.topLeftCorner<3, 3>() = S.linear();
  A.bottomLeftCorner<3, 3>() = skew(S.translation()) * S.linear();
  A.bottomRightCorner<3, 3>() = S.linear();
  return A;
}

using Matrix12d = Eigen::Matrix<double, 12, 12>;
using Vector12d = Eigen::Matrix<double, 12, 1>;

// Gauss-Newton terms of one pair factor, variables ordered [d_query; d_map]:
// cost = 0.5 * sum w r^2, H = sum w J^T J, g = sum w J^T r.
struct PairLinearization {
  Matrix12d H = Matrix12d::Zero();
  Vector12d g = Vector12d::Zero();
  double cost = 0.0;
};

// Over any subset of a factor's matches (the solver splits large factors into chunks).
PairLinearization linearize_pair(std::span<const Match> planar, std::span<const Match> point,
                                 const Features& query, const Features& map, const Pose& Xq, const Pose& Xm,
                                 double planar_weight, double point_weight);
double pair_cost(std::span<const Match> planar, std::span<const Match> point, const Features& query,
                 const Features& map, const Pose& Xq, const Pose& Xm, double planar_weight, double point_weight);

// The same with a robust kernel (robust_kernel.hpp): each residual (a point residual as
// one 3-vector) costs 0.5 rho(s) with s its squared whitened norm, and its Gauss-Newton
// terms are weighted by rho'(s) (IRLS). With loss.kernel == None these are the functions
// above, bit for bit.
PairLinearization linearize_pair(std::span<const Match> planar, std::span<const Match> point,
                                 const Features& query, const Features& map, const Pose& Xq, const Pose& Xm,
                                 double planar_weight, double point_weight, const RobustLoss& loss);
double pair_cost(std::span<const Match> planar, std::span<const Match> point, const Features& query,
                 const Features& map, const Pose& Xq, const Pose& Xm, double planar_weight, double point_weight,
                 const RobustLoss& loss);

// Whitened residual magnitudes |r| / sigma of a factor's matches, appended per type (for
// the automatic robust scale).
void append_whitened_residuals(const PairFactor& f, const Features& query, const Features& map, const Pose& Xq,
                               const Pose& Xm, double planar_sigma, double point_sigma, std::vector<double>& planar,
                               std::vector<double>& point);

inline PairLinearization linearize_pair(const PairFactor& f, const Features& query, const Features& map,
                                        const Pose& Xq, const Pose& Xm, double weight) {
  return linearize_pair(f.planar, f.point, query, map, Xq, Xm, weight, weight);
}
inline double pair_cost(const PairFactor& f, const Features& query, const Features& map, const Pose& Xq,
                        const Pose& Xm, double weight) {
  return pair_cost(f.planar, f.point, query, map, Xq, Xm, weight, weight);
}

}  // namespace form
