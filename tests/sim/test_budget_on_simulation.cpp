// The real-time budget on a simulated car drive: the deadline must not stop the ICP of a
// scan that is still far from converged. The second scan is predicted from rest while the
// car moves about 8 m/s; before the stop rule (TimeBudgetParams::max_stop_step) a tight
// budget left it 0.8 m off (measured with `form run --budget-ms 32`).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "form/estimator.hpp"
#include "form_sim/simulator.hpp"
#include "sim/sim_case.hpp"

namespace form {
namespace {

struct BudgetRun {
  std::vector<double> errors;  // position error of each causal pose [m]
  int budget_stops = 0;
  std::vector<char> solve_skipped;  // per scan: the full solve was not started
};

BudgetRun run(const Config& c) {
  const sim::Simulator s(sim::sim_case("urban", "hdl64", "car", 0.8));
  Estimator est(c);
  BudgetRun out;
  const Pose origin_inv = s.scan(0).pose.inverse();
  for (int i = 0; i < s.num_scans(); ++i) {
    const sim::SimScan scan = s.scan(i);
    const Pose X = est.register_scan(scan.scan, scan.stamp);
    out.errors.push_back((X.translation() - (origin_inv * scan.pose).translation()).norm());
    out.budget_stops += est.last_stats().icp_budget_stop ? 1 : 0;
    const ScanStats& st = est.last_stats();
    out.solve_skipped.push_back(i > 0 && st.full_lm_iterations == 0 && st.lm_budget_stop ? 1 : 0);
  }
  return out;
}

TEST(BudgetOnSimulation, StartFromRestConvergesUnderATightBudget) {
  Config full;
  full.num_threads = 1;
  Config tight = full;
  tight.time_budget_ms = 0.01;  // every scan is late: the deadline applies to every ICP
  const BudgetRun a = run(full), b = run(tight);
  const double max_full = *std::max_element(a.errors.begin(), a.errors.end());
  const double max_tight = *std::max_element(b.errors.begin(), b.errors.end());
  const long skips = std::count(b.solve_skipped.begin(), b.solve_skipped.end(), 1);
  std::printf("8 scans: max position error full %.4f m, tiny budget %.4f m (%d ICP loops stopped by the deadline, %ld full solves not started)\n",
              max_full, max_tight, b.budget_stops, skips);
  EXPECT_GT(b.budget_stops, 0);  // the deadline did act on the converged scans
  EXPECT_LT(max_tight, 0.05);
  // Every full solve would end late: after the first one has been timed, every other one is
  // not started, never two in a row (the window is smoothed at least every other scan).
  int skipped = 0;
  for (size_t i = 0; i < b.solve_skipped.size(); ++i) {
    skipped += b.solve_skipped[i];
    if (i > 0) {
      EXPECT_FALSE(b.solve_skipped[i] && b.solve_skipped[i - 1]) << "scans " << i - 1 << " and " << i;
    }
  }
  EXPECT_GE(skipped, 2);
  EXPECT_EQ(std::count(a.solve_skipped.begin(), a.solve_skipped.end(), 1), 0);  // no budget, no skip
}

}  // namespace
}  // namespace form
