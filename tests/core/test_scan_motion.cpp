// The newest scan's pose and velocity refined together from its own distortion: on a
// synthetic sweep of three planes taken while the sensor moves, the Gauss-Newton steps
// recover the true velocity and pose from a start at rest; a tight prior holds the
// velocity at its prediction.
#include <gtest/gtest.h>

#include <random>
#include <span>

#include "form/scan_motion.hpp"

namespace form {
namespace {

struct Sweep {
  Features map, raw, query;
  FeatureTimes times;
  PairFactor factor;
};

// Points on the ground and two walls, seen from a sensor at X (sweep start) moving along
// `motion`: point i is measured at tau_i from the pose X * motion(tau_i).
template <class Motion>
Sweep make_sweep(const Pose& X, const Motion& motion) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-6.0, 6.0), t(0.0, 0.1);
  Sweep s;
  s.factor.query_scan = 1;
  s.factor.map_scan = 0;
  for (int i = 0; i < 3000; ++i) {
    Eigen::Vector3d P, n;
    switch (i % 3) {
      case 0: P = {u(rng), u(rng), -1.5}; n = {0, 0, 1}; break;
      case 1: P = {9.0, u(rng), 0.5 * u(rng)}; n = {-1, 0, 0}; break;
      default: P = {u(rng), -7.0, 0.5 * u(rng)}; n = {0, 1, 0}; break;
    }
    const double tau = t(rng);
    s.map.planar_points.push_back(P);  // map scan at the identity: world = its frame
    s.map.planar_normals.push_back(n);
    s.map.planar_index.push_back(i);
    s.raw.planar_points.push_back((X * motion(tau)).inverse() * P);
    s.raw.planar_normals.push_back(n);
    s.raw.planar_index.push_back(i);
    s.times.planar.push_back(static_cast<float>(tau));
    s.factor.planar.push_back({i, i});
  }
  return s;
}
// ... moving with constant body velocity v.
Sweep make_sweep(const Pose& X, const Vector6d& v) {
  return make_sweep(X, [&](double tau) { return motion_at(v, tau); });
}

struct Fit {
  Pose pose = Pose::Identity();
  Vector6d velocity = Vector6d::Zero();
};

// `iterations` steps from rest at the origin, the map scan at the identity.
Fit fit(Sweep& s, std::span<const PairFactor> factors, const ScanMotionPrior& prior, double planar_weight,
        double point_weight, int iterations, const ScanMotionCurve& curve = {}) {
  Fit f;
  deskew(s.raw, s.times, f.velocity, s.query);
  Window w;
  w.ids = {0, 1};
  w.poses = {Pose::Identity(), f.pose};
  w.features = {&s.map, &s.query};
  for (int it = 0; it < iterations; ++it) {
    refine_scan_motion(factors, w, s.raw, s.times, prior, curve, planar_weight, point_weight, RobustLoss{}, f.pose,
                       f.velocity, s.query);
  }
  return f;
}

ScanMotionPrior unknown() {
  ScanMotionPrior prior;
  prior.velocity_sigma.setConstant(1e3);  // nothing known
  prior.pose_sigma.setConstant(1e3);
  return prior;
}

TEST(ScanMotion, RecoversVelocityAndPoseFromADistortedSweep) {
  Vector6d v;
  v << 0.05, -0.1, 0.8, 6.0, 0.5, 0.2;  // a turning car: 0.8 rad/s yaw, 6 m/s
  const Pose X = retract(Pose::Identity(), (Vector6d() << 0.01, 0.02, 0.1, 0.4, -0.2, 0.1).finished());
  Sweep s = make_sweep(X, v);
  const Fit f = fit(s, {&s.factor, 1}, unknown(), 1.0 / (0.1 * 0.1), 1.0, 15);
  EXPECT_LT((f.velocity - v).head<3>().norm(), 1e-3) << f.velocity.transpose();
  EXPECT_LT((f.velocity - v).tail<3>().norm(), 1e-2) << f.velocity.transpose();
  EXPECT_LT(local(f.pose, X).norm(), 1e-4);
}

TEST(ScanMotion, ManyFactorsMixingPlanarAndPointMatches) {
  // The same sweep split into factors of 93 planar and 1 point match each (the point match
  // is a planar keypoint used as a point too), so residual rows of both kinds alternate
  // across the accumulation's blocks of 96 rows (93 + 3 fill one exactly); the result must
  // not depend on that.
  Vector6d v;
  v << -0.1, 0.05, -0.6, 3.0, -1.0, 0.1;
  const Pose X = retract(Pose::Identity(), (Vector6d() << 0.0, 0.01, -0.05, 0.2, 0.1, 0.0).finished());
  Sweep s = make_sweep(X, v);
  s.map.point_points = s.map.planar_points;
  s.raw.point_points = s.raw.planar_points;
  s.raw.point_index = s.raw.planar_index;
  s.times.point = s.times.planar;
  std::vector<PairFactor> factors;
  for (size_t i = 0; i < s.factor.planar.size(); ++i) {
    if (i % 94 == 0) factors.push_back({1, 0, {}, {}});
    if (i % 94 == 93) factors.back().point.push_back(s.factor.planar[i]);
    else factors.back().planar.push_back(s.factor.planar[i]);
  }
  const Fit f = fit(s, factors, unknown(), 100.0, 100.0, 15);
  EXPECT_LT((f.velocity - v).norm(), 1e-2) << f.velocity.transpose();
  EXPECT_LT(local(f.pose, X).norm(), 1e-4);
}

