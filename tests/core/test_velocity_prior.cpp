// The constant-velocity prior between consecutive window poses (velocity_prior.hpp): zero
// residual at constant body velocity, a linear term whose gradient and Hessian are those of
// the weighted residual, and no term across a gap in the scan ids.
#include <gtest/gtest.h>

#include "form/velocity_prior.hpp"

namespace form {
namespace {

Vector6d twist() {
  Vector6d xi;
  xi << 0.3, -0.2, 0.5, 1.5, 0.4, -0.1;  // [rad/s; m/s]
  return xi;
}

// a, b, c at constant body velocity, with uneven stamps.
std::vector<DistortionScan> constant_motion(const Pose& start) {
  const double t[3] = {0.0, 0.1, 0.25};
  std::vector<DistortionScan> s;
  Pose X = start;
  for (int i = 0; i < 3; ++i) {
    if (i > 0) X = retract(X, twist() * (t[i] - t[i - 1]));
    s.push_back({7 + i, t[i], X});
  }
  return s;
}

TEST(VelocityPrior, ZeroAtConstantBodyVelocity) {
  Pose start = Pose::Identity();
  start.linear() = so3_exp(Eigen::Vector3d(0.2, -0.4, 1.0));
  start.translation() << 3, -1, 2;
  const auto s = constant_motion(start);
  EXPECT_LT(velocity_change(s[0], s[1], s[2]).norm(), 1e-12);
  // A change of velocity shows: c moved 1 cm further along b's x axis than constant velocity
  // puts it is a change of 1 cm over the sweep.
  auto moved = s;
  moved[2].pose.translation() += s[1].pose.linear() * Eigen::Vector3d(0.01, 0, 0);
  EXPECT_NEAR(velocity_change(moved[0], moved[1], moved[2])[3], 0.01, 1e-6);
}

// The term's cost 0.5 e'He + b'e is the weighted squared residual to second order: its gradient
// at e = 0 is that of 0.5 r' W r, and its value at a small step matches.
TEST(VelocityPrior, LinearTermMatchesTheResidual) {
  auto s = constant_motion(Pose::Identity());
  s[1].pose = retract(s[1].pose, (Vector6d() << 0.01, -0.02, 0.005, 0.02, -0.01, 0.03).finished());
  Vector6d sigma;
  sigma << 0.01, 0.01, 0.02, 0.005, 0.005, 0.01;
  const std::vector<LinearTerm> terms = velocity_prior_terms(s, sigma);
  ASSERT_EQ(terms.size(), 1u);
  const LinearTerm& t = terms[0];
  EXPECT_EQ(t.scans, (std::vector<int>{7, 8, 9}));
  const Vector6d w = sigma.cwiseInverse().cwiseAbs2();
  const auto cost = [&](const Eigen::VectorXd& e) {
    auto x = s;
    for (int i = 0; i < 3; ++i) x[static_cast<size_t>(i)].pose = retract(s[static_cast<size_t>(i)].pose, e.segment<6>(6 * i));
    const Vector6d r = velocity_change(x[0], x[1], x[2]);
    return 0.5 * r.dot(w.asDiagonal() * r);
  };
  const double c0 = cost(Eigen::VectorXd::Zero(18));
  for (int k = 0; k < 18; ++k) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(18);
    e[k] = 1e-6;
    const double numeric = (cost(e) - cost(-e)) / 2e-6;
    EXPECT_NEAR(t.b[k], numeric, 1e-4 * (1.0 + std::abs(numeric))) << k;
  }
  Eigen::VectorXd step(18);
  for (int k = 0; k < 18; ++k) step[k] = 1e-4 * ((k * 7) % 5 - 2);
  const double model = c0 + t.b.dot(step) + 0.5 * step.dot(t.H * step);
  EXPECT_NEAR(model, cost(step), 1e-6 * c0);
}

TEST(VelocityPrior, NoTermAcrossAGap) {
  auto s = constant_motion(Pose::Identity());
  s[2].id = 10;  // scan 9 is missing (a keyscan gap)
  EXPECT_TRUE(velocity_prior_terms(s, Vector6d::Constant(0.01)).empty());
  s[2].id = 9;
  s.push_back({10, 0.35, retract(s[2].pose, twist() * 0.1)});
  EXPECT_EQ(velocity_prior_terms(s, Vector6d::Constant(0.01)).size(), 2u);
}

}  // namespace
}  // namespace form
