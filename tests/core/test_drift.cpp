// Drift of the absolute covariances (drift.hpp): hand-computed accumulation, and in the
// estimator it enters the absolute covariances only, never the relative ones.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>

#include "form/config.hpp"
#include "form/drift.hpp"
#include "form/error.hpp"
#include "form/estimator.hpp"
#include "synthetic_scene.hpp"

namespace form {
namespace {

Pose translation(double x, double y, double z) {
  Pose p = Pose::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

Pose yaw(double a) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

// Two straight steps of 1 m and 2 m along x: the position variance adds up (3 s_p^2); the
// rotation variance too (3 s_r^2), and the first step's rotation error, carried 2 m
// forward, moves the end sideways: y and z variance (2 m)^2 s_r^2, correlated with the
// rotation about z and y. Nothing else.
TEST(Drift, TwoStraightStepsAddTheHandComputedVariance) {
  DriftRates r;
  r.position = 0.1;   // 0.01 m^2 per metre
  r.rotation = 0.01;  // 1e-4 rad^2 per metre
  const std::vector<PathPose> path = {{translation(0, 0, 0), 0.0, 0.0},
                                      {translation(1, 0, 0), 1.0, 0.0},
                                      {translation(3, 0, 0), 3.0, 0.0}};
  const std::vector<Matrix6d> Q = drift_along(path, r);
  ASSERT_EQ(Q.size(), 3u);
  EXPECT_EQ(Q[0], Matrix6d::Zero());
  Matrix6d q1 = Matrix6d::Zero();
  q1.diagonal() << 1e-4, 1e-4, 1e-4, 0.01, 0.01, 0.01;
  EXPECT_TRUE(Q[1].isApprox(q1, 1e-12)) << Q[1];
  // Q2 = J Q1 J^T + q(2 m), J = [I 0; -[t]x I], t = (2, 0, 0).
  Matrix6d q2 = Matrix6d::Zero();
  q2.diagonal() << 3e-4, 3e-4, 3e-4, 0.03, 0.03 + 4e-4, 0.03 + 4e-4;
  // Position error from the rotation error: -[t]x w = (0, 2 w_z, -2 w_y).
  q2(4, 2) = q2(2, 4) = 2e-4;
  q2(5, 1) = q2(1, 5) = -2e-4;
  EXPECT_TRUE(Q[2].isApprox(q2, 1e-12)) << Q[2] << "\n\n" << q2;
}

// The turning term: pure rotations of 0.3 and 0.2 rad add t^2 x 0.5 rad, whatever the
// axes (isotropic variance is invariant under the carrying rotation).
TEST(Drift, TurningAddsPerRadian) {
  DriftRates r;
  r.turn_position = 0.05;
  r.turn_rotation = 0.02;
  const PathPose a{Pose::Identity()};
  const PathPose b = path_step(a, yaw(0.3));
  const PathPose c = path_step(b, yaw(0.3) * Pose(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX())));
  EXPECT_NEAR(b.turn, 0.3, 1e-12);
  EXPECT_NEAR(c.turn, 0.5, 1e-12);
  EXPECT_NEAR(c.distance, 0.0, 1e-12);
  const Matrix6d Q = drift_along({a, b, c}, r).back();
  Matrix6d expected = Matrix6d::Zero();
  expected.diagonal() << 0.5 * 4e-4, 0.5 * 4e-4, 0.5 * 4e-4, 0.5 * 25e-4, 0.5 * 25e-4, 0.5 * 25e-4;
  EXPECT_TRUE(Q.isApprox(expected, 1e-12)) << Q;
}

// The step uses the path travelled between the poses (here: a vibration that turned back
// and forth, 0.4 rad in all), not the chord (no net motion).
TEST(Drift, UsesThePathNotTheChord) {
  DriftRates r;
  r.turn_rotation = 0.1;
  const Matrix6d Q = drift_along({{Pose::Identity(), 0.0, 1.0}, {Pose::Identity(), 0.0, 1.4}}, r).back();
  Matrix6d expected = Matrix6d::Zero();
  expected.diagonal().head<3>().setConstant(0.4 * 0.01);
  EXPECT_TRUE(Q.isApprox(expected, 1e-12)) << Q;
  EXPECT_EQ(drift_step(0.0, 0.0, r), Matrix6d::Zero());  // standing still adds nothing
}

// Along a weak direction: a step of 2 m ending at a scan whose weak axis is y (sensor axes),
// half weak (|w|^2 = 0.5), adds s_w^2 x 2 x 0.5 to the y position variance and nothing else;
// the next straight step, with nothing weak, carries it unchanged.
TEST(Drift, AWeakDirectionGrowsWithTheDistanceAlongItsAxisOnly) {
  DriftRates r;
  r.weak_position = 0.1;
  PathPose a{translation(0, 0, 0), 0.0, 0.0}, b{translation(2, 0, 0), 2.0, 0.0}, c{translation(3, 0, 0), 3.0, 0.0};
  b.weak = std::sqrt(0.5) * Eigen::Vector3d::UnitY();
  const std::vector<Matrix6d> Q = drift_along({a, b, c}, r);
  Matrix6d expected = Matrix6d::Zero();
  expected(4, 4) = 0.01 * 2.0 * 0.5;
  EXPECT_TRUE(Q[1].isApprox(expected, 1e-12)) << Q[1];
  EXPECT_TRUE(Q[2].isApprox(expected, 1e-12)) << Q[2];
  EXPECT_FALSE(r.zero());
  // A weak axis turned with the sensor: the variance lies along it in the sensor axes.
  const Eigen::Vector3d w = Eigen::Vector3d(1, 1, 0).normalized();
  const Matrix6d S = drift_step(4.0, 0.0, r, w);
  EXPECT_NEAR(S(3, 3), 0.01 * 4.0 * 0.5, 1e-15);
  EXPECT_NEAR(S(3, 4), 0.01 * 4.0 * 0.5, 1e-15);
  EXPECT_NEAR((S.topLeftCorner<3, 3>().norm()), 0.0, 1e-15);
}

TEST(Drift, RatesFromTheConfig) {
  Config c;
  c.drift_sigma = 0.2;
  c.drift_sigma_deg = 1.0;
  c.drift_turn_sigma = 0.3;
  c.drift_turn_sigma_deg = 2.0;
  c.drift_weak_sigma = 0.4;
  const DriftRates r = drift_rates(c);
  EXPECT_EQ(r.weak_position, 0.4);
  EXPECT_EQ(r.position, 0.2);
  EXPECT_NEAR(r.rotation, std::numbers::pi / 180.0, 1e-15);
  EXPECT_EQ(r.turn_position, 0.3);
  EXPECT_NEAR(r.turn_rotation, 2.0 * std::numbers::pi / 180.0, 1e-15);
  c.drift_turn_sigma = -1.0;
  EXPECT_THROW(validate(c), Error);
}

// In the estimator: the same run with and without drift gives the same poses and the same
// relative covariances, while each absolute covariance is larger (positive semidefinite
// difference, nonzero once the sensor has turned).
TEST(Drift, OnlyTheAbsoluteCovariancesGrow) {
  const test::StreetScene scene(3);
  const test::Sensor sensor;
  Config off;
  off.compute_covariance = true;
  off.num_threads = 1;
  off.drift_turn_sigma = off.drift_turn_sigma_deg = off.drift_weak_sigma = 0.0;
  Config on = off;
  on.drift_sigma = 0.05;
  on.drift_sigma_deg = 0.1;
  on.drift_turn_sigma = 0.1;
  on.drift_turn_sigma_deg = 1.0;
  Estimator a(off), b(on);
  for (int i = 0; i < 15; ++i) {
    const double t = 0.1 * i;
    const Scan scan = test::render(scene, sensor, test::street_pose(t), 0.02, 100u + static_cast<unsigned>(i));
    const Pose xa = a.register_scan(scan, t), xb = b.register_scan(scan, t);
    EXPECT_TRUE(xa.isApprox(xb, 1e-12)) << i;
    if (i == 0) continue;
    for (int lag : {1, 5}) {
      if (i - lag < 0) continue;
      EXPECT_TRUE(a.relative_covariance(i - lag).isApprox(b.relative_covariance(i - lag), 1e-9)) << i << " " << lag;
    }
    const Matrix6d d = b.current_covariance() - a.current_covariance();
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix6d>(d).eigenvalues().minCoeff(), -1e-12) << i;
    if (i > 1) {
      EXPECT_GT(d.trace(), 0.05 * 0.05 * 3 * 0.5) << i;  // at least 0.5 m travelled by then
    }
  }
}

}  // namespace
}  // namespace form
