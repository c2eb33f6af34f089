#pragma once
// Beyond the paper (Config::joint_deskew): the pair factor of Eqs. (3) and (4) when its
// scans are deskewed with the chord to their next window pose. A keypoint measured at
// time tau lies on the pose interpolated between the two (SweepCurve; for constant velocity
// alpha = tau / dt of the way), so to first order its residual moves with
// L0(tau) d_X + L1(tau) d_Xnext instead of d_X alone (L: the curve's Lagrange weights; the
// small weights of the outer nodes of a quadratic or cubic curve are left out): the sweep's
// motion is solved with the poses instead of being fixed before the solve.
#include <span>

#include "form/deskew.hpp"
#include "form/factors.hpp"
#include "form/sweep_curve.hpp"

namespace form {

// One side of a factor: a linked sweep (its keypoint times and its motion at the current
// poses), or none.
struct SweepSide {
  const FeatureTimes* times = nullptr;
  SweepMotion motion;
  bool linked() const { return times != nullptr; }
};

using Matrix24d = Eigen::Matrix<double, 24, 24>;
using Vector24d = Eigen::Matrix<double, 24, 1>;

// Gauss-Newton terms over [d_query; d_query_next; d_map; d_map_next] (an unlinked side's
// next block is zero), with `query` and `map` the keypoints deskewed at the current poses
// (a linked side's along its motion). The residuals, cost and robust weights are those of
// linearize_pair, whose pair_cost is also this factor's cost.
struct SweepPairLinearization {
  Matrix24d H = Matrix24d::Zero();
  Vector24d g = Vector24d::Zero();
  double cost = 0.0;
};

SweepPairLinearization linearize_sweep_pair(std::span<const Match> planar, std::span<const Match> point,
                                            const Features& query, const Features& map, const Pose& Xq,
                                            const Pose& Xm, double planar_weight, double point_weight,
                                            const RobustLoss& loss, const SweepSide& qside, const SweepSide& mside);

}  // namespace form
