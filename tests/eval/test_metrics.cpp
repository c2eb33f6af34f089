// RTE / ATE on hand-computed trajectories.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "form/error.hpp"
#include "form_eval/metrics.hpp"

namespace {

using form::Pose;
using form::eval::Aligned;

constexpr double kDeg = 180.0 / std::numbers::pi;

Pose pose_at(double x, double y, double z, double yaw) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

// Already-matched pairs along x (no rotation), stamps 0.1 s apart.
Aligned along_x(const std::vector<double>& gt_x, const std::vector<double>& est_x) {
  Aligned a;
  for (std::size_t k = 0; k < gt_x.size(); ++k) {
    a.gt.push_back(pose_at(gt_x[k], 0, 0, 0));
    a.est.push_back(pose_at(est_x[k], 0, 0, 0));
    a.stamps.push_back(0.1 * static_cast<double>(k));
    a.est_stamps.push_back(0.1 * static_cast<double>(k));
  }
  return a;
}

TEST(PoseError, MetresAndDegrees) {
  const auto e = form::eval::pose_error(Pose::Identity(), pose_at(3, 4, 0, EIGEN_PI / 2));
  EXPECT_DOUBLE_EQ(e.trans_m, 5.0);
  EXPECT_NEAR(e.rot_deg, 90.0, 1e-12);
  EXPECT_NEAR(form::eval::pose_error(Pose::Identity(), pose_at(0, 0, 0, EIGEN_PI)).rot_deg, 180.0, 1e-9);
  // Error is expressed in a's frame: a^-1 b.
  const auto f = form::eval::pose_error(pose_at(0, 0, 0, EIGEN_PI / 2), pose_at(0, 1, 0, EIGEN_PI / 2));
  EXPECT_NEAR(f.trans_m, 1.0, 1e-12);
  EXPECT_NEAR(f.rot_deg, 0.0, 1e-12);
}

TEST(Rte, TenPercentScaleDriftOnAStraightLine) {
  std::vector<double> gt_x, est_x;
  for (int k = 0; k <= 10; ++k) {
    gt_x.push_back(k);
    est_x.push_back(1.1 * k);
  }
  const Aligned a = along_x(gt_x, est_x);
  // 1 m windows are (i, i+1), i = 0..9, each 0.1 m off; 3 m windows (i, i+3), 0.3 m off.
  const auto r1 = form::eval::rte(a, 1.0);
  EXPECT_EQ(r1.num_windows, 10);
  EXPECT_NEAR(r1.trans_rmse_m, 0.1, 1e-12);
  EXPECT_NEAR(r1.rot_rmse_deg, 0.0, 1e-12);
  const auto r3 = form::eval::rte(a, 3.0);
  EXPECT_EQ(r3.num_windows, 8);
  EXPECT_NEAR(r3.trans_rmse_m, 0.3, 1e-12);  // metres, not a percentage of the window
  // A window longer than the path has no window: NaN.
  const auto r30 = form::eval::rte(a, 30.0);
  EXPECT_EQ(r30.num_windows, 0);
  EXPECT_TRUE(std::isnan(r30.trans_rmse_m));
  EXPECT_TRUE(std::isnan(r30.rot_rmse_deg));

  const auto both = form::eval::rte(a, std::vector<double>{1.0, 30.0});
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[0].window_m, 1.0);
  EXPECT_EQ(both[1].window_m, 30.0);

  // ATE after first-pose alignment: errors 0.1 k, RMS = 0.1 sqrt(sum k^2 / 11) = 0.1 sqrt(35).
  const auto ate = form::eval::ate_first_pose(a);
  EXPECT_NEAR(ate.trans_rmse_m, 0.1 * std::sqrt(35.0), 1e-12);
  EXPECT_NEAR(ate.rot_rmse_deg, 0.0, 1e-12);
}

