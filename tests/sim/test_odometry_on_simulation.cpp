// FORM on short simulated sequences: RTE_1 and RTE_30 stay under bounds set from
// measurement (the CI version of `form demo`).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "form/estimator.hpp"
#include "form_eval/report.hpp"
#include "form_sim/simulator.hpp"

namespace form {
namespace {

struct Errors {
  eval::EvalReport smoothed, causal;
};

Errors run(const sim::SimOptions& o, const Config& c) {
  const sim::Simulator s(o);
  Estimator est(c);
  io::Trajectory gt, causal, smoothed;
  for (int i = 0; i < s.num_scans(); ++i) {
    const sim::SimScan scan = s.scan(i);
    gt.push_back({scan.stamp, scan.pose});
    causal.push_back({scan.stamp, est.register_scan(scan.scan, scan.stamp)});
    for (const SmoothedPose& p : est.pop_smoothed()) smoothed.push_back({p.stamp, p.pose});
  }
  for (const SmoothedPose& p : est.window_poses()) smoothed.push_back({p.stamp, p.pose});
  // Keyscans leave the window after later recent scans: restore time order.
  std::sort(smoothed.begin(), smoothed.end(), [](const auto& a, const auto& b) { return a.stamp < b.stamp; });
  return {eval::evaluate("smoothed", gt, smoothed), eval::evaluate("causal", gt, causal)};
}

// Urban drive, VLP-16, 6 s (about 60 m), real motion distortion, no deskew (the default).
// Measured: RTE_1 0.023 m, RTE_30 0.2-0.4 m.
TEST(OdometryOnSimulation, UrbanVlp16CarStaysUnderBounds) {
  sim::SimOptions o;
  o.sensor = "vlp16";
  o.duration = 6.0;
  const Errors e = run(o, Config());
  ASSERT_EQ(e.smoothed.rte.size(), 2u);
  EXPECT_LT(e.smoothed.rte[0].trans_rmse_m, 0.06);
  EXPECT_LT(e.smoothed.rte[1].trans_rmse_m, 0.8);
  EXPECT_GT(e.smoothed.rte[1].num_windows, 5);
  EXPECT_LT(e.causal.rte[0].trans_rmse_m, 0.06);
}

// Without distortion the same drive is tracked to centimetres.
TEST(OdometryOnSimulation, UndistortedDriveIsAccurate) {
  sim::SimOptions o;
  o.sensor = "vlp16";
  o.duration = 6.0;
  o.distortion = false;
  const Errors e = run(o, Config());
  EXPECT_LT(e.smoothed.rte[0].trans_rmse_m, 0.03);
  EXPECT_LT(e.smoothed.rte[1].trans_rmse_m, 0.25);
}

// velocity_prior_scale (default 2): the soft constant-velocity prior between consecutive
// window poses removes much of a car's scan-to-scan jitter (measured on this 6 s drive:
// smoothed RTE_1 0.0043 -> 0.0033 m; 0.0107 -> 0.0063 before planar features could sit beside
// a dropout and normals reach 2 radius to the adjacent scanline, 2026-12-13). RTE_30 0.0177
// -> 0.0177 m (earlier 0.054 -> 0.036): the drift is as low without it now, so only its not
// adding drift is asserted.
TEST(OdometryOnSimulation, VelocityPriorSmoothsTheCarsSteps) {
  sim::SimOptions o;
  o.sensor = "vlp16";
  o.duration = 6.0;
  Config on;
  on.num_threads = 1;
  EXPECT_EQ(on.velocity_prior_scale, 2.0);
  Config off = on;
  off.velocity_prior_scale = 0.0;
  const Errors a = run(o, off), b = run(o, on);
  EXPECT_LT(b.smoothed.rte[0].trans_rmse_m, 0.85 * a.smoothed.rte[0].trans_rmse_m);
  EXPECT_LT(b.smoothed.rte[1].trans_rmse_m, 1.05 * a.smoothed.rte[1].trans_rmse_m);
}

// The first step of a run from its first two scans: its true length and how far the
// estimate is from it [m].
struct FirstStep {
  double length = 0, off = 0;
};
FirstStep first_step(const sim::SimOptions& o) {
  const sim::Simulator s(o);
  Config c;
  c.num_threads = 1;
  Estimator est(c);
  const sim::SimScan first = s.scan(0), second = s.scan(1);
  const Pose p0 = est.register_scan(first.scan, first.stamp);
  const Pose p1 = est.register_scan(second.scan, second.stamp);
  const Pose truth = first.pose.inverse() * second.pose;
  return {truth.translation().norm(), ((p0.inverse() * p1).translation() - truth.translation()).norm()};
}

// A recording that starts at speed: the second scan is about 1.06 m from where the pose is
// predicted (from rest). With matches only within delta_match its ICP settled 0.52 m behind
// the first pose; the start's wider matching distance finds the step (measured 3 mm off).
TEST(OdometryOnSimulation, StartAtSpeedFindsTheFirstStep) {
  sim::SimOptions o;
  o.sensor = "pandarxt32";
  o.duration = 10.0;  // the scene follows the path's length: two scans of the measured drive
  o.distortion = false;
  const FirstStep f = first_step(o);
  ASSERT_GT(f.length, 0.9);  // the premise: a metre in one sweep
  EXPECT_LT(f.off, 0.05);
}

// The same at 5 Hz: two metres a sweep. Halving the matching distance every iteration
// (3.2, 1.6, 0.8 m) left the step 1.2 m short; halving it once the pose has settled at each
// distance finds it (measured 0.6 cm off, urban/hdl64 car seed 1, without distortion).
TEST(OdometryOnSimulation, StartAtSpeedFindsTheFirstStepAtFiveHertz) {
  sim::SimOptions o;
  o.duration = 10.0;
  o.rate_hz = 5.0;
  o.distortion = false;
  const FirstStep f = first_step(o);
  ASSERT_GT(f.length, 1.8);  // the premise: two metres in one sweep
  std::printf("5 Hz car: first step %.2f m, %.4f m off\n", f.length, f.off);
  EXPECT_LT(f.off, 0.05);
}

// The start among traffic that drives along with the sensor (30 moving objects, a third of
// the returns): predicted from rest, those cars agree with rest and the static scene is a
// metre off. With the kernel as tight there as later, the second scan kept the cars' answer
// (measured 1.26 m off); at least as wide as the start's matching distance it finds the
// step (2.8 cm off).
TEST(OdometryOnSimulation, StartAmongTrafficFindsTheFirstStep) {
  sim::SimOptions o;
  o.duration = 10.0;
  o.seed = 3;
  o.moving_objects = 30;
  const FirstStep f = first_step(o);
  ASSERT_GT(f.length, 0.8);  // the premise: most of a metre in one sweep
  std::printf("car among traffic: first step %.2f m, %.4f m off\n", f.length, f.off);
  EXPECT_LT(f.off, 0.1);
}

}  // namespace
}  // namespace form
