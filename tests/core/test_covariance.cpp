// Marginal covariances: exact against closed-form inverses on hand-built problems, and
// the estimator's covariances are symmetric positive definite and grow with the sigmas.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "form/covariance.hpp"
#include "form/error.hpp"
#include "form/estimator.hpp"
#include "form/smoother.hpp"
#include "synthetic_scene.hpp"

namespace form {
namespace {

Eigen::MatrixXd random_spd(int n, unsigned seed) {
  std::srand(seed);
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, n);
  return A * A.transpose() + n * Eigen::MatrixXd::Identity(n, n);
}

bool is_spd(const Matrix6d& P) {
  if (!P.isApprox(P.transpose(), 1e-12)) return false;
  return Eigen::SelfAdjointEigenSolver<Matrix6d>(P).eigenvalues().minCoeff() > 0;
}

TEST(Covariance, BlocksOfTheInverse) {
  const Eigen::MatrixXd H = random_spd(18, 3);
  const WindowCovariance cov(H, {4, 7, 9});
  const Eigen::MatrixXd inv = H.inverse();
  EXPECT_TRUE(cov.marginal(7).isApprox(Matrix6d(inv.block<6, 6>(6, 6)), 1e-9));
  const Eigen::MatrixXd j = cov.joint({9, 4});
  EXPECT_TRUE(j.block(0, 0, 6, 6).isApprox(inv.block(12, 12, 6, 6), 1e-9));
  EXPECT_TRUE(j.block(0, 6, 6, 6).isApprox(inv.block(12, 0, 6, 6), 1e-9));
  EXPECT_TRUE(WindowCovariance(H, {4, 7, 9}, 3.0).marginal(9).isApprox(3.0 * cov.marginal(9), 1e-12));
  EXPECT_FALSE(cov.contains(5));
  EXPECT_THROW(cov.marginal(5), Error);
  EXPECT_THROW(WindowCovariance(H, {1, 2}), Error);
}

// One pose matched against a fixed map pose with six planar matches of known geometry:
// J_i = [p_i x n_i; n_i], so sum J^T J = [[I, Q], [Q^T, 2I]] with Q = sum (p_i x n_i) n_i^T
// a permutation (Q Q^T = I), and the covariance is sigma^2 [[2I, -Q], [-Q^T, I]].
TEST(Covariance, PlanarMatchesGiveTheAnalyticInverse) {
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY(), ez = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> pn = {{zero, ex}, {zero, ey}, {zero, ez},
                                                                       {ex, ey},   {ey, ez},   {ez, ex}};
  Features map, query;
  PairFactor f;
  f.query_scan = 1;
  f.map_scan = 0;
  for (const auto& [p, n] : pn) {
    f.planar.push_back({static_cast<int>(query.planar_points.size()), static_cast<int>(map.planar_points.size())});
    query.planar_points.push_back(p);
    query.planar_normals.push_back(n);
    map.planar_points.push_back(p);
    map.planar_normals.push_back(n);
  }
  Window w;
  w.ids = {0, 1};
  w.poses = {Pose::Identity(), Pose::Identity()};
  w.features = {&map, &query};
  const double sigma = 0.05;
  Terms t;
  t.factors = {&f};
  t.weight = 1.0 / (sigma * sigma);
  const DenseSystem sys = linearize(w, t);
  // The query pose alone (the map pose fixed), as the filtering ablation does.
  const WindowCovariance cov(sys.H.block(6, 6, 6, 6), {1});
  const Eigen::Matrix3d Q = ez * ey.transpose() + ex * ez.transpose() + ey * ex.transpose();
  Matrix6d expected;
  expected << 2 * Eigen::Matrix3d::Identity(), -Q, -Q.transpose(), Eigen::Matrix3d::Identity();
  expected *= sigma * sigma;
  EXPECT_TRUE(cov.marginal(1).isApprox(expected, 1e-6)) << cov.marginal(1) << "\n\n" << expected;
}

// A chain: prior on pose 0, a linear relative constraint to pose 1. The marginal of pose
// 1 is P0 + P01 (covariances add along a chain) in the linear case.
TEST(Covariance, LinearChainAddsCovariances) {
  const Matrix6d P0 = 1e-4 * Matrix6d::Identity();
  Matrix6d P01 = Matrix6d::Zero();
  P01.diagonal() << 1e-4, 2e-4, 3e-4, 1e-2, 2e-2, 3e-2;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(12, 12);
  const Matrix6d I01 = P01.inverse();
  H.block<6, 6>(0, 0) = P0.inverse() + I01;
  H.block<6, 6>(0, 6) = -I01;
  H.block<6, 6>(6, 0) = -I01;
  H.block<6, 6>(6, 6) = I01;
  const WindowCovariance cov(H, {0, 1});
  EXPECT_TRUE(cov.marginal(1).isApprox(P0 + P01, 1e-6));
}

TEST(Covariance, RelativeCovarianceOfIndependentPoses) {
  // Pose a exact, pose b uncertain: the relative covariance is that of b.
  Pose a = Pose::Identity(), b = Pose::Identity();
  a.linear() = so3_exp(Eigen::Vector3d(0.1, -0.2, 0.3));
  a.translation() << 1, 2, 3;
  b.linear() = so3_exp(Eigen::Vector3d(-0.3, 0.1, 0.2));
  b.translation() << -2, 1, 0.5;
  Eigen::Matrix<double, 12, 12> J = Eigen::Matrix<double, 12, 12>::Zero();
  const Matrix6d Pb = random_spd(6, 5);
  J.bottomRightCorner<6, 6>() = Pb;
  EXPECT_TRUE(relative_covariance(a, b, J).isApprox(Pb, 1e-12));
  // Numerically: how the relative pose moves (as an increment on it) when a moves.
  const Pose rel0 = a.inverse() * b;
  Matrix6d Ja;
  const double h = 1e-6;
  for (int i = 0; i < 6; ++i) {
    Vector6d d = Vector6d::Zero();
    d[i] = h;
    Ja.col(i) = (local(rel0, retract(a, d).inverse() * b) - local(rel0, retract(a, -d).inverse() * b)) / (2 * h);
  }
  J.setZero();
  const Matrix6d Pa = random_spd(6, 6);
  J.topLeftCorner<6, 6>() = Pa;
  EXPECT_TRUE(relative_covariance(a, b, J).isApprox(Ja * Pa * Ja.transpose(), 1e-6));
}

TEST(Covariance, WorldFrameRotatesBothHalves) {
  Pose X = Pose::Identity();
  X.linear() = so3_exp(Eigen::Vector3d(0, 0, M_PI / 2));
  Matrix6d P = Matrix6d::Zero();
  P.diagonal() << 1, 2, 3, 4, 5, 6;
  const Matrix6d W = covariance_in_world(X, P);
  // Sensor x is world y after a 90 degree yaw.
  EXPECT_NEAR(W(0, 0), 2, 1e-12);
  EXPECT_NEAR(W(1, 1), 1, 1e-12);
  EXPECT_NEAR(W(3, 3), 5, 1e-12);
  EXPECT_NEAR(W(4, 4), 4, 1e-12);
}

struct StreetRun {
  std::vector<Matrix6d> causal;
  std::vector<Matrix6d> relative;  // to the previous scan
  std::vector<SmoothedPose> smoothed;
};

StreetRun run_street(const Config& c, int n) {
  const test::StreetScene scene(3);
  const test::Sensor sensor;
  Estimator est(c);
  StreetRun out;
  for (int i = 0; i < n; ++i) {
    const double t = 0.1 * i;
    est.register_scan(test::render(scene, sensor, test::street_pose(t), 0.02, 100u + static_cast<unsigned>(i)), t);
    out.causal.push_back(est.current_covariance());
    if (i > 0) out.relative.push_back(est.relative_covariance(i - 1));
    for (const SmoothedPose& s : est.pop_smoothed()) out.smoothed.push_back(s);
  }
  for (const SmoothedPose& s : est.window_poses()) out.smoothed.push_back(s);
  return out;
}

TEST(Covariance, EstimatorCovariancesArePositiveAndGrowWithSigma) {
  Config c;
  c.compute_covariance = true;
  c.calibrated_covariance = false;  // the information part, which scales with the sigmas
  c.num_threads = 1;
  const StreetRun a = run_street(c, 15);
  // The first pose carries only its prior.
  EXPECT_TRUE(a.causal[0].isApprox(c.covariance_scale * c.first_pose_sigma * c.first_pose_sigma * Matrix6d::Identity(), 1e-6));
  for (const Matrix6d& P : a.causal) EXPECT_TRUE(is_spd(P));
  ASSERT_EQ(a.smoothed.size(), 15u);
  for (const SmoothedPose& s : a.smoothed) EXPECT_TRUE(is_spd(s.covariance)) << s.scan;
  // Uncertainty relative to the first pose grows with the distance travelled.
  EXPECT_GT(a.causal[14].trace(), a.causal[1].trace());

  Config loose = c;
  loose.feature_sigma = 2 * c.feature_sigma;
  loose.point_sigma = 2 * c.point_sigma;
  const StreetRun b = run_street(loose, 15);
  for (size_t k = 1; k < a.causal.size(); ++k) {
    // Twice the sigmas: the absolute covariance grows (not 4x: the first-pose prior,
    // which defines the world frame, does not scale), the scan-to-scan one by about 4x
    // (the matches barely change).
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix6d>(b.causal[k] - a.causal[k]).eigenvalues().minCoeff(), 0) << k;
    const double ratio = b.relative[k - 1].trace() / a.relative[k - 1].trace();
    EXPECT_GT(ratio, 3.5) << k;
    EXPECT_LT(ratio, 4.5) << k;
  }
}

