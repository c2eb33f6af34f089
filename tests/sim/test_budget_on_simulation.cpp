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
  std::printf("8 scans: max position error full %.4f m, tiny budget %.4f m (%d scans stopped by the deadline)\n",
              max_full, max_tight, b.budget_stops);
  EXPECT_GT(b.budget_stops, 0);  // the deadline did act on the converged scans
  EXPECT_LT(max_tight, 0.05);
}

}  // namespace
}  // namespace form
