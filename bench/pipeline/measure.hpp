#pragma once
// One timed pass of the Estimator over a dataset: wall time of every register_scan call
// (steady_clock), the estimator's own per-stage times, the trajectories, and memory.
#include <string>
#include <vector>

#include "datasets.hpp"
#include "form/config.hpp"
#include "form/estimator.hpp"
#include "form_io/trajectory_io.hpp"

namespace form::bench {

// Resident memory of this process from /proc/self/status, in MiB (NaN when unreadable).
double rss_mib();       // VmRSS
double peak_rss_mib();  // VmHWM
// Resets VmHWM to the current RSS (Linux >= 4.0; returns false when not allowed), so the
// peak of one run can be told apart from the loading before it.
bool reset_peak_rss();
// getrusage(RUSAGE_SELF) ru_maxrss in MiB: the process peak, never reset.
double maxrss_mib();
// Returns freed heap to the system, so RSS before a run is not inflated by loading.
void trim_heap();

struct RunRecord {
  std::vector<double> wall_ms;     // per registered scan, around register_scan
  std::vector<ScanStats> stats;    // per registered scan
  int skipped = 0;                 // scans register_scan rejected
  std::string first_error;         // message of the first rejected scan
  io::Trajectory causal, smoothed;
  double rss_before_mib = 0.0;     // VmRSS when the run started (after loading)
  double rss_peak_mib = 0.0;       // VmHWM during the run (includes scans held in memory)
  bool peak_reset = false;         // false: rss_peak_mib is the process peak since start
  double maxrss_mib = 0.0;         // ru_maxrss after the run
};

// Every scan of `scans`, in order.
RunRecord run_loaded(const std::vector<BenchScan>& scans, const Config& config);
// Scans pulled from the feed one at a time (generation/reading is not timed): memory then
// shows the estimator without a held dataset. `progress_every` > 0 prints a line every n scans.
RunRecord run_streamed(Feed& feed, const Config& config, int progress_every = 0);

}  // namespace form::bench