// velocity_prior_scale steers the estimate only: its sigma is a rule of thumb, so the
// covariances keep the information of the matches and the other priors. Twice the sigmas then
// still give about 4x the scan-to-scan covariance (counting the prior, whose sigma does not
// scale, gave 2.2x, measured).
TEST(Covariance, VelocityPriorIsNotCountedInTheCovariance) {
  Config c;
  c.compute_covariance = true;
  c.calibrated_covariance = false;
  c.num_threads = 1;
  c.velocity_prior_scale = 2.0;
  const StreetRun a = run_street(c, 12);
  Config loose = c;
  loose.feature_sigma = 2 * c.feature_sigma;
  loose.point_sigma = 2 * c.point_sigma;
  const StreetRun b = run_street(loose, 12);
  for (size_t k = 3; k < a.causal.size(); ++k) {
    EXPECT_TRUE(is_spd(a.causal[k])) << k;
    const double ratio = b.relative[k - 1].trace() / a.relative[k - 1].trace();
    EXPECT_GT(ratio, 3.5) << k;
    EXPECT_LT(ratio, 4.5) << k;
  }
}

TEST(Covariance, OffByDefaultAndFilterModeIsConditional) {
  const test::StreetScene scene(3);
  const test::Sensor sensor;
  Estimator off{Config()};
  off.register_scan(test::render(scene, sensor, test::street_pose(0), 0.02, 100u), 0.0);
  EXPECT_THROW((void)off.current_covariance(), Error);
  EXPECT_TRUE(off.pop_smoothed().empty());
  EXPECT_EQ(off.window_poses()[0].covariance, Matrix6d::Zero());

  Config smooth;
  smooth.compute_covariance = true;
  smooth.num_threads = 1;
  Config filter = smooth;
  filter.disable_smoothing = true;
  Estimator s(smooth), f(filter);
  for (int i = 0; i < 6; ++i) {
    const double t = 0.1 * i;
    const Scan scan = test::render(scene, sensor, test::street_pose(t), 0.02, 100u + static_cast<unsigned>(i));
    s.register_scan(scan, t);
    f.register_scan(scan, t);
  }
  // Filtering: the newest pose given the fixed others, far tighter than the smoothed
  // marginal, which carries the uncertainty of the whole chain back to the first pose.
  EXPECT_LT(f.current_covariance().trace(), s.current_covariance().trace());
  EXPECT_TRUE(is_spd(f.relative_covariance(4)));
  EXPECT_TRUE(f.relative_covariance(4).isApprox(f.current_covariance(), 1e-12));
  // Smoothing: the relative covariance is a proper covariance. (It need not be tighter
  // than the world one this close to the tight first-pose prior: the lever arm of the
  // previous pose's rotation enters it.)
  EXPECT_TRUE(is_spd(s.relative_covariance(4)));
  EXPECT_THROW((void)s.relative_covariance(99), Error);
}

}  // namespace
}  // namespace form
