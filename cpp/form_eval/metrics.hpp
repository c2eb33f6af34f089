#pragma once
// Trajectory error metrics, following evalio's `stats.py` (v0.5.0) and the FORM paper
// (Sec. IV-C, RTE_j).
//
// Pose error of a pair (A, B): E = A^-1 B; translation error ||t(E)|| [m], rotation
// error ||log R(E)|| [deg].
//
// RTE_j (distance window of j metres) on the matched pairs: c_k = sum_{m<=k} ||gt_m.t -
// gt_{m-1}.t|| (c_0 = 0). `end` starts at 1 and only moves forward; for each start i it
// advances while c_end - c_i < j. If it runs off the end, stop; if it equals the previous
// window's end, skip i (stationary or dense ground truth would repeat a window);
// otherwise the window error is the pose error of (gt_i^-1 gt_end, est_i^-1 est_end).
// Reported as RMS = sqrt(mean(e^2)), in metres (not divided by j) and degrees; NaN when
// no window fits.
//
// ATE: pose error of each matched pair after the first-pose alignment (evalio's ATE),
// and as a second figure after the least-squares SE(3) alignment of the positions
// (Umeyama without scale).
#include <cstddef>
#include <utility>
#include <vector>

#include "form/lie.hpp"
#include "form_eval/match.hpp"

namespace form::eval {

struct PoseError {
  double trans_m = 0.0;
  double rot_deg = 0.0;
};
PoseError pose_error(const form::Pose& a, const form::Pose& b);  // of a^-1 b

// One RTE window: start and end pair index and its error.
struct WindowError {
  std::size_t begin = 0, end = 0;
  PoseError error;
};
std::vector<WindowError> rte_windows(const Aligned& aligned, double window_m);

struct RteResult {
  double window_m = 0.0;
  double trans_rmse_m = 0.0;   // NaN when num_windows == 0
  double rot_rmse_deg = 0.0;   // NaN when num_windows == 0
  int num_windows = 0;
};
RteResult rte(const Aligned& aligned, double window_m);  // throws when window_m <= 0
std::vector<RteResult> rte(const Aligned& aligned, const std::vector<double>& windows_m);

struct AteResult {
  double trans_rmse_m = 0.0;
  double rot_rmse_deg = 0.0;
};
AteResult ate_first_pose(const Aligned& aligned);
AteResult ate_se3_aligned(const Aligned& aligned);

// The rigid transform T minimizing sum ||gt_k.t - T est_k.t||^2 (identity rotation when
// fewer than two pairs).
form::Pose se3_alignment(const Aligned& aligned);

// sqrt(mean(trans^2)), sqrt(mean(rot^2)); NaN for an empty list.
std::pair<double, double> rms(const std::vector<PoseError>& errors);

}  // namespace form::eval
