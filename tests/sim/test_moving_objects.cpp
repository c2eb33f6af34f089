// Moving clutter and the outlier rate of the simulator: objects move, rays see them at the
// column's firing time, everything else is the static scan, and it is deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "form/error.hpp"
#include "form_sim/simulator.hpp"

namespace fs = form::sim;

namespace {

fs::SimOptions clutter_options(int objects) {
  fs::SimOptions o;
  o.scene = "urban";
  o.sensor = "vlp16";
  o.motion = "car";
  o.duration = 4.0;
  o.seed = 3;
  o.cols = 600;
  o.noise = false;
  o.moving_objects = objects;
  return o;
}

double nearest_object(const std::vector<fs::Primitive>& solids, const Eigen::Vector3d& x) {
  double best = 1e9;
  for (const fs::Primitive& p : solids) best = std::min(best, std::abs(fs::signed_distance(p, x)));
  return best;
}

}  // namespace

TEST(MovingObjects, ObjectsMoveAtTheirOwnSpeedAndKeepClearOfTheSensor) {
  const fs::Simulator sim(clutter_options(25));
  ASSERT_EQ(sim.moving_objects().size(), 25u);
  const auto a = sim.moving_solids(0.0), b = sim.moving_solids(1.0);
  for (size_t i = 0; i < a.size(); ++i) {
    const double speed = std::abs(sim.moving_objects()[i].speed);
    const double moved = (b[i].center - a[i].center).head<2>().norm();
    EXPECT_GT(moved, 0.5 * speed) << i;
    EXPECT_LT(moved, 1.2 * speed + 1e-9) << i;
  }
  for (double t = 0.0; t < 4.0; t += 0.05) {
    const Eigen::Vector3d sensor = (sim.scene_T_world() * sim.pose_at(t)).translation();
    for (const fs::Primitive& p : sim.moving_solids(t)) EXPECT_GT(fs::signed_distance(p, sensor), 0.5);
  }
}

TEST(MovingObjects, ScansSeeTheObjectsAndOtherwiseEqualTheStaticScan) {
  const fs::Simulator still(clutter_options(0)), busy(clutter_options(25));
  int on_objects = 0;
  for (int index : {0, 15, 30}) {
    const fs::SimScan s0 = still.scan(index), s1 = busy.scan(index);
    for (int i = 0; i < s1.scan.size(); ++i) {
      const bool same = s0.scan.valid[i] == s1.scan.valid[i] &&
                        (!s1.scan.valid[i] || s0.scan.points[i] == s1.scan.points[i]);
      if (same) continue;
      // A changed cell is a return from a moving object at the cell's firing time.
      ASSERT_TRUE(s1.scan.valid[i]);
      const double t = s1.stamp + s1.scan.times[i];
      const Eigen::Vector3d p = busy.scene_T_world() * (busy.pose_at(t) * s1.scan.points[i].cast<double>());
      EXPECT_LT(nearest_object(busy.moving_solids(t), p), 2e-3);
      if (s0.scan.valid[i]) {
        EXPECT_LT(s1.scan.points[i].norm(), s0.scan.points[i].norm() + 1e-4);  // in front of the static surface
      }
      ++on_objects;
    }
  }
  EXPECT_GT(on_objects, 300);
}

TEST(MovingObjects, DeterministicBySeed) {
  fs::SimOptions o = clutter_options(20);
  o.noise = true;
  const fs::Simulator a(o), b(o);
  o.seed = 4;
  const fs::Simulator c(o);
  const fs::SimScan sa = a.scan(12), sb = b.scan(12), sc = c.scan(12);
  EXPECT_TRUE(sa.scan.points.size() == sb.scan.points.size() &&
              std::equal(sa.scan.valid.begin(), sa.scan.valid.end(), sb.scan.valid.begin()));
  for (int i = 0; i < sa.scan.size(); ++i) {
    if (sa.scan.valid[i]) {
      ASSERT_EQ(sa.scan.points[i], sb.scan.points[i]);
    }
  }
  EXPECT_NE(a.moving_objects()[0].s0, c.moving_objects()[0].s0);
}

TEST(MovingObjects, OutlierRateSetsTheShareOfSpuriousReturns) {
  fs::SimOptions o = clutter_options(0);
  o.noise = true;
  o.outlier_rate = 0.2;
  const fs::Simulator sim(o);
  const fs::SimScan s = sim.scan(5);
  int valid = 0, off = 0;
  for (int i = 0; i < s.scan.size(); ++i) {
    if (!s.scan.valid[i]) continue;
    ++valid;
    const form::Pose pose = sim.pose_at(s.stamp + s.scan.times[i]);
    if (sim.surface_distance(pose * s.scan.points[i].cast<double>()) > 0.3) ++off;
  }
  // Outliers are uniform between min range and the true range: most land far from surfaces.
  EXPECT_GT(off, 0.1 * valid);
  EXPECT_LT(off, 0.25 * valid);
  o.outlier_rate = 0.7;
  EXPECT_THROW(fs::Simulator{o}, form::Error);
  o.outlier_rate = -1.0;
  o.moving_objects = -2;
  EXPECT_THROW(fs::Simulator{o}, form::Error);
}
