#pragma once
// Real-time budget (beyond the paper): when scans take longer than `time_budget_ms`, the
// next scans use fewer planar features per sector. Within a scan the ICP loop, and then
// the full solve's LM loop, stop once their next iteration would not fit in the budget
// (these deadlines act at once, as while the window grows; the levers act from one scan
// to the next). Still late with the fewest features, the full solve is cut to one
// Levenberg-Marquardt iteration, and still late then, the window keeps fewer keyscans
// (the oldest are marginalized). A slow computer then loses accuracy
// gradually instead of falling behind the sensor. Recovery runs in the reverse order.
// What is steered is a high quantile of the scan time, the running mean plus `spread`
// running standard deviations, not the mean: steering the mean leaves about half of the
// scans that reach the deadline over the budget. The deviations count only scans slower
// than predicted (an upper semivariance), so a drop in the time does not widen the margin.
//
// The controller is pure: it takes measured times as input and returns the caps for the
// next scan, so tests drive it with synthetic times. The estimator feeds it wall-clock
// times, which makes results with a budget depend on the machine and its load (not
// deterministic); with the budget off (0) nothing here runs.
#include <limits>

namespace form {

struct TimeBudgetParams {
  double budget_ms = 0.0;     // per-scan budget of Estimator::register_scan; 0 = off
  double min_fraction = 0.2;  // lower bound on the share of N_planar kept
  double smoothing = 0.3;     // weight of the newest scan in the running mean time
  // Margin of the steered time and of the ICP deadline, in running standard deviations of
  // the scan time and of the time after ICP (Config::time_budget_spread; 0 = the mean).
  double spread = 1.5;
  double spread_smoothing = 0.1;  // weight of the newest scan in the running variances
  double target = 0.9;        // shrinking or growing aims at this share of the budget
  double grow_below = 0.75;   // grow only when the quantile is below this share (hysteresis band)
  double max_shrink = 0.5;    // the fraction changes by at most these factors per scan
  double max_grow = 1.25;
  int min_icp_iterations = 2;  // the deadline never stops ICP before this many iterations
  // ... nor while its last iteration moved the pose more than this (norm of the increment,
  // [rad; m]): far from converged, stopping leaves a wrong pose that the capped full solve
  // does not repair (measured: the start of a car drive, predicted from rest, ended 0.8 m
  // off at scan 1 and RTE_1 rose 17x; 1 cm is 2x-10x a converging scan's second step).
  // Past the whole budget such a loop goes on only while its steps shrink.
  double max_stop_step = 0.01;
  // The last lever never caps the keyscans below this many (the map's anchor).
  int min_keyscans = 3;
};

struct TimeBudgetState {
  double fraction = 1.0;  // share of N_planar for the next scan, in [min_fraction, 1]
  // Running mean scan time (spread > 0: without the ICP iterations past the minimum),
  // rescaled when the fraction changes, and its running upper semivariance [ms^2].
  double mean_ms = 0.0;
  double var_ms2 = 0.0;
  double tail_ms = 0.0;   // running mean time after the ICP loop (full solve, window)
  double tail_var_ms2 = 0.0;  // its running variance [ms^2]
  double post_ms = 0.0;   // running mean time after the full solve (map insertion, window)
  double post_var_ms2 = 0.0;  // its running variance [ms^2]
  int scans = 0;          // scans measured
  bool lm_capped = false; // full solve limited to one LM iteration (late at min_fraction)
  int keyscan_cap = 0;    // keyscans the window may keep (late with the LM cap); 0 = no cap
};

// What the next scan may use.
struct BudgetCaps {
  double feature_fraction = 1.0;
  // Elapsed time in the scan [ms] after which no further ICP iteration starts.
  double icp_deadline_ms = std::numeric_limits<double>::infinity();
  // Elapsed time after which no further LM iteration of the full solve starts (it always
  // runs one): the time after the solve keeps the same margin as the tail's.
  double lm_deadline_ms = std::numeric_limits<double>::infinity();
  int min_icp_iterations = 1;
  double max_stop_step = std::numeric_limits<double>::infinity();
  double budget_ms = std::numeric_limits<double>::infinity();
  int max_full_lm_iterations = 0;  // 0 = Config::max_lm_iterations
  int max_keyscans = 0;            // 0 = Config::max_num_keyscans
};

// What one scan took [ms]: in total, after the ICP loop (`tail_ms`: full solve, map
// insertion, window), after the full solve (`post_ms`: covariance, map insertion,
// window), and in ICP iterations past min_icp_iterations up to the ICP deadline
// (`extra_icp_ms`; iterations held past it while far from converged were needed and
// count as scan time). `keyscans` is the window's number of keyscans after the scan (-1:
// unknown, the keyscan lever is not used).
struct ScanTimes {
  double total_ms = 0.0;
  double tail_ms = 0.0;
  double extra_icp_ms = 0.0;
  int keyscans = -1;
  double post_ms = 0.0;
};

// One step of the controller: the state after a scan. With spread > 0 the features are
// sized by the scan time without the extra ICP iterations (the deadline, not the
// features, bounds them: counting them would let ICP use up every saving of fewer
// features, and the features would never grow back); spread 0 steers the whole scan time,
// as the earlier controller did.
TimeBudgetState update_time_budget(const TimeBudgetParams& params, const TimeBudgetState& state, const ScanTimes& times);

// The steered scan time: mean_ms + spread * sqrt(var_ms2).
double steered_time_ms(const TimeBudgetParams& params, const TimeBudgetState& state);

// Caps for the next scan (no caps when the budget is off).
BudgetCaps budget_caps(const TimeBudgetParams& params, const TimeBudgetState& state);

// Whether the ICP loop stops after `done` iterations when the next one would end at
// `end_ms` (elapsed in the scan): past the deadline once min_icp_iterations have run;
// while the last step still exceeds max_stop_step, only past the whole budget and when
// that step is not smaller than `step_before` (the one before it at the same matching
// radius; infinite when there is none). A loop that slides or cycles undetected then
// cannot hold the scan (measured: 30 iterations, 3x the budget, with few features), and
// one that converges from far (a start at speed) finishes.
bool icp_out_of_time(const BudgetCaps& caps, int done, double end_ms, double last_step, double step_before);

// N_planar scaled by the fraction, at least 1 (0 stays 0).
int scaled_feature_cap(int cap, double fraction);

}  // namespace form