TEST(Rte, WindowWithTheSameEndAsThePreviousOneIsSkipped) {
  // GT stands still at x = 1 over pairs 1..3; the estimate drifts there.
  const Aligned a = along_x({0, 1, 1, 1, 2, 3}, {0, 1.1, 1.2, 1.5, 2.3, 3.0});
  // Path c = 0 1 1 1 2 3. i=0 -> end 1; i=1 -> end 4; i=2, 3 -> end 4 again: skipped;
  // i=4 -> end 5; i=5 runs off the end.
  const auto windows = form::eval::rte_windows(a, 1.0);
  ASSERT_EQ(windows.size(), 3u);
  EXPECT_EQ(windows[0].begin, 0u);
  EXPECT_EQ(windows[0].end, 1u);
  EXPECT_EQ(windows[1].begin, 1u);
  EXPECT_EQ(windows[1].end, 4u);
  EXPECT_EQ(windows[2].begin, 4u);
  EXPECT_EQ(windows[2].end, 5u);
  EXPECT_NEAR(windows[0].error.trans_m, 0.1, 1e-12);  // 1.1 vs 1
  EXPECT_NEAR(windows[1].error.trans_m, 0.2, 1e-12);  // 1.2 vs 1
  EXPECT_NEAR(windows[2].error.trans_m, 0.3, 1e-12);  // 0.7 vs 1
  const auto r = form::eval::rte(a, 1.0);
  EXPECT_EQ(r.num_windows, 3);
  EXPECT_NEAR(r.trans_rmse_m, std::sqrt((0.01 + 0.04 + 0.09) / 3.0), 1e-12);
}

TEST(Rte, WindowEndsAtTheFirstIndexReachingTheLength) {
  // Steps of 0.4 m: a 1 m window needs three steps (1.2 m), never two (0.8 m).
  const Aligned a = along_x({0, 0.4, 0.8, 1.2, 1.6}, {0, 0.4, 0.8, 1.2, 1.6});
  const auto windows = form::eval::rte_windows(a, 1.0);
  ASSERT_EQ(windows.size(), 2u);
  EXPECT_EQ(windows[0].begin, 0u);
  EXPECT_EQ(windows[0].end, 3u);
  EXPECT_EQ(windows[1].begin, 1u);
  EXPECT_EQ(windows[1].end, 4u);
  EXPECT_THROW(form::eval::rte(a, 0.0), form::Error);
  EXPECT_THROW(form::eval::rte(a, -1.0), form::Error);
}

