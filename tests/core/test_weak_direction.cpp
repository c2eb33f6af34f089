// The robust floor's geometry rule (weak_direction.hpp): the matched normals' scatter, its
// weakest-direction ratio, and the floor it gives.
#include <gtest/gtest.h>

#include <cmath>

#include "form/weak_direction.hpp"

namespace form {
namespace {

// A corridor's matches: 100 on the floor (z), 100 on the walls (y), 2 on a door frame (x).
struct Corridor {
  Features map;
  PairFactor factor;
  Corridor() {
    auto add = [&](const Eigen::Vector3d& n, int count) {
      for (int i = 0; i < count; ++i) {
        factor.planar.push_back(Match{0, static_cast<int>(map.planar_normals.size())});
        map.planar_points.push_back(Eigen::Vector3d::Zero());
        map.planar_normals.push_back(n);
      }
    };
    add(Eigen::Vector3d::UnitZ(), 100);
    add(Eigen::Vector3d::UnitY(), 50);
    add(-Eigen::Vector3d::UnitY(), 50);
    add(Eigen::Vector3d::UnitX(), 2);
  }
};

TEST(WeakDirection, ScatterIsTheNormalsInformationInTheWorldFrame) {
  const Corridor c;
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  add_normal_scatter(c.factor, c.map, Pose::Identity(), s);
  EXPECT_TRUE(s.isApprox(Eigen::Vector3d(2, 100, 100).asDiagonal().toDenseMatrix()));
  EXPECT_NEAR(weak_direction(s).ratio, 0.02, 1e-12);
  // The map scan turned 90 deg about z: its x axis is the world's y; the scatter adds up.
  Pose turned = Pose::Identity();
  turned.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  add_normal_scatter(c.factor, c.map, turned, s);
  EXPECT_TRUE(s.isApprox(Eigen::Vector3d(102, 102, 200).asDiagonal().toDenseMatrix(), 1e-12));
  EXPECT_NEAR(weak_direction(s).ratio, 1.0, 1e-12);
  EXPECT_EQ(weak_direction(Eigen::Matrix3d::Zero()).ratio, 0.0);
  // Ground and a few trees all round: two weak directions alike, ratio 1 (the rule looks for
  // a single weak axis; the forest ATV, 0.3-0.7, gains from the tight kernel). Ground alone
  // pins no horizontal direction: 0.
  EXPECT_NEAR(weak_direction(Eigen::Vector3d(1, 1, 50).asDiagonal().toDenseMatrix()).ratio, 1.0, 1e-12);
  EXPECT_EQ(weak_direction(Eigen::Vector3d(0, 0, 50).asDiagonal().toDenseMatrix()).ratio, 0.0);
}

TEST(WeakDirection, FloorWidensLogLinearlyBelowTheRatio) {
  EXPECT_DOUBLE_EQ(floor_for_weak_direction(0.5, 0.5, 0.1), 0.5);   // well spread
  EXPECT_DOUBLE_EQ(floor_for_weak_direction(0.5, 0.1, 0.1), 0.5);   // at the ratio
  EXPECT_DOUBLE_EQ(floor_for_weak_direction(0.5, 0.02, 0.1), 1.0);  // under a third of it
  EXPECT_DOUBLE_EQ(floor_for_weak_direction(0.5, 0.1 / 3, 0.1), 1.0);
  // Halfway in log between 0.1 / 3 and 0.1: halfway between the floors.
  EXPECT_NEAR(floor_for_weak_direction(0.5, 0.1 / std::sqrt(3.0), 0.1), 0.75, 1e-12);
  EXPECT_DOUBLE_EQ(floor_for_weak_direction(0.5, 0.0, 0.0), 0.5);  // off
  EXPECT_DOUBLE_EQ(floor_for_weak_direction(2.0, 0.0, 0.1), 2.0);  // a floor already wide
}

TEST(WeakDirection, AxisAndWeaknessOfACorridor) {
  // The corridor's axis turned 30 deg about z in the world: the weak direction follows it.
  const Corridor c;
  Pose turned = Pose::Identity();
  turned.linear() = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  add_normal_scatter(c.factor, c.map, turned, s);
  const WeakDirection d = weak_direction(s);
  EXPECT_NEAR(std::abs(d.axis.dot(turned.linear() * Eigen::Vector3d::UnitX())), 1.0, 1e-12);
  EXPECT_NEAR(d.ratio, 0.02, 1e-12);
  // The ramp both rules use: none at or above the ratio, all at or below a third of it.
  EXPECT_DOUBLE_EQ(weakness(0.5, 0.1), 0.0);
  EXPECT_DOUBLE_EQ(weakness(0.1, 0.1), 0.0);
  EXPECT_DOUBLE_EQ(weakness(0.02, 0.1), 1.0);
  EXPECT_NEAR(weakness(0.1 / std::sqrt(3.0), 0.1), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(weakness(0.0, 0.0), 0.0);  // off
}

}  // namespace
}  // namespace form
