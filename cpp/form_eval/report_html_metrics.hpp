#pragma once
// The numbers behind the report's plots: each run's errors against ground truth (RTE over
// a range of windows, as in the paper's window figure), rate and feature counts, and the
// success-rate curves across runs (the paper's Fig. "curve": share of sequences whose
// RTE_1 / RTE_30 is below a threshold).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "form_eval/match.hpp"
#include "form_eval/metrics.hpp"
#include "form_eval/report_html_run.hpp"

namespace form::eval {

// Windows of the RTE-vs-window plot [m].
inline const std::vector<double> kReportWindows = {1, 2, 5, 10, 20, 30, 50, 100};

struct TrajectoryErrors {
  Aligned aligned;              // matched pairs, estimate aligned to ground truth
  io::Trajectory est_in_gt;     // the whole estimate in the ground-truth frame
  std::vector<RteResult> rte;   // one per window
  RteResult rte1, rte30;        // the paper's two numbers
  AteResult ate;                // first-pose alignment (evalio's)
};

struct RunMetrics {
  std::size_t scans = 0;
  double duration_s = 0.0;
  double path_m = 0.0;          // length of the smoothed estimate
  double hz = 0.0;              // scans / sum(ms_total); 0 without timings
  double sensor_period_s = 0.0; // median stamp step of the causal poses (0 with < 2 poses)
  double planar_per_scan = 0.0, point_per_scan = 0.0;
  std::optional<TrajectoryErrors> causal, smoothed;  // only with ground truth
};

// Throws form::Error naming the run folder when the estimate and ground truth share no time.
RunMetrics compute_metrics(const RunFolder& run, const std::vector<double>& windows = kReportWindows);

// Cumulative path length at each pose (0 at the first).
std::vector<double> path_distance(const io::Trajectory& trajectory);

// Success-rate step curve over thresholds [0, x_max]: y(x) = share of `values` <= x.
// NaN values (failed runs) never count as successes. Returns the corner points.
struct Curve {
  std::vector<double> x, y;
};
Curve success_curve(const std::vector<double>& values, double x_max);

}  // namespace form::eval
