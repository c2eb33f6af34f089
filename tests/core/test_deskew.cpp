// Deskew: points measured while the sensor moves at constant velocity come back to the
// sweep-start frame.
#include <gtest/gtest.h>

#include "form/deskew.hpp"

namespace form {
namespace {

TEST(Deskew, ConstantVelocityPointsReturnToSweepStartFrame) {
  Vector6d v;
  v << 0.1, -0.05, 0.8, 10.0, 0.5, -0.2;  // rad/s and m/s, body frame
  Features raw;
  FeatureTimes times;
  std::vector<Eigen::Vector3d> world;
  for (int i = 0; i < 50; ++i) {
    const double tau = 0.002 * i;  // within a 0.1 s sweep
    const Eigen::Vector3d w(5.0 + i, -3.0 + 0.2 * i, 1.0 - 0.05 * i);
    const Eigen::Vector3d n = Eigen::Vector3d(1, 0.2 * i, -1).normalized();
    const Pose X = motion_at(v, tau);  // sensor pose at tau, sweep start = identity
    raw.planar_points.push_back(X.inverse() * w);
    raw.planar_normals.push_back(X.linear().transpose() * n);
    raw.point_points.push_back(X.inverse() * w);
    times.planar.push_back(static_cast<float>(tau));
    times.point.push_back(static_cast<float>(tau));
    world.push_back(w);
  }
  Features out;
  deskew(raw, times, v, out);
  for (int i = 0; i < 50; ++i) {
    // float times: 1e-8 s of rounding at 10 m/s
    EXPECT_LT((out.planar_points[static_cast<size_t>(i)] - world[static_cast<size_t>(i)]).norm(), 1e-5);
    EXPECT_LT((out.point_points[static_cast<size_t>(i)] - world[static_cast<size_t>(i)]).norm(), 1e-5);
    EXPECT_LT((out.planar_normals[static_cast<size_t>(i)] - Eigen::Vector3d(1, 0.2 * i, -1).normalized()).norm(), 1e-6);
  }
  // Zero velocity or no times: a copy.
  deskew(raw, FeatureTimes{}, v, out);
  EXPECT_EQ(out.planar_points, raw.planar_points);
}

TEST(Deskew, VelocityBetweenPosesRoundTrips) {
  Vector6d d;
  d << 0.02, -0.01, 0.1, 1.0, 0.1, 0.0;
  const Pose a = retract(Pose::Identity(), Vector6d::Constant(0.3));
  const Pose b = retract(a, d);
  const Vector6d v = velocity_between(a, 2.0, b, 2.1);
  EXPECT_LT((v * 0.1 - d).norm(), 1e-12);
  EXPECT_TRUE(velocity_between(a, 2.0, b, 2.0).isZero());  // no time step: no motion
}

// The slope through the previous, own and next poses: exact at constant velocity (even or
// uneven stamps), and at constant acceleration with even stamps the velocity at own's time,
// where the chord to the next pose gives the mean over the next sweep.
TEST(Deskew, VelocityThroughThreePoses) {
  Vector6d v;
  v << 0.2, -0.1, 0.6, 8.0, -0.4, 0.1;
  const Pose own = retract(Pose::Identity(), (Vector6d() << 0.1, 0.0, -0.3, 1.0, 2.0, 0.5).finished());
  for (const auto& [tp, tn] : {std::pair{-0.1, 0.1}, std::pair{-0.13, 0.09}}) {
    const Vector6d got = velocity_through(own * motion_at(v, tp), 5.0 + tp, own, 5.0, own * motion_at(v, tn), 5.0 + tn);
    EXPECT_LT((got - v).norm(), 1e-9) << tp << " " << tn;
  }
  // Translation x(t) = v t + a t^2 / 2 along the body axes, no rotation: hand-computed
  // slope (x(T) - x(-T)) / 2T = v, the chord to the next pose v + a T / 2.
  const Eigen::Vector3d vt(8.0, 0.5, -0.2), a(2.0, -1.0, 0.5);
  const double T = 0.1;
  auto at = [&](double t) {
    Pose P = own;
    P.translation() += own.linear() * (vt * t + 0.5 * a * t * t);
    return P;
  };
  const Vector6d got = velocity_through(at(-T), -T, at(0.0), 0.0, at(T), T);
  EXPECT_LT(got.head<3>().norm(), 1e-12);
  EXPECT_LT((got.tail<3>() - vt).norm(), 1e-9);
  const Vector6d chord = velocity_between(at(0.0), 0.0, at(T), T);
  EXPECT_LT((chord.tail<3>() - (vt + 0.5 * a * T)).norm(), 1e-9);
  // Coincident stamps: no slope.
  EXPECT_TRUE(velocity_through(own, 1.0, own, 1.0, own, 1.0).isZero());
}

TEST(Deskew, FeatureTimesComeFromTheGrid) {
  std::vector<Eigen::Vector3f> pts(6, Eigen::Vector3f(1, 2, 3));
  const Scan scan = make_scan(2, 3, pts, {0.f, 0.01f, 0.02f, 0.03f, 0.04f, 0.05f});
  Features f;
  f.planar_index = {4, 1};
  f.point_index = {5};
  const FeatureTimes t = feature_times(scan, f);
  EXPECT_EQ(t.planar, (std::vector<float>{0.04f, 0.01f}));
  EXPECT_EQ(t.point, (std::vector<float>{0.05f}));
  EXPECT_TRUE(feature_times(make_scan(2, 3, pts), f).empty());
  // One time for every feature (a sweep taken at once): nothing to deskew, treated as rigid.
  EXPECT_TRUE(feature_times(make_scan(2, 3, pts, std::vector<float>(6, 0.f)), f).empty());
  EXPECT_TRUE(feature_times(make_scan(2, 3, pts, {0.f, 0.03f, 0.f, 0.f, 0.03f, 0.03f}), f).empty());
}

}  // namespace
}  // namespace form
