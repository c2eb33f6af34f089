#pragma once
// Evaluating estimates against one ground truth and printing the results as a table,
// CSV or JSON; the FORM paper's run classification.
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "form_eval/match.hpp"
#include "form_eval/metrics.hpp"
#include "form_io/trajectory_io.hpp"

namespace form::eval {

// The paper's windows: RTE_1 (smoothness) and RTE_30 (drift), in metres.
inline const std::vector<double> kPaperWindows = {1.0, 30.0};

// FORM experiments (experiments/env.py): "failed" when the run did not complete or its
// RTE is NaN; "slow" when hz < sensor_rate - 0.5 (sensor rate 10 Hz, CU-Multi 20 Hz).
enum class RunStatus { Ok, Slow, Failed };
RunStatus classify(bool completed, double rte_trans_m, double hz, double sensor_rate_hz);
std::string to_string(RunStatus status);  // "ok", "slow", "failed"

struct EvalReport {
  std::string name;           // label of the estimate (e.g. its file name)
  std::size_t num_poses = 0;  // poses in the estimate file
  std::size_t num_matched = 0;
  double max_abs_dt = 0.0;    // [s] worst stamp offset of a matched pair
  std::vector<RteResult> rte;
  AteResult ate_first;        // evalio's ATE (first-pose alignment)
  AteResult ate_se3;          // after least-squares SE(3) alignment
  // Optional run information (from an evalio CSV header); NaN / empty when unknown.
  double hz = std::numeric_limits<double>::quiet_NaN();
  std::string status;         // "ok" / "slow" / "failed", or empty
};

// match_and_align, then every window and both ATEs. `max_pairs` as first_pairs().
EvalReport evaluate(const std::string& name, const io::Trajectory& gt, const io::Trajectory& est,
                    const std::vector<double>& windows_m = kPaperWindows, std::size_t max_pairs = 0);

// All reports must use the same windows. Table numbers have 3 decimals (as evalio
// prints); CSV and JSON carry full precision, NaN as empty / null.
std::string to_table(const std::vector<EvalReport>& reports);
std::string to_csv(const std::vector<EvalReport>& reports);
std::string to_json(const std::vector<EvalReport>& reports);

// "1" for 1.0, "0.5" for 0.5: the window's label in column names (RTEt_1m).
std::string window_label(double window_m);

}  // namespace form::eval
