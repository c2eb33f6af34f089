// The report's timing plot: runs whose stats.csv has ms_normals show normal estimation as
// its own band (the rest of ms_extract as "selection"); older runs keep one "features" band.
#include <gtest/gtest.h>

#include "form_eval/report_html_sections.hpp"

namespace form::eval {
namespace {

RunFolder run_with(bool normals) {
  RunFolder run;
  const std::vector<double> ones = {1.0, 1.0, 1.0};
  for (const std::string& c : kStatsColumns) run.stats[c] = ones;
  run.stats["scan"] = {0.0, 1.0, 2.0};
  run.stats["ms_total"] = {8.0, 8.0, 8.0};
  if (normals) run.stats["ms_normals"] = {0.4, 0.4, 0.4};
  return run;
}

TEST(ReportTiming, NormalsBandWhenRecorded) {
  const RunMetrics metrics;
  const std::string with = timing_plot(run_with(true), metrics, 0);
  EXPECT_NE(with.find("normals"), std::string::npos);
  EXPECT_NE(with.find("selection"), std::string::npos);
  const std::string without = timing_plot(run_with(false), metrics, 0);
  EXPECT_EQ(without.find("normals"), std::string::npos);
  EXPECT_NE(without.find("features"), std::string::npos);
}

}  // namespace
}  // namespace form::eval
