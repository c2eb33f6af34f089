// estimate_scan_velocity on a simulated handheld walk (OS1-64): the newest scan's velocity
// from its own distortion instead of the previous sweeps' makes the smoothed trajectory
// more accurate (measured 10 s, 3 seeds: smoothed RTE_1 2.6-3.5x lower; README). Off by
// default: it loses on a VLP-16 car and in a corridor.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "form/estimator.hpp"
#include "form_sim/simulator.hpp"

namespace form {
namespace {

// RMS of the scan-to-scan position error of the smoothed poses [m].
double step_error(const Config& c, const sim::Simulator& s) {
  Estimator est(c);
  std::vector<Pose> gt;
  std::map<int, Pose> smoothed;  // by scan: keyscans leave the window late
  for (int i = 0; i < s.num_scans(); ++i) {
    const sim::SimScan scan = s.scan(i);
    gt.push_back(scan.pose);
    est.register_scan(scan.scan, scan.stamp);
    for (const SmoothedPose& p : est.pop_smoothed()) smoothed[p.scan] = p.pose;
  }
  for (const SmoothedPose& p : est.window_poses()) smoothed[p.scan] = p.pose;  // as smoothed so far
  double sum = 0;
  for (int i = 1; i < s.num_scans(); ++i) {
    const Pose e = (gt[static_cast<size_t>(i) - 1].inverse() * gt[static_cast<size_t>(i)]).inverse() *
                   (smoothed.at(i - 1).inverse() * smoothed.at(i));
    sum += e.translation().squaredNorm();
  }
  return std::sqrt(sum / (s.num_scans() - 1));
}

TEST(ScanVelocityOnSimulation, HandheldWalkIsMoreAccurate) {
  sim::SimOptions o;
  o.scene = "campus";
  o.sensor = "os1-64";
  o.motion = "handheld";
  o.duration = 4.0;
  const sim::Simulator s(o);
  Config off;
  off.num_threads = 1;
  Config on = off;
  on.estimate_scan_velocity = true;
  const double e_off = step_error(off, s), e_on = step_error(on, s);
  std::printf("campus/os1-64/handheld 4 s, scan-to-scan error: previous velocity %.4f m, estimated %.4f m\n", e_off,
              e_on);
  EXPECT_LT(e_on, 0.7 * e_off);  // measured 0.0088 against 0.0136 m
}

}  // namespace
}  // namespace form
