// Nearest-stamp matching and first-pose alignment (evalio's align_stamps/align_poses).
#include <gtest/gtest.h>

#include <vector>

#include "form/error.hpp"
#include "form_eval/match.hpp"

namespace {

using form::Pose;
using form::io::Trajectory;

Pose pose_at(double x, double y, double z, double yaw) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

// Pose k at x = stamp, so the matched pose tells which stamp was picked.
Trajectory line_at(const std::vector<double>& stamps) {
  Trajectory t;
  for (double s : stamps) t.push_back({s, pose_at(s, 0, 0, 0)});
  return t;
}

std::vector<double> range(double first, double step, int count) {
  std::vector<double> v;
  for (int k = 0; k < count; ++k) v.push_back(first + step * k);
  return v;
}

TEST(Match, SparseEstimatePicksNearestGroundTruthAndStopsWhenGroundTruthEnds) {
  // GT 4 Hz over [0, 5] (21 poses), estimate 1 Hz from 0.1 s to 6.1 s (7 poses).
  const Trajectory gt = line_at(range(0.0, 0.25, 21));
  const Trajectory est = line_at(range(0.1, 1.0, 7));
  const auto a = form::eval::match_and_align(gt, est);
  // Estimate is the sparse one: each estimate stamp gets the nearest GT stamp; 6.1 s is
  // dropped because the pair at 5.1 s already used the last GT pose.
  ASSERT_EQ(a.size(), 6u);
  for (int k = 0; k < 6; ++k) {
    EXPECT_DOUBLE_EQ(a.stamps[k], 1.0 * k);
    EXPECT_NEAR(a.est_stamps[k], 0.1 + k, 1e-12);
    EXPECT_DOUBLE_EQ(a.gt[k].translation().x(), 1.0 * k);
  }
  EXPECT_NEAR(a.max_abs_dt, 0.1, 1e-9);
}

TEST(Match, TieGoesToTheEarlierStamp) {
  const Trajectory gt = line_at({0.0, 0.5, 1.0, 1.5, 2.0});
  const Trajectory est = line_at({0.0, 1.25, 2.0});  // 1.25 is exactly between 1.0 and 1.5
  const auto a = form::eval::match_and_align(gt, est);
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a.stamps, (std::vector<double>{0.0, 1.0, 2.0}));
  EXPECT_EQ(a.est_stamps, (std::vector<double>{0.0, 1.25, 2.0}));
}

TEST(Match, DenseEstimateIsSubsampledAtGroundTruthStamps) {
  const Trajectory gt = line_at({0.0, 1.0, 2.0, 3.0});  // mean period 3/4
  const Trajectory est = line_at(range(0.0, 0.25, 15));  // mean period 3.5/15
  const auto a = form::eval::match_and_align(gt, est);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a.stamps, (std::vector<double>{0.0, 1.0, 2.0, 3.0}));
  EXPECT_EQ(a.est_stamps, (std::vector<double>{0.0, 1.0, 2.0, 3.0}));
  EXPECT_EQ(a.max_abs_dt, 0.0);
}

TEST(Match, LeadingPosesAreTrimmedToTheNearestCommonStart) {
  const Trajectory gt = line_at({0.2, 1.2, 2.2});
  const Trajectory est = line_at(range(0.0, 0.25, 11));
  const auto a = form::eval::match_and_align(gt, est);
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a.stamps, (std::vector<double>{0.2, 1.2, 2.2}));
  EXPECT_EQ(a.est_stamps, (std::vector<double>{0.25, 1.25, 2.25}));
}

TEST(Match, StampOffsetBelowHalfAPeriodIsAbsorbed) {
  // GT at 10 Hz; the same poses stamped 0.04 s late still pair index to index (evalio
  // has no time gate), 0.06 s late they pair with the next GT pose.
  const Trajectory gt = line_at(range(100.0, 0.1, 20));
  Trajectory late = gt;
  for (auto& p : late) p.stamp += 0.04;
  const auto a = form::eval::match_and_align(gt, late);
  ASSERT_EQ(a.size(), 20u);
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_TRUE(a.est[k].isApprox(a.gt[k], 1e-12)) << k;
  EXPECT_NEAR(a.max_abs_dt, 0.04, 1e-9);

  for (auto& p : late) p.stamp += 0.02;  // now 0.06 s late
  const auto b = form::eval::match_and_align(gt, late);
  // est_0 (at 100.06) is nearest gt_1: gt_0 is trimmed, and est_k pairs with gt_{k+1}.
  ASSERT_EQ(b.size(), 19u);
  EXPECT_NEAR(b.stamps.front(), 100.1, 1e-9);
  EXPECT_NEAR(b.est_stamps.front(), 100.06, 1e-9);
}

TEST(Match, FirstPosesAreMadeEqual) {
  Trajectory gt, est;
  const Pose offset = pose_at(10, -4, 2, 1.2);
  for (int k = 0; k < 5; ++k) {
    gt.push_back({0.1 * k, pose_at(k, 0.5 * k, 0, 0.1 * k)});
    est.push_back({0.1 * k, offset * pose_at(k, 0.5 * k, 0, 0.1 * k)});
  }
  const auto a = form::eval::match_and_align(gt, est);
  ASSERT_EQ(a.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(a.est[k].isApprox(a.gt[k], 1e-12)) << k;
}

TEST(Match, AlignmentIsLeftMultiplicationByGt0TimesEst0Inverse) {
  // est_0 differs from gt_0 by a rotation only: the whole estimate swings about it.
  Trajectory gt = {{0.0, Pose::Identity()}, {1.0, pose_at(1, 0, 0, 0)}};
  Trajectory est = {{0.0, pose_at(0, 0, 0, EIGEN_PI / 2)}, {1.0, pose_at(0, 1, 0, EIGEN_PI / 2)}};
  const auto a = form::eval::match_and_align(gt, est);
  // delta = Rz(-90): est_1 position (0, 1, 0) -> (1, 0, 0).
  EXPECT_TRUE(a.est[0].isApprox(Pose::Identity(), 1e-12));
  EXPECT_TRUE(a.est[1].translation().isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
}

TEST(Match, FirstPairsKeepsAPrefix) {
  const Trajectory gt = line_at(range(0.0, 1.0, 10));
  const auto a = form::eval::first_pairs(form::eval::match_and_align(gt, gt), 4);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a.stamps.back(), 3.0);
  EXPECT_EQ(form::eval::first_pairs(a, 0).size(), 4u);
}

TEST(Match, ErrorsOnEmptyOrDisjointTrajectories) {
  const Trajectory gt = line_at({0.0, 1.0});
  EXPECT_THROW(form::eval::match_and_align(gt, {}), form::Error);
  EXPECT_THROW(form::eval::match_and_align({}, gt), form::Error);
  EXPECT_THROW(form::eval::match_and_align(gt, line_at({5.0, 6.0})), form::Error);
  EXPECT_THROW(form::eval::match_and_align(line_at({5.0, 6.0}), gt), form::Error);
}

}  // namespace
