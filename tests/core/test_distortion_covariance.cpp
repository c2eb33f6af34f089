// The motion-distortion part of the covariances: the per-sweep velocity change from the
// window's poses (hand-computed cases), the weights of the model, and the consider
// covariance against its explicit formula.
#include <gtest/gtest.h>

#include <cmath>

#include "form/covariance.hpp"
#include "form/distortion_covariance.hpp"
#include "form/error.hpp"

namespace form {
namespace {

std::vector<DistortionScan> along(const std::vector<int>& ids, const auto& pose_at) {
  std::vector<DistortionScan> out;
  for (int id : ids) out.push_back({id, 0.1 * id, pose_at(0.1 * id)});
  return out;
}

TEST(DistortionCovariance, ConstantVelocityHasNoVelocityChange) {
  Vector6d v;
  v << 0.3, -0.2, 0.5, 4.0, 1.0, -0.5;  // body velocity [rad/s; m/s]
  // Constant body velocity: every sweep applies the same increment in the sensor's axes.
  std::vector<Pose> path = {retract(Pose::Identity(), (Vector6d() << 0.1, 0.2, 0.3, 1, 2, 3).finished())};
  for (int i = 1; i < 5; ++i) path.push_back(retract(path.back(), 0.1 * v));
  const auto s = along({0, 1, 2, 3, 4}, [&](double t) { return path[static_cast<size_t>(std::lround(t * 10))]; });
  EXPECT_LT(velocity_change_variance(s).norm(), 1e-20);
  EXPECT_LT(distortion_covariance(s).norm(), 1e-20);
}

TEST(DistortionCovariance, ConstantAccelerationHandComputed) {
  // x = a t^2 / 2 with a = 2 m/s^2, sweeps of 0.1 s: chord velocities 0.1, 0.3, 0.5 m/s,
  // so nu = 0.2 m/s x 0.1 s = 0.02 m at every step and E[nu^2] = 4e-4 m^2.
  const auto s = along({0, 1, 2, 3}, [](double t) {
    Pose X = Pose::Identity();
    X.translation().x() = t * t;
    return X;
  });
  Vector6d expected = Vector6d::Zero();
  expected(3) = 4e-4;
  EXPECT_TRUE(velocity_change_variance(s).isApprox(expected, 1e-9));
  // Deskewed with the previous sweep's velocity: off by nu / 2 on average.
  const Matrix6d D = distortion_covariance(s);
  EXPECT_NEAR(D(3, 3), 4e-4 / 4, 1e-15);
  EXPECT_NEAR(D.norm(), 4e-4 / 4, 1e-15);  // nothing else
}

TEST(DistortionCovariance, OnlyRunsOfConsecutiveScansCount) {
  const auto accel = [](double t) {
    Pose X = Pose::Identity();
    X.translation().y() = t * t;  // nu = 0.02 m, as above
    return X;
  };
  // No three in a row (the start of a run): the motion of the newest pair, a change
  // from rest: y 0.09 -> 0.16 m between scans 3 and 4 (0.36 -> 0.49 for 6 -> 7 below).
  EXPECT_NEAR(velocity_change_variance(along({0, 1, 3, 4}, accel))(4), 0.07 * 0.07, 1e-12);
  EXPECT_NEAR(velocity_change_variance(along({6, 7}, accel))(4), 0.13 * 0.13, 1e-12);
  EXPECT_EQ(velocity_change_variance(along({0, 2}, accel)), Vector6d::Zero());
  EXPECT_EQ(velocity_change_variance({}), Vector6d::Zero());
  // A keyscan far back, then a run: the keyscan does not enter.
  EXPECT_NEAR(velocity_change_variance(along({0, 7, 8, 9}, accel))(4), 4e-4, 1e-12);
}

Eigen::MatrixXd random_psd(int n, int rank, unsigned seed) {
  std::srand(seed);
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, rank);
  return A * A.transpose();
}

TEST(DistortionCovariance, ConsiderCovarianceIsTheExplicitFormula) {
  const int n = 18;
  const Eigen::MatrixXd F = random_psd(n, 12, 5);                  // rank-deficient, like match factors
  const Eigen::MatrixXd H = F + 4.0 * Eigen::MatrixXd::Identity(n, n);  // plus priors
  std::vector<Matrix6d> D;
  for (unsigned k = 0; k < 3; ++k) D.push_back(Matrix6d(random_psd(6, 6, 10 + k)));
  Eigen::MatrixXd Dfull = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < 3; ++k) Dfull.block<6, 6>(6 * k, 6 * k) = D[static_cast<size_t>(k)];
  const Eigen::MatrixXd inv = H.inverse();
  const Eigen::MatrixXd expected = inv + inv * F * Dfull * F * inv;

  const WindowCovariance cov(H, F, D, {2, 3, 7});
  EXPECT_TRUE(cov.marginal(3).isApprox(Matrix6d(expected.block<6, 6>(6, 6)), 1e-9));
  const Eigen::MatrixXd j = cov.joint({7, 2});
  EXPECT_TRUE(j.block(0, 6, 6, 6).isApprox(expected.block(12, 0, 6, 6), 1e-9));
  EXPECT_TRUE(WindowCovariance(H, F, D, {2, 3, 7}, 2.0).marginal(7).isApprox(2.0 * cov.marginal(7), 1e-12));
  // Zero distortion: the information alone.
  const WindowCovariance plain(H, F, std::vector<Matrix6d>(3, Matrix6d::Zero()), {2, 3, 7});
  EXPECT_TRUE(plain.marginal(2).isApprox(Matrix6d(inv.block<6, 6>(0, 0)), 1e-9));
  EXPECT_THROW(WindowCovariance(H, F, std::vector<Matrix6d>(2, Matrix6d::Zero()), {2, 3, 7}), Error);
  EXPECT_THROW(WindowCovariance(H, Eigen::MatrixXd::Zero(6, 6), D, {2, 3, 7}), Error);
}

// Estimated velocities: D = diag(mean of the squared checks) / 4, by hand.
TEST(DistortionCovariance, EstimatedVelocityFromChordChecks) {
  Vector6d a, b;
  a << 0.01, 0.04, 0.09, 1.0, 0.0, 4.0;
  b << 0.03, 0.00, 0.01, 3.0, 2.0, 0.0;
  const Matrix6d D = estimated_distortion_covariance({a, b});
  Vector6d expected;
  expected << 0.005, 0.005, 0.0125, 0.5, 0.25, 0.5;
  EXPECT_TRUE(D.diagonal().isApprox(expected, 1e-12)) << D.diagonal().transpose();
  EXPECT_EQ((D - Matrix6d(D.diagonal().asDiagonal())).norm(), 0.0);
  EXPECT_EQ(estimated_distortion_covariance({}).norm(), 0.0);
}

TEST(DistortionCovariance, IsotropicBlocksTakeEachBlocksLargest) {
  Matrix6d D = Matrix6d::Zero();
  D.diagonal() << 0.01, 0.04, 0.0, 0.25, 1e-6, 0.5;
  const Matrix6d I = isotropic_blocks(D);
  Vector6d expected;
  expected << 0.04, 0.04, 0.04, 0.5, 0.5, 0.5;
  EXPECT_EQ(I.diagonal(), expected);
  EXPECT_EQ((I - Matrix6d(I.diagonal().asDiagonal())).norm(), 0.0);
}

}  // namespace
}  // namespace form
