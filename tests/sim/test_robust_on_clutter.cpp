// Robust matching end to end: a short drive among moving cars and pedestrians with extra
// outliers. Bounds are set from measurement (docs/measurements.md, "Robust matching").
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "form/estimator.hpp"
#include "form_eval/report.hpp"
#include "form_sim/simulator.hpp"
#include "sim/sim_case.hpp"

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

// Traffic: an ATV ride with 10 moving cars and pedestrians, some at about its speed. With
// the kernel's spread floored at one sigma (c >= 0.38 m, the default before 2026-12-14),
// residuals of a car moving along are inliers and drag the poses; at a quarter of a sigma
// (the default, c >= 0.095 m) they are not, and half a sigma (0.19 m) is between. Measured
// (10 s, seed 1): RTE_30 0.0119 m at floor 0.25, 0.026 m at 0.5, 0.079 m at 1.
TEST(RobustOnClutter, TighterFloorKeepsTrafficOut) {
  sim::SimOptions o = sim::sim_case("campus", "pandarxt32", "atv", 10.0);
  o.moving_objects = 10;
  Config tight;
  tight.num_threads = 1;
  ASSERT_EQ(tight.robust_scale_floor, 0.25);
  Config half = tight;
  half.robust_scale_floor = 0.5;
  Config wide = tight;
  wide.robust_scale_floor = 1.0;
  const eval::EvalReport t = run_smoothed(o, tight), h = run_smoothed(o, half), w = run_smoothed(o, wide);
  ASSERT_EQ(t.rte.size(), 2u);
  ASSERT_EQ(h.rte.size(), 2u);
  ASSERT_EQ(w.rte.size(), 2u);
  std::printf("ATV among traffic: RTE_1 / RTE_30 floor 0.25 %.4f / %.4f, 0.5 %.4f / %.4f, 1 %.4f / %.4f m\n",
              t.rte[0].trans_rmse_m, t.rte[1].trans_rmse_m, h.rte[0].trans_rmse_m, h.rte[1].trans_rmse_m,
              w.rte[0].trans_rmse_m, w.rte[1].trans_rmse_m);
  EXPECT_LT(t.rte[1].trans_rmse_m, 0.02);
  EXPECT_LT(t.rte[1].trans_rmse_m, 0.7 * h.rte[1].trans_rmse_m);
  EXPECT_LT(h.rte[1].trans_rmse_m, 0.6 * w.rte[1].trans_rmse_m);
  EXPECT_LT(t.rte[0].trans_rmse_m, h.rte[0].trans_rmse_m);
}

// The corridor: its axis rests on a few matches (door frames, the far end) whose residuals
// are larger than the walls', and a kernel tight for traffic drops them; where the matched
// normals leave one direction weak the floor widens back to one sigma (weak_direction.hpp).
// Measured (os0-128 walk, seed 1, 10 s, floor 0.25): RTE_1 0.420 m without the rule, 0.085 m
// with it (at floor 0.5: 0.195 / 0.071 m; at floor 1 0.076 m).
TEST(RobustOnClutter, CorridorAxisKeepsTheWideFloor) {
  const sim::SimOptions o = sim::sim_case("corridor", "os0-128", "handheld", 10.0);
  Config rule;
  ASSERT_GT(rule.robust_weak_ratio, 0.0);
  Config off = rule;
  off.robust_weak_ratio = 0.0;
  const eval::EvalReport r = run_smoothed(o, rule), n = run_smoothed(o, off);
  ASSERT_FALSE(r.rte.empty());
  ASSERT_FALSE(n.rte.empty());
  std::printf("corridor walk: RTE_1 with the weak-direction rule %.4f m, without %.4f m\n", r.rte[0].trans_rmse_m,
              n.rte[0].trans_rmse_m);
  EXPECT_LT(r.rte[0].trans_rmse_m, 0.1);
  EXPECT_LT(r.rte[0].trans_rmse_m, 0.6 * n.rte[0].trans_rmse_m);
}

}  // namespace
}  // namespace form