TEST(ScanMotion, CurveThroughEarlierPosesFollowsAVelocityChangeWithinTheSweep) {
  // The sensor brakes and turns within the sweep: its motion is the quadratic (cubic) through
  // the previous sweep's start (and the one before; held, as the window holds them), its own
  // start and the next start. With those poses in the curve the fit recovers the pose and the
  // chord to the next start; at constant velocity it cannot follow the bend and lands
  // centimetres off.
  const double T = 0.1;
  const Pose X = retract(Pose::Identity(), (Vector6d() << 0.01, -0.02, 0.05, 0.3, -0.1, 0.05).finished());
  Vector6d v, before, earlier;
  v << 0.1, 0.05, 0.9, 4.0, 0.8, 0.3;          // chord to the next start [rad/s; m/s]
  before << -0.2, 0.1, -0.6, 7.0, -0.4, 0.0;   // the previous sweep's
  earlier << 0.3, -0.1, -0.2, 6.0, 0.2, -0.3;  // the one before
  for (int previous : {1, 2}) {
    ScanMotionCurve curve;
    curve.period = T;
    curve.previous = previous;
    curve.t = {-T, -2 * T};
    curve.poses[0] = X * motion_at(before, T).inverse();
    curve.poses[1] = curve.poses[0] * motion_at(earlier, T).inverse();
    const SweepMotion truth(scan_motion_curve(curve, X, v));
    Sweep s = make_sweep(X, [&](double tau) { return truth.at(tau); });
    const Fit with = fit(s, {&s.factor, 1}, unknown(), 1.0 / (0.1 * 0.1), 1.0, 15, curve);
    EXPECT_LT((with.velocity - v).head<3>().norm(), 1e-3) << previous << ": " << with.velocity.transpose();
    EXPECT_LT((with.velocity - v).tail<3>().norm(), 1e-2) << previous << ": " << with.velocity.transpose();
    EXPECT_LT(local(with.pose, X).norm(), 1e-4) << previous;
    const Fit without = fit(s, {&s.factor, 1}, unknown(), 1.0 / (0.1 * 0.1), 1.0, 15);
    EXPECT_GT(local(without.pose, X).tail<3>().norm(), 0.01) << previous;
    EXPECT_GT(local(without.pose, X).norm(), 20 * local(with.pose, X).norm()) << previous;
  }
}

TEST(ScanMotion, TightPriorHoldsThePredictedVelocity) {
  Vector6d v = Vector6d::Zero();
  v(3) = 5.0;
  Sweep s = make_sweep(Pose::Identity(), v);
  ScanMotionPrior prior;  // predicted: at rest, certain
  prior.velocity_sigma.setConstant(1e-9);
  const Fit f = fit(s, {&s.factor, 1}, prior, 100.0, 1.0, 5);
  EXPECT_LT(f.velocity.norm(), 1e-6);
  // The pose then absorbs the mean distortion: half a sweep of 5 m/s forward.
  EXPECT_NEAR(f.pose.translation().x(), 0.25, 0.05);
}

TEST(ScanMotion, TranslationHoldKeepsOneAxisAtThePrediction) {
  // Config::scan_velocity_weak_ratio: information on the velocity's translation along one
  // axis holds that component at the prediction (4 m/s forward, the truth 6); the other
  // components are still recovered from the distortion, and without the hold all are.
  Vector6d v;
  v << 0.05, -0.1, 0.8, 6.0, 0.5, 0.2;
  Sweep s = make_sweep(Pose::Identity(), v);
  ScanMotionPrior prior = unknown();
  prior.velocity(3) = 4.0;
  const Fit free = fit(s, {&s.factor, 1}, prior, 100.0, 1.0, 15);
  EXPECT_NEAR(free.velocity(3), 6.0, 1e-2);
  prior.translation_hold = 1e8 * Eigen::Vector3d::UnitX() * Eigen::Vector3d::UnitX().transpose();
  const Fit held = fit(s, {&s.factor, 1}, prior, 100.0, 1.0, 15);
  EXPECT_NEAR(held.velocity(3), 4.0, 1e-3) << held.velocity.transpose();
  EXPECT_LT((held.velocity - v).head<3>().norm(), 2e-2) << held.velocity.transpose();  // of 0.8 rad/s
  EXPECT_NEAR(held.velocity(4), 0.5, 2e-2) << held.velocity.transpose();
  EXPECT_NEAR(held.velocity(5), 0.2, 2e-2) << held.velocity.transpose();
}

}  // namespace
}  // namespace form
