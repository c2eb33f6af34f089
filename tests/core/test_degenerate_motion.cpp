// Degenerate geometry and long runs: the pose must not slide along a direction the scene
// does not constrain (the prediction prior), and the window must not drift as a whole.
#include <gtest/gtest.h>

#include <cstdio>

#include "form/estimator.hpp"
#include "synthetic_scene.hpp"

namespace form {
namespace {

// Ground and two walls, endless along x: x translation is unobservable.
test::StreetScene tunnel() {
  test::StreetScene s;
  s.boxes.clear();
  s.poles.clear();
  s.boxes.push_back({{-1e4, 4.0, 0.0}, {1e4, 5.0, 8.0}});
  s.boxes.push_back({{-1e4, -5.0, 0.0}, {1e4, -4.0, 8.0}});
  return s;
}

// A sensor standing still in the tunnel, with range noise; returns the largest |x| drift
// and the largest error in the observable directions (y, z).
std::pair<double, double> still_in_tunnel(const Config& config, int scans) {
  const test::StreetScene scene = tunnel();
  const test::Sensor sensor;
  Pose at = Pose::Identity();
  at.translation() = Eigen::Vector3d(0.0, 0.5, 1.8);
  Estimator est(config);
  double axial = 0.0, observable = 0.0;
  for (int i = 0; i < scans; ++i) {
    const Pose p = est.register_scan(test::render(scene, sensor, at, 0.03, 500u + static_cast<unsigned>(i)), 0.1 * i);
    axial = std::max(axial, std::abs(p.translation().x()));
    observable = std::max(observable, p.translation().tail<2>().norm());
  }
  return {axial, observable};
}

TEST(DegenerateMotion, StillSensorInATunnelDoesNotSlide) {
  const auto [axial, observable] = still_in_tunnel(Config(), 25);
  Config off;
  off.prediction_sigma = off.prediction_sigma_deg = 0.0;
  const auto [axial_off, observable_off] = still_in_tunnel(off, 25);
  std::printf("tunnel, 25 still scans: axial drift %.4f m with the prior, %.4f m without; y/z %.4f / %.4f m\n",
              axial, axial_off, observable, observable_off);
  // The walls and ground fix y, z and the rotation either way.
  EXPECT_LT(observable, 0.02);
  // Along the tunnel only weak cues (noisy normals) and the prediction hold the pose:
  // no slide (measured 3.1 mm a scan at most, 3 cm over 25 scans with 3 cm range noise).
  // The prior's own effect shows on the simulated corridor (HardScenes.LongCorridor:
  // 9.2 m max error without it, 0.98 m with it).
  EXPECT_LT(axial, 0.06);
}

TEST(DegenerateMotion, OldestWindowPoseHoldsTheGauge) {
  // The oldest window pose is held while newer scans are registered, so the window cannot
  // drift as a whole; it only changes when it leaves.
  const test::StreetScene scene(3);
  const test::Sensor sensor;
  Estimator est;
  int held = 0;
  SmoothedPose oldest{-1, 0.0, Pose::Identity()};
  for (int i = 0; i < 25; ++i) {
    est.register_scan(test::render(scene, sensor, test::street_pose(0.1 * i), 0.02, 700u + static_cast<unsigned>(i)), 0.1 * i);
    const SmoothedPose now = est.window_poses().front();
    if (now.scan == oldest.scan) {
      EXPECT_TRUE(now.pose.isApprox(oldest.pose, 0.0)) << "scan " << i;
      ++held;
    }
    oldest = now;
  }
  EXPECT_GT(held, 10);
}

TEST(DegenerateMotion, PredictionPriorDoesNotBiasAConstrainedDrive) {
  // On the street (every direction constrained) the prior moves the trajectory by far
  // less than the error itself.
  const test::StreetScene scene(3);
  const test::Sensor sensor;
  Config off;
  off.prediction_sigma = off.prediction_sigma_deg = 0.0;
  Estimator on_est, off_est(off);
  double diff = 0.0;
  for (int i = 0; i < 20; ++i) {
    const Pose gt = test::street_pose(0.1 * i);
    const Scan s = test::render(scene, sensor, gt, 0.02, 900u + static_cast<unsigned>(i));
    const Pose a = on_est.register_scan(s, 0.1 * i), b = off_est.register_scan(s, 0.1 * i);
    diff = std::max(diff, (a.translation() - b.translation()).norm());
  }
  EXPECT_LT(diff, 0.005);
}

}  // namespace
}  // namespace form
