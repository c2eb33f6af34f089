// Robust matching end to end: a short drive among moving cars and pedestrians with extra
// outliers. Bounds are set from measurement (README, "Robust matching").
#include <gtest/gtest.h>

#include <algorithm>

#include "form/estimator.hpp"
#include "form_eval/report.hpp"
#include "form_sim/simulator.hpp"

namespace form {
namespace {

eval::EvalReport run_smoothed(const sim::SimOptions& o, const Config& c) {
  const sim::Simulator s(o);
  Estimator est(c);
  io::Trajectory gt, smoothed;
  for (int i = 0; i < s.num_scans(); ++i) {
    const sim::SimScan scan = s.scan(i);
    gt.push_back({scan.stamp, scan.pose});
    est.register_scan(scan.scan, scan.stamp);
    for (const SmoothedPose& p : est.pop_smoothed()) smoothed.push_back({p.stamp, p.pose});
  }
  for (const SmoothedPose& p : est.window_poses()) smoothed.push_back({p.stamp, p.pose});
  std::sort(smoothed.begin(), smoothed.end(), [](const auto& a, const auto& b) { return a.stamp < b.stamp; });
  return eval::evaluate("smoothed", gt, smoothed);
}

sim::SimOptions clutter() {
  sim::SimOptions o;
  o.sensor = "vlp16";
  o.duration = 6.0;
  o.moving_objects = 12;
  o.outlier_rate = 0.02;
  return o;
}

// VLP-16, 6 s urban drive, 12 moving objects, 2% outliers. Measured: Geman-McClure (the
// default) RTE_1 0.019 m, RTE_30 0.059 m; least squares 0.043 m and 0.131 m.
TEST(RobustOnClutter, KernelKeepsTheDriveUnderBoundsAndBeatsLeastSquares) {
  const Config robust;  // the default kernel
  ASSERT_EQ(robust.robust_kernel, RobustKernel::GemanMcClure);
  const eval::EvalReport r = run_smoothed(clutter(), robust);
  ASSERT_EQ(r.rte.size(), 2u);
  EXPECT_LT(r.rte[0].trans_rmse_m, 0.03);
  EXPECT_LT(r.rte[1].trans_rmse_m, 0.10);
  Config plain;
  plain.robust_kernel = RobustKernel::None;
  const eval::EvalReport p = run_smoothed(clutter(), plain);
  ASSERT_EQ(p.rte.size(), 2u);
  EXPECT_LT(r.rte[1].trans_rmse_m, 0.7 * p.rte[1].trans_rmse_m);
}

}  // namespace
}  // namespace form
