#pragma once
// Sec. III-B, Eqs. (3) and (4): point-to-plane and point-to-point residuals between a
// keypoint of the query scan and its nearest map point from another window scan, with
// analytic Jacobians with respect to both poses (increments as in lie.hpp).
#include <Eigen/Core>
#include <span>
#include <vector>

#include "form/features.hpp"
#include "form/lie.hpp"

namespace form {

// One correspondence: a keypoint of the query scan and a keypoint of the map scan, as
// indices into the two scans' Features (planar_* or point_* arrays by type).
struct Match {
  int query = 0;
  int map = 0;
};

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

// Eq. (3): r = (R_m n_m)^T (X_q p_q - X_m p_m).
double planar_residual(const Pose& Xq, const Pose& Xm, const Eigen::Vector3d& pq, const Eigen::Vector3d& pm,
                       const Eigen::Vector3d& nm, Row6* Jq = nullptr, Row6* Jm = nullptr);

// Eq. (4): r = X_q p_q - X_m p_m.
Eigen::Vector3d point_residual(const Pose& Xq, const Pose& Xm, const Eigen::Vector3d& pq, const Eigen::Vector3d& pm,
                               Matrix36* Jq = nullptr, Matrix36* Jm = nullptr);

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

inline PairLinearization linearize_pair(const PairFactor& f, const Features& query, const Features& map,
                                        const Pose& Xq, const Pose& Xm, double weight) {
  return linearize_pair(f.planar, f.point, query, map, Xq, Xm, weight, weight);
}
inline double pair_cost(const PairFactor& f, const Features& query, const Features& map, const Pose& Xq,
                        const Pose& Xm, double weight) {
  return pair_cost(f.planar, f.point, query, map, Xq, Xm, weight, weight);
}

}  // namespace form
