// estimate_scan_velocity on a simulated handheld walk (OS1-64): the newest scan's velocity
// from its own distortion instead of the previous sweeps' makes the smoothed trajectory
// more accurate (measured 10 s, 3 seeds: smoothed RTE_1 2.6-3.5x lower; docs/measurements.md). Its gate
// (scan_velocity_gate) keeps the previous sweeps' velocity where it is good: a car.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>

#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include "form/estimator.hpp"
#include "form_sim/simulator.hpp"
#include "sim/sim_case.hpp"

namespace form {
namespace {

// RMS of the scan-to-scan position error of the smoothed poses [m], over the first
// `first_steps` steps (0: all).
double step_error(const Config& c, const sim::Simulator& s, double* estimated_share = nullptr,
                  int* max_linked = nullptr, int first_steps = 0) {
  Estimator est(c);
  int estimated = 0;
  if (max_linked) *max_linked = 0;
  std::vector<Pose> gt;
  std::map<int, Pose> smoothed;  // by scan: keyscans leave the window late
  for (int i = 0; i < s.num_scans(); ++i) {
    const sim::SimScan scan = s.scan(i);
    gt.push_back(scan.pose);
    est.register_scan(scan.scan, scan.stamp);
    estimated += est.last_stats().velocity_estimated ? 1 : 0;
    if (max_linked) *max_linked = std::max(*max_linked, est.last_stats().linked_sweeps);
    for (const SmoothedPose& p : est.pop_smoothed()) smoothed[p.scan] = p.pose;
  }
  for (const SmoothedPose& p : est.window_poses()) smoothed[p.scan] = p.pose;  // as smoothed so far
  double sum = 0;
  const int last = first_steps > 0 ? std::min(first_steps + 1, s.num_scans()) : s.num_scans();
  for (int i = 1; i < last; ++i) {
    const Pose e = (gt[static_cast<size_t>(i) - 1].inverse() * gt[static_cast<size_t>(i)]).inverse() *
                   (smoothed.at(i - 1).inverse() * smoothed.at(i));
    sum += e.translation().squaredNorm();
  }
  if (estimated_share) *estimated_share = static_cast<double>(estimated) / s.num_scans();
  return std::sqrt(sum / (last - 1));
}

// The defaults (estimated, behind the gate) against the option off, and the share of
// scans whose velocity was estimated.
struct GateRun {
  double e_on = 0, e_off = 0, share = 0;
};
GateRun on_and_off(const sim::Simulator& s) {
  Config on;
  on.num_threads = 1;
  Config off = on;
  off.estimate_scan_velocity = false;
  GateRun r;
  r.e_off = step_error(off, s);
  r.e_on = step_error(on, s, &r.share);
  return r;
}

TEST(ScanVelocityOnSimulation, HandheldWalkIsMoreAccurate) {
  const sim::Simulator s(sim::sim_case("campus", "os1-64", "handheld", 4.0));
  const GateRun r = on_and_off(s);
  std::printf("campus/os1-64/handheld 4 s, scan-to-scan error: previous velocity %.4f m, estimated %.4f m (%.0f%% of scans)\n",
              r.e_off, r.e_on, 100 * r.share);
  EXPECT_LT(r.e_on, 0.7 * r.e_off);  // measured 0.0038 (0.0076 without joint_deskew) against 0.0079 m
  // All but the first three scans (no velocity before) and at most one more: early in the
  // walk the window's RMS velocity change is near the gate's 4 deg/s (with the midpoints,
  // sweep_midpoint_scale, scan 6 falls under it: 36 of 40).
  EXPECT_GE(r.share, 0.9);
}

// With the scan's velocity estimated, each ICP iteration refines pose and velocity from the
// matches, then solves the pose with the window; the two can send the pose back and forth
// between two values millimetres apart. The loop has to see that cycle and stop, instead of
// running to max_num_rematches.
TEST(ScanVelocityOnSimulation, IcpLoopStopsWhenItCycles) {
  const sim::Simulator s(sim::sim_case("campus", "vlp16", "handheld", 5.0));
  Config c;
  c.num_threads = 1;
  Estimator est(c);
  int at_cap = 0, cycles = 0, estimated = 0;
  for (int i = 0; i < s.num_scans(); ++i) {
    const sim::SimScan scan = s.scan(i);
    est.register_scan(scan.scan, scan.stamp);
    const ScanStats& st = est.last_stats();
    at_cap += st.icp_iterations >= c.max_num_rematches ? 1 : 0;
    cycles += st.icp_cycles;
    estimated += st.velocity_estimated ? 1 : 0;
  }
  std::printf("campus/vlp16/handheld 5 s: %d scans stopped on a cycle, %d at the cap, %d estimated\n", cycles,
              at_cap, estimated);
  EXPECT_GT(estimated, s.num_scans() / 2);
  EXPECT_GT(cycles, 0);
  EXPECT_EQ(at_cap, 0);
}

// The second scan's velocity is estimated too (start_second_scan_motion in window_solve.cpp):
// its loop converges with both sweeps rigid, then goes on from both deskewed with the chord,
// and the first sweep is linked with it in the smoother. On a fast ride the start's steps
// were the largest of the run: measured (4 s forest/hdl64 ATV, seeds 1-3), RMS error of the
// first five smoothed steps 4.8 / 8.6 / 5.3 cm while both sweeps stayed rigid until the
// third scan, 0.4 / 2.3 / 2.7 cm with this.
TEST(ScanVelocityOnSimulation, AFastRideIsDeskewedFromItsSecondScan) {
  Config c;
  c.num_threads = 1;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const sim::Simulator s(sim::sim_case("forest", "hdl64", "atv", 4.0, seed));
    const double e = step_error(c, s, nullptr, nullptr, 5);
    std::printf("forest/hdl64/atv 4 s seed %u: first five steps %.4f m RMS\n", seed, e);
    EXPECT_LT(e, 0.04) << "seed " << seed;
  }
}

// A car moving at constant velocity: the second scan's estimate must not undo the rigid
// start's consistency (estimated against the rigid first sweep, the velocity came out 0.0
// against 9.8 m/s and the first step 5-10 cm off), and the third scan's shut gate drops it
// (settle_second_scan), so nothing is linked.
TEST(ScanVelocityOnSimulation, ACarsSecondScanKeepsItsStart) {
  const sim::Simulator s(sim::sim_case("urban", "hdl64", "car", 3.0, 3));
  Config c;
  c.num_threads = 1;
  int max_linked = 0;
  const double first = step_error(c, s, nullptr, &max_linked, 1);
  std::printf("urban/hdl64/car 3 s seed 3: first step %.4f m off, at most %d sweeps linked\n", first, max_linked);
  EXPECT_LT(first, 0.01);  // measured 0.0015 m
  EXPECT_EQ(max_linked, 0);
}

// Without the gate a car's velocity is estimated too, and since the second scan's velocity
// and the cubic curve (scan_motion_history 2) that is more accurate there as well, at 1.6x
// the time (10 s, 10 cars at robust_scale_floor 0.25: smoothed RTE_1 x0.63, causal x0.52;
// docs/measurements.md). Here, scan to scan: 0.0014 against 0.0026 m (over the first 3 s even, 0.0014 / 0.0013).
TEST(ScanVelocityOnSimulation, WithoutTheGateACarsVelocityIsEstimated) {
  const sim::Simulator s(sim::sim_case("urban", "hdl64", "car", 10.0));
  Config c;
  c.num_threads = 1;
  double gated_share = 0, every_share = 0;
  const double gated = step_error(c, s, &gated_share);
  c.scan_velocity_gate_deg = 0;
  const double every = step_error(c, s, &every_share);
  std::printf("urban/hdl64/car 10 s: gate 0: estimated %.0f%% of scans, error %.4f m (gate 4 deg/s: %.0f%%, %.4f m)\n",
              100 * every_share, every, 100 * gated_share, gated);
  EXPECT_GT(every_share, 0.9);
  EXPECT_LT(every, 0.8 * gated);
}

// A car's previous sweeps' velocity is good to a few centimetres of deskew error (measured
// 0.009-0.014 m RMS on urban/hdl64): the gate stays shut after the start.
TEST(ScanVelocityOnSimulation, GateKeepsTheCarsPrediction) {
  const sim::Simulator s(sim::sim_case("urban", "hdl64", "car", 3.0));
  const GateRun r = on_and_off(s);
  std::printf("urban/hdl64/car 3 s: %.0f%% of scans estimated, error %.4f m (off %.4f m)\n", 100 * r.share, r.e_on,
              r.e_off);
  EXPECT_LT(r.share, 0.1);
  Config always;
  always.num_threads = 1;
  always.scan_velocity_gate_deg = 0;
  double all = 0;
  step_error(always, s, &all);
  EXPECT_GT(all, 0.9);  // the gate, not something else, decides
}

// scan_velocity_weak_ratio: along a corridor's axis the sweep's distortion cannot tell the
// velocity from the pose (the axis rests on a door frame or the far end, seen at about one
// time in the sweep). Without the hold, a 5 Hz walk's third scan estimated -2.6 m/s along
// the axis (the truth +1.3): deskewed with it, it pulled the next pose a sweep short and the
// run away (10 s: RTE_1 1.85 m, 0.015 with the hold; docs/measurements.md, deskew).
TEST(ScanVelocityOnSimulation, CorridorAxisKeepsThePredictedVelocity) {
  sim::SimOptions o = sim::sim_case("corridor", "os0-128", "handheld", 5.0, 2);
  o.rate_hz = 5.0;
  const sim::Simulator s(o);
  Config held;
  held.num_threads = 1;
  ASSERT_GT(held.scan_velocity_weak_ratio, 0.0);
  Config free = held;
  free.scan_velocity_weak_ratio = 0.0;
  const double e_held = step_error(held, s), e_free = step_error(free, s);
  std::printf("corridor/os0-128 5 Hz 5 s: step error with the hold %.4f m, without %.4f m\n", e_held, e_free);
  EXPECT_LT(e_held, 0.04);
  EXPECT_GT(e_free, 3 * e_held);
}

// joint_deskew (default): the sweeps whose velocity the gate estimates are then deskewed in
// the smoother, along the curve through the window poses (measured 10 s, campus seeds 1-3:
// smoothed RTE_1 1.9-2.4x lower than with the estimate alone; docs/measurements.md).
// Scan-to-scan errors with the defaults and with joint_deskew off.
std::pair<double, double> joint_on_off(const sim::Simulator& s) {
  Config on;
  on.num_threads = 1;
  Config off = on;
  off.joint_deskew = false;
  return {step_error(on, s), step_error(off, s)};
}

TEST(JointDeskewOnSimulation, HandheldWalkIsMoreAccurate) {
  const sim::Simulator s(sim::sim_case("campus", "os1-64", "handheld", 4.0));
  const auto [e_on, e_off] = joint_on_off(s);
  std::printf("campus/os1-64/handheld 4 s, scan-to-scan error: estimate only %.4f m, joint deskew %.4f m\n", e_off,
              e_on);
  EXPECT_LT(e_on, 0.75 * e_off);
}

// Config::sweep_curve_nodes: the joint-deskew curve through 2 (the chord), 4 and 5 window
// poses on the walk. The higher orders follow the walk's sway within the sweep.
TEST(JointDeskewOnSimulation, HigherCurveOrdersFollowTheWalk) {
  const sim::Simulator s(sim::sim_case("campus", "os1-64", "handheld", 3.0));
  std::array<double, 3> e{};
  const std::array<int, 3> nodes = {2, 4, 5};
  for (size_t i = 0; i < nodes.size(); ++i) {
    Config c;
    c.num_threads = 1;
    c.sweep_curve_nodes = nodes[i];
    e[i] = step_error(c, s);
  }
  std::printf("campus/os1-64/handheld 3 s, scan-to-scan error with 2 / 4 / 5 curve nodes: %.4f / %.4f / %.4f m\n", e[0],
              e[1], e[2]);
  EXPECT_LT(e[1], 0.9 * e[0]);
  EXPECT_LT(e[2], 0.9 * e[0]);
  EXPECT_LT(e[2], 1.1 * e[1]);
}

// Config::joint_deskew_sweeps (default 4): only the newest sweeps are deskewed in the full
// solve, the older ones keep their last keypoints; 0 re-deskews every sweep whose next scan
// is in the window (14 at most on this walk). Measured on the 16 walks and ATV rides of the
// docs/measurements.md, 10 s (2026-12-13): 4 against 0, RTE_1 x1.01, RTE_30 x0.47 (the rides), 0.6x the time
// a scan; on the walks alone re-deskewing every sweep is more accurate (campus/os1-64 RTE_1
// 0.73-0.83x), as here (0.0024 against 0.0020 m): the bound is what 4 may lose on a walk.
TEST(JointDeskewOnSimulation, OnlyTheNewestSweepsAreRedeskewed) {
  const sim::Simulator s(sim::sim_case("campus", "os1-64", "handheld", 3.0));
  Config newest;
  newest.num_threads = 1;
  Config every = newest;
  every.joint_deskew_sweeps = 0;
  int linked_newest = 0, linked_every = 0;
  const double e_newest = step_error(newest, s, nullptr, &linked_newest);
  const double e_every = step_error(every, s, nullptr, &linked_every);
  std::printf("campus/os1-64/handheld 3 s: at most %d / %d sweeps linked, scan-to-scan error %.4f / %.4f m\n",
              linked_newest, linked_every, e_newest, e_every);
  EXPECT_EQ(linked_newest, 4);
  EXPECT_GT(linked_every, 6);
  EXPECT_LT(e_newest, 1.35 * e_every);
}

// Where the gate stays shut nothing is linked: a car's trajectory is the same bit for bit.
TEST(JointDeskewOnSimulation, CarWithTheGateShutIsUnchanged) {
  const sim::Simulator s(sim::sim_case("urban", "hdl64", "car", 3.0));
  const auto [e_on, e_off] = joint_on_off(s);
  EXPECT_EQ(e_on, e_off);
}

// A sweep taken at once (every point time 0) has nothing to deskew and no velocity to see:
// with every deskew option on, a walk without distortion gives the trajectory of deskew off
// bit for bit, and no scan's velocity is estimated (before, the gate opened on the walk's
// motion and the joint solve ran on rigid sweeps: corridor walks 12 % apart, 0.73x the Hz).
TEST(JointDeskewOnSimulation, SweepsWithoutDistortionAreRigid) {
  sim::SimOptions o = sim::sim_case("campus", "vlp16", "handheld", 3.0);
  o.distortion = false;
  const sim::Simulator s(o);
  Config on;
  on.num_threads = 1;
  Config off = on;
  off.deskew = false;
  double share = 1.0;
  const double e_on = step_error(on, s, &share);
  EXPECT_EQ(e_on, step_error(off, s));
  EXPECT_EQ(share, 0.0);
  EXPECT_LT(e_on, 0.05);  // and it tracks
}

// Config::sweep_midpoint_scale: an ATV's roll and bounce change within a sweep faster than
// a curve through the sweeps' starts follows; a free midpoint per linked sweep follows it.
TEST(JointDeskewOnSimulation, MidpointsFollowAnAtvWithinTheSweep) {
  const sim::Simulator s(sim::sim_case("forest", "hdl64", "atv", 4.0, 2));
  Config with;
  with.num_threads = 2;
  Config without = with;
  without.sweep_midpoint_scale = 0.0;
  const double e_with = step_error(with, s), e_without = step_error(without, s);
  std::printf("forest/hdl64/atv 4 s: scan-to-scan error with midpoints %.4f m, without %.4f m\n", e_with, e_without);
  // Measured 0.0394 against 0.0461 m (seeds 3 and 4: 0.0208 / 0.0232, 0.0534 / 0.0593).
  EXPECT_LT(e_with, 0.95 * e_without);
}

// The midpoint prior's sigma grows with (T / 0.1 s)^2: at 5 Hz a curve through the sweep
// starts misses more within a sweep than the velocity change per sweep says. The default
// against the scale that gives the 10 Hz sigma at 5 Hz (0.1 / 4), a 5 s ATV ride.
TEST(JointDeskewOnSimulation, MidpointsLoosenWithTheSweepTime) {
  sim::SimOptions o = sim::sim_case("campus", "pandarxt32", "atv", 5.0, 2);
  o.rate_hz = 5.0;
  const sim::Simulator s(o);
  Config scaled;
  scaled.num_threads = 2;
  Config fixed = scaled;
  fixed.sweep_midpoint_scale = scaled.sweep_midpoint_scale / 4;
  const double e_scaled = step_error(scaled, s), e_fixed = step_error(fixed, s);
  std::printf("campus/pandarxt32/atv 5 Hz 5 s: scan-to-scan error %.4f m (the 10 Hz sigma: %.4f m)\n", e_scaled,
              e_fixed);
  // Measured 0.0266 against 0.0363 m (seed 1: 0.0171 / 0.0193; campus/vlp16 walk 0.0515 / 0.0627).
  EXPECT_LT(e_scaled, 0.9 * e_fixed);
}

}  // namespace
}  // namespace form
