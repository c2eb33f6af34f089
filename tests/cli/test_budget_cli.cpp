// `form run --budget-ms`: a negative budget is a clear error; a budget no machine meets
// runs to the end and stats.csv records what the budget did.
#include "cli/cli_fixture.hpp"
#include "form/time_budget.hpp"

namespace {

using namespace form_cli_test;

TEST(BudgetCli, NegativeBudgetIsAClearError) {
  const fs::path dir = fresh_dir("budget_negative");
  write_kitti_sequence(dir / "seq", small_sequence(0.5));
  const CliResult r = run_form("run " + (dir / "seq").string() + " --budget-ms -3 -o " + (dir / "out").string());
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("form: error: invalid config: time_budget_ms must be >= 0"), std::string::npos) << r.err;
}

TEST(BudgetCli, TinyBudgetRunsAndIsRecorded) {
  const fs::path dir = fresh_dir("budget_tiny");
  const int scans = write_kitti_sequence(dir / "seq", small_sequence(1.0));
  const CliResult r = run_form("run " + (dir / "seq").string() + " --budget-ms 0.01 -q -o " + (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.err;
  expect_valid_trajectory(dir / "out" / "poses_causal.tum", scans);
  EXPECT_NE(slurp(dir / "out" / "config.yaml").find("time_budget_ms: 0.01"), std::string::npos);
  std::istringstream stats(slurp(dir / "out" / "stats.csv"));
  std::string header, row, last;
  std::getline(stats, header);
  EXPECT_NE(header.find(",ms_normals,feature_fraction,icp_budget_stop,late,lm_budget_cap,"), std::string::npos) << header;
  while (std::getline(stats, row)) last = row;
  const auto column = [](const std::string& line, const std::string& name_line, const std::string& name) {
    std::vector<std::string> names, values;
    std::string cell;
    for (std::istringstream in(name_line); std::getline(in, cell, ',');) names.push_back(cell);
    for (std::istringstream in(line); std::getline(in, cell, ',');) values.push_back(cell);
    const auto it = std::find(names.begin(), names.end(), name);
    const size_t i = static_cast<size_t>(it - names.begin());
    return i < values.size() ? values[i] : std::string("<missing>");
  };
  // The last scan ran at the smallest feature fraction (0.2), late.
  EXPECT_EQ(column(last, header, "feature_fraction"), "0.200") << last;
  EXPECT_EQ(column(last, header, "late"), "1") << last;
  const std::string cap = column(last, header, "keyscan_budget_cap");
  EXPECT_TRUE(cap == "0" || cap == std::to_string(form::TimeBudgetParams{}.min_keyscans)) << last;
}

}  // namespace
