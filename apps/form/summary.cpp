#include "summary.hpp"

#include <fmt/core.h>

namespace form::cli {

std::vector<std::string> summary_lines(const RunResult& r, const form::Config& config) {
  std::vector<std::string> lines;
  lines.push_back(fmt::format("scans registered   {}", r.scans));
  if (r.skipped > 0) lines.push_back(fmt::format("scans skipped      {} (see warnings above)", r.skipped));
  lines.push_back(fmt::format("rate               {:.1f} Hz ({:.1f} ms a scan, excluding I/O; {} threads)", r.hz(),
                              r.scans > 0 ? 1000.0 * r.compute_s / static_cast<double>(r.scans) : 0.0,
                              config.num_threads == 0 ? std::string("all") : std::to_string(config.num_threads)));
  lines.push_back(fmt::format("features per scan  {:.0f} planar, {:.0f} point", r.planar_per_scan, r.point_per_scan));
  lines.push_back(fmt::format("wall time          {:.1f} s", r.wall_s));
  return lines;
}

}  // namespace form::cli