TEST(Rte, RotationDriftInDegrees) {
  // Estimate turns 1 degree more than GT per metre.
  Aligned a;
  for (int k = 0; k <= 5; ++k) {
    a.gt.push_back(pose_at(k, 0, 0, 0));
    Pose e = Pose::Identity();
    e.linear() = Eigen::AngleAxisd(k / kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    e.translation() = Eigen::Vector3d(k, 0, 0);
    a.est.push_back(e);
    a.stamps.push_back(k);
    a.est_stamps.push_back(k);
  }
  const auto r = form::eval::rte(a, 2.0);
  EXPECT_EQ(r.num_windows, 4);
  EXPECT_NEAR(r.rot_rmse_deg, 2.0, 1e-9);
  // ATE rotation errors are k degrees, k = 0..5: RMS = sqrt(55 / 6).
  EXPECT_NEAR(form::eval::ate_first_pose(a).rot_rmse_deg, std::sqrt(55.0 / 6.0), 1e-9);
}

// Square path; the estimate equals T * gt except its first pose is turned by theta about
// z. First-pose alignment then swings every later pose by -theta about the origin, while
// the least-squares SE(3) alignment of positions undoes it exactly.
class PerturbedFirstPose : public ::testing::Test {
 protected:
  void SetUp() override {
    const double xy[8][2] = {{0, 0}, {1, 0}, {2, 0}, {2, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}};
    Pose T = Pose::Identity();
    T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(5, -3, 2);
    for (int k = 0; k < 8; ++k) {
      const Pose g = pose_at(xy[k][0], xy[k][1], 0, 0.1 * k);
      a.gt.push_back(g);
      a.est.push_back(T * g);
      a.stamps.push_back(0.1 * k);
      a.est_stamps.push_back(0.1 * k);
    }
    a.est[0] = a.est[0] * pose_at(0, 0, 0, theta);
    // Apply the first-pose alignment as match_and_align does.
    const Pose delta = a.gt[0] * a.est[0].inverse();
    for (Pose& p : a.est) p = delta * p;
  }
  const double theta = 10.0 / kDeg;
  Aligned a;
};

TEST_F(PerturbedFirstPose, AteFirstPose) {
  // Pose k >= 1 is rotated by -theta about the origin: |p_k| 2 sin(theta/2) off, theta turned.
  // sum |p_k|^2 = 1 + 4 + 5 + 8 + 5 + 4 + 1 = 28 over 8 pairs.
  const auto ate = form::eval::ate_first_pose(a);
  EXPECT_NEAR(ate.trans_rmse_m, 2.0 * std::sin(theta / 2) * std::sqrt(28.0 / 8.0), 1e-9);
  EXPECT_NEAR(ate.rot_rmse_deg, 10.0 * std::sqrt(7.0 / 8.0), 1e-9);
}

TEST_F(PerturbedFirstPose, AteSe3Aligned) {
  // Positions are rigidly related: zero translation error; only pose 0 keeps a theta turn.
  const auto ate = form::eval::ate_se3_aligned(a);
  EXPECT_NEAR(ate.trans_rmse_m, 0.0, 1e-9);
  EXPECT_NEAR(ate.rot_rmse_deg, 10.0 / std::sqrt(8.0), 1e-9);
}

TEST_F(PerturbedFirstPose, RteOnlyTheFirstWindowIsOff) {
  // 1 m windows (i, i+1), i = 0..6; only (0, 1) spans the perturbed first pose.
  const auto r = form::eval::rte(a, 1.0);
  EXPECT_EQ(r.num_windows, 7);
  EXPECT_NEAR(r.trans_rmse_m, 2.0 * std::sin(theta / 2) / std::sqrt(7.0), 1e-9);
  EXPECT_NEAR(r.rot_rmse_deg, 10.0 / std::sqrt(7.0), 1e-9);
}

TEST(Ate, Se3AlignmentRecoversARigidOffset) {
  Aligned a;
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(-0.4, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(1, 2, 3);
  for (int k = 0; k < 20; ++k) {
    const Pose g = pose_at(std::cos(0.3 * k) * 5, std::sin(0.3 * k) * 5, 0.1 * k, 0.3 * k);
    a.gt.push_back(g);
    a.est.push_back(T * g);
    a.stamps.push_back(k);
    a.est_stamps.push_back(k);
  }
  EXPECT_TRUE(form::eval::se3_alignment(a).isApprox(T.inverse(), 1e-9));
  EXPECT_NEAR(form::eval::ate_se3_aligned(a).trans_rmse_m, 0.0, 1e-9);
  EXPECT_NEAR(form::eval::ate_se3_aligned(a).rot_rmse_deg, 0.0, 1e-6);
  // A single pair: translation only.
  Aligned one;
  one.gt = {pose_at(1, 2, 3, 0)};
  one.est = {pose_at(0, 0, 0, 0)};
  one.stamps = one.est_stamps = {0.0};
  EXPECT_NEAR(form::eval::ate_se3_aligned(one).trans_rmse_m, 0.0, 1e-12);
}

TEST(Rms, SquareRootOfMeanSquare) {
  const auto [t, r] = form::eval::rms({{3.0, 1.0}, {4.0, 7.0}});
  EXPECT_DOUBLE_EQ(t, std::sqrt(12.5));
  EXPECT_DOUBLE_EQ(r, 5.0);
  EXPECT_TRUE(std::isnan(form::eval::rms({}).first));
}

}  // namespace

namespace form::eval {
namespace {

// On a straight path the SE(3) alignment's rotation about the path comes from the
// orientations: an estimate equal to the truth has zero rotation error.
TEST(Metrics, Se3AlignmentOnStraightPathUsesOrientations) {
  io::Trajectory gt;
  for (int i = 0; i < 20; ++i) {
    io::StampedPose p;
    p.stamp = 0.1 * i;
    p.pose.translation() = Eigen::Vector3d(1.0 * i, 0, 0);
    gt.push_back(p);
  }
  const Aligned a = match_and_align(gt, gt);
  const AteResult r = ate_se3_aligned(a);
  EXPECT_NEAR(r.trans_rmse_m, 0.0, 1e-9);
  EXPECT_NEAR(r.rot_rmse_deg, 0.0, 1e-6);
}

TEST(Metrics, UnsortedTrajectoriesAreRejected) {
  io::Trajectory gt(3), est(3);
  for (int i = 0; i < 3; ++i) gt[static_cast<size_t>(i)].stamp = est[static_cast<size_t>(i)].stamp = i;
  std::swap(est[0], est[2]);
  EXPECT_THROW(match_and_align(gt, est), form::Error);
  EXPECT_THROW(match_and_align(est, gt), form::Error);
}

}  // namespace
}  // namespace form::eval
