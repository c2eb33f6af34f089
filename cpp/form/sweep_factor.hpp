#pragma once
// Beyond the paper (Config::joint_deskew): the pair factor of Eqs. (3) and (4) when its
// scans are deskewed along the curve through their window poses (SweepCurve). A keypoint
// measured at time tau lies on the pose the curve gives there, so to first order its
// residual moves with sum_j L_j(tau) d_X_j over the curve's nodes (L: its Lagrange weights)
// instead of d_X alone: the sweep's motion is solved with the poses instead of being fixed
// before the solve.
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
  int nodes() const { return linked() ? motion.nodes() : 1; }
};

// Gauss-Newton terms over the query's curve nodes then the map's, 6 each (the own pose,
// then the others in SweepCurve order; an unlinked side has only its own), with `query`
// and `map` the keypoints deskewed at the current poses (a linked side's along its
// motion). The residuals, cost and robust weights are those of linearize_pair, whose
// pair_cost is also this factor's cost.
struct SweepPairLinearization {
  int query_nodes = 1;  // blocks [0, query_nodes) are the query's, the rest the map's
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  double cost = 0.0;
};

// Written into `out`, whose storage is reused when its size fits (a window's linearizations
// keep one per chunk: allocating them afresh cost page faults, about a tenth of an ATV
// ride's time, measured with perf).
void linearize_sweep_pair(std::span<const Match> planar, std::span<const Match> point, const Features& query,
                          const Features& map, const Pose& Xq, const Pose& Xm, double planar_weight,
                          double point_weight, const RobustLoss& loss, const SweepSide& qside,
                          const SweepSide& mside, SweepPairLinearization& out);

}  // namespace form
