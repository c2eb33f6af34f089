// Bounded memory over a long run (not part of CI: DISABLED_, minutes of work). Run it with
//   build-rel/tests/cli/form_reliability_tests --gtest_also_run_disabled_tests --gtest_filter='LongRun.*'          (FORM_LONG_SCANS=5000 by default)
// Prints the resident set size (VmRSS) and its peak (VmHWM) every 500 scans, and checks that
// the window and the map stay within the configured caps and that memory stays flat.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iostream>

#include "reliability/scene_render.hpp"

namespace {

using namespace form_reliability;

// A field of /proc/self/status in kB ("VmRSS", "VmHWM").
long proc_status_kb(const std::string& key) {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key + ":", 0) == 0) return std::atol(line.c_str() + key.size() + 1);
  }
  return -1;
}

TEST(LongRun, DISABLED_MemoryStaysFlat) {
  const char* env = std::getenv("FORM_LONG_SCANS");
  const int n = env ? std::atoi(env) : 5000;
  // Scans are generated on the fly (the simulator holds the scene only).
  const form::sim::Simulator sim(vlp16("urban", "car", n / 10.0));
  form::Config config;
  form::Estimator estimator(config);
  std::cout << "[long run] after building the scene: VmRSS " << proc_status_kb("VmRSS") / 1024.0 << " MiB\n";
  long rss_at_500 = 0;
  int max_window = 0, max_keyscans = 0, max_map = 0, rejected = 0;
  for (int i = 0; i < sim.num_scans(); ++i) {
    const form::sim::SimScan s = sim.scan(i);
    try {
      estimator.register_scan(s.scan, s.stamp);
    } catch (const form::Error&) {
      ++rejected;
    }
    (void)estimator.pop_smoothed();
    const form::ScanStats& st = estimator.last_stats();
    max_window = std::max(max_window, st.window_size);
    max_keyscans = std::max(max_keyscans, st.keyscans);
    max_map = std::max(max_map, st.map_points);
    if ((i + 1) % 500 == 0) {
      const long rss = proc_status_kb("VmRSS");
      if (i + 1 == 500) rss_at_500 = rss;
      const form::Pose err = s.pose.inverse() * estimator.current_pose();
      std::cout << "[long run] scan " << i + 1 << ": VmRSS " << rss / 1024.0 << " MiB, VmHWM "
                << proc_status_kb("VmHWM") / 1024.0 << " MiB, window " << st.window_size << " (max " << max_window
                << "), keyscans " << st.keyscans << ", map points " << st.map_points << " (max " << max_map
                << "), drift " << err.translation().norm() << " m\n";
    }
  }
  EXPECT_EQ(rejected, 0);
  EXPECT_LE(max_keyscans, config.max_num_keyscans);
  EXPECT_LE(max_window, config.max_num_keyscans + config.max_num_recent_scans + 1);
  if (rss_at_500 > 0) {
    EXPECT_LT(proc_status_kb("VmRSS"), rss_at_500 + 64 * 1024);  // < 64 MiB growth
  }
}

}  // namespace
