#include "measure.hpp"

#include <fmt/core.h>
#include <malloc.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>

#include "form/error.hpp"

namespace form::bench {
namespace {

using Clock = std::chrono::steady_clock;

double status_field_mib(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) return std::stod(line.substr(key.size() + 1)) / 1024.0;  // kB
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// Runs the estimator on scans from `next` (which returns nullptr at the end).
template <class Next>
RunRecord run(Next&& next, const Config& config, int progress_every) {
  RunRecord r;
  trim_heap();
  r.rss_before_mib = rss_mib();
  r.peak_reset = reset_peak_rss();
  std::map<int, SmoothedPose> smoothed;  // by scan id: scans leave the window out of order
  {
    Estimator estimator(config);
    int n = 0;
    while (const BenchScan* b = next()) {
      const auto t0 = Clock::now();
      try {
        const Pose pose = estimator.register_scan(b->scan, b->stamp);
        r.wall_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        r.stats.push_back(estimator.last_stats());
        r.causal.push_back({b->stamp, pose});
        for (const SmoothedPose& p : estimator.pop_smoothed()) smoothed[p.scan] = p;
      } catch (const form::Error& e) {
        if (r.skipped++ == 0) r.first_error = e.what();
      }
      ++n;
      if (progress_every > 0 && n % progress_every == 0) {
        fmt::print(stderr, "  scan {}: {:.1f} ms\n", n, r.wall_ms.empty() ? 0.0 : r.wall_ms.back());
      }
    }
    for (const SmoothedPose& p : estimator.pop_smoothed()) smoothed[p.scan] = p;
    for (const SmoothedPose& p : estimator.window_poses()) smoothed[p.scan] = p;
    r.rss_peak_mib = peak_rss_mib();  // before the estimator's memory is released
  }
  for (const auto& [id, p] : smoothed) r.smoothed.push_back({p.stamp, p.pose});
  r.maxrss_mib = maxrss_mib();
  return r;
}

}  // namespace

double rss_mib() { return status_field_mib("VmRSS"); }
double peak_rss_mib() { return status_field_mib("VmHWM"); }

bool reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  if (!out) return false;
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

double maxrss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // kB on Linux
}

void trim_heap() { malloc_trim(0); }

RunRecord run_loaded(const std::vector<BenchScan>& scans, const Config& config) {
  size_t i = 0;
  return run([&]() -> const BenchScan* { return i < scans.size() ? &scans[i++] : nullptr; }, config, 0);
}

RunRecord run_streamed(Feed& feed, const Config& config, int progress_every) {
  std::optional<BenchScan> current;
  return run(
      [&]() -> const BenchScan* {
        current = feed.next();
        return current ? &*current : nullptr;
      },
      config, progress_every);
}

}  // namespace form::bench
