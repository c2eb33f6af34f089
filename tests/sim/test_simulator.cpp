// The simulator against its own ground truth: points on surfaces, beams where the table
// says, times, determinism, motions in free space.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>

#include "form/error.hpp"
#include "form_sim/simulator.hpp"

namespace fs = form::sim;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

fs::SimOptions options(const std::string& scene, const std::string& sensor, const std::string& motion) {
  fs::SimOptions o;
  o.scene = scene;
  o.sensor = sensor;
  o.motion = motion;
  o.duration = 4.0;
  o.seed = 7;
  o.cols = 360;
  return o;
}

// Every valid point, put in the world with the pose of its firing time, lies on a surface,
// and its direction is its cell's beam.
void expect_points_on_surfaces(const fs::Simulator& sim, int index, double min_valid_share) {
  const fs::SimScan s = sim.scan(index);
  const fs::SensorModel& m = sim.sensor();
  ASSERT_EQ(s.scan.rows, m.rows);
  ASSERT_EQ(s.scan.cols, m.cols);
  int valid = 0;
  double worst = 0.0;
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) {
      const int i = s.scan.index(r, c);
      if (!s.scan.valid[i]) {
        EXPECT_TRUE(std::isnan(s.scan.points[i].x()));
        continue;
      }
      ++valid;
      const Eigen::Vector3d p = s.scan.points[i].cast<double>();
      const double elevation = std::atan2(p.z(), std::hypot(p.x(), p.y()));
      EXPECT_NEAR(elevation, m.elevation_deg[r] * kDeg, 1e-5) << "row " << r;
      double az = std::atan2(p.y(), p.x());
      if (az < 0.0) az += 2.0 * std::numbers::pi;
      EXPECT_NEAR(std::remainder(az - m.azimuth(r, c), 2.0 * std::numbers::pi), 0.0, 1e-5) << "col " << c;
      EXPECT_GE(p.norm(), m.min_range - 1e-4);
      EXPECT_LE(p.norm(), m.max_range + 1e-4);
      const form::Pose pose = sim.pose_at(s.stamp + s.scan.times[i]);
      worst = std::max(worst, sim.surface_distance(pose * p));
    }
  }
  EXPECT_LT(worst, 2e-3) << sim.options().scene;
  EXPECT_GT(valid, min_valid_share * m.rows * m.cols) << sim.options().scene;
}

}  // namespace

TEST(Simulator, UndistortedPointsLieOnSurfaces) {
  for (const std::string& scene : fs::scene_names()) {
    fs::SimOptions o = options(scene, "hdl64", scene == "corridor" ? "handheld" : "car");
    o.noise = false;
    o.distortion = false;
    const fs::Simulator sim(o);
    expect_points_on_surfaces(sim, 5, scene == "corridor" ? 0.95 : 0.5);
    const fs::SimScan s = sim.scan(5);
    for (const float t : s.scan.times) EXPECT_EQ(t, 0.0f);
    EXPECT_DOUBLE_EQ(s.stamp, 0.5);
    EXPECT_TRUE(s.pose.isApprox(sim.pose_at(0.5)));
  }
}

TEST(Simulator, DistortedPointsLieOnSurfacesAtTheirTimes) {
  for (const std::string& motion : fs::motion_names()) {
    fs::SimOptions o = options("urban", "os1-64", motion);
    o.noise = false;
    const fs::Simulator sim(o);
    expect_points_on_surfaces(sim, 3, 0.4);
    // Times: equal down a column, increasing along the sweep, within one period.
    const fs::SimScan s = sim.scan(3);
    const double period = 1.0 / o.rate_hz;
    float previous = -1.0f;
    for (int c = 0; c < s.scan.cols; ++c) {
      const float t = s.scan.times[s.scan.index(0, c)];
      EXPECT_GT(t, previous);
      EXPECT_GE(t, 0.0f);
      EXPECT_LT(t, period);
      for (int r = 0; r < s.scan.rows; ++r) {
        if (s.scan.valid[s.scan.index(r, c)]) {
          EXPECT_EQ(s.scan.times[s.scan.index(r, c)], t);
        }
      }
      previous = t;
    }
  }
}

TEST(Simulator, DistortionChangesPoints) {
  fs::SimOptions o = options("urban", "vlp16", "car");
  o.noise = false;
  const fs::SimScan on = fs::Simulator(o).scan(2);
  o.distortion = false;
  const fs::SimScan off = fs::Simulator(o).scan(2);
  // The last columns are fired ~0.1 s later, ~1 m further along: their points differ.
  double moved = 0.0;
  const int c = o.cols - 10;
  for (int r = 0; r < on.scan.rows; ++r) {
    const int i = on.scan.index(r, c);
    if (on.scan.valid[i] && off.scan.valid[i]) moved = std::max(moved, double((on.scan.points[i] - off.scan.points[i]).norm()));
  }
  EXPECT_GT(moved, 0.1);
  EXPECT_TRUE(on.pose.isApprox(off.pose));
}

TEST(Simulator, NoiseIsSmallAndSeeded) {
  fs::SimOptions o = options("campus", "vlp16", "handheld");
  o.distortion = false;
  const fs::Simulator noisy(o);
  o.noise = false;
  const fs::Simulator clean(o);
  const fs::SimScan a = noisy.scan(1), b = clean.scan(1);
  int both = 0, only_clean = 0, big = 0;
  double sum2 = 0.0;
  for (int i = 0; i < a.scan.size(); ++i) {
    if (b.scan.valid[i] && !a.scan.valid[i]) ++only_clean;
    if (!(a.scan.valid[i] && b.scan.valid[i])) continue;
    const double dr = a.scan.points[i].norm() - b.scan.points[i].norm();
    if (std::abs(dr) > 0.2) {
      ++big;  // outliers
      continue;
    }
    sum2 += dr * dr;
    ++both;
  }
  ASSERT_GT(both, 1000);
  EXPECT_NEAR(std::sqrt(sum2 / both), noisy.sensor().range_sigma, 0.3 * noisy.sensor().range_sigma);
  EXPECT_GT(only_clean, 0);                 // dropouts (~1 %)
  EXPECT_LT(only_clean, 0.05 * both);
  EXPECT_LT(big, 0.01 * both);
}

TEST(Simulator, Deterministic) {
  const fs::SimOptions o = options("forest", "vlp16", "atv");
  const fs::Simulator a(o), b(o);
  const fs::SimScan late = a.scan(7);  // order of calls must not matter
  const fs::SimScan s1 = a.scan(2), s2 = b.scan(2);
  ASSERT_EQ(s1.scan.points.size(), s2.scan.points.size());
  EXPECT_EQ(0, std::memcmp(s1.scan.points.data(), s2.scan.points.data(), s1.scan.points.size() * sizeof(Eigen::Vector3f)));
  EXPECT_EQ(s1.scan.valid, s2.scan.valid);
  EXPECT_EQ(s1.scan.times, s2.scan.times);
  EXPECT_EQ(0, std::memcmp(late.scan.points.data(), b.scan(7).scan.points.data(),
                           late.scan.points.size() * sizeof(Eigen::Vector3f)));
  fs::SimOptions other = o;
  other.seed = 8;
  const fs::Simulator c(other);
  EXPECT_FALSE(c.pose_at(2.0).isApprox(a.pose_at(2.0), 1e-6));
  EXPECT_NE(c.scan(2).scan.valid, s1.scan.valid);
}

TEST(Simulator, MotionsStayInFreeSpaceAndSpeedsAreRealistic) {
  struct Case {
    std::string scene, motion;
    double v_lo, v_hi;
  };
  const std::vector<Case> cases = {{"urban", "car", 5.0, 15.0},       {"campus", "handheld", 0.8, 2.0},
                                   {"forest", "atv", 2.5, 8.5},       {"corridor", "handheld", 0.8, 2.0},
                                   {"corridor", "car", 5.0, 15.0},    {"urban", "handheld", 0.8, 2.0},
                                   {"forest", "car", 5.0, 15.0},      {"campus", "atv", 2.5, 8.5}};
  for (const Case& k : cases) {
    for (const std::uint64_t seed : {1u, 2u, 3u}) {
      fs::SimOptions o = options(k.scene, "vlp16", k.motion);
      o.duration = 20.0;
      o.seed = seed;
      const fs::Simulator sim(o);
      EXPECT_TRUE(sim.pose_at(0.0).isApprox(form::Pose::Identity(), 1e-12));
      const double dt = 0.05;
      for (double t = 0.0; t <= o.duration; t += dt) {
        const form::Pose p = sim.pose_at(t);
        EXPECT_TRUE(sim.is_free(p.translation())) << k.scene << "/" << k.motion << " seed " << seed << " t " << t;
        const double v = (sim.pose_at(t + 1e-3).translation() - sim.pose_at(t - 1e-3).translation()).norm() / 2e-3;
        EXPECT_GE(v, k.v_lo) << k.motion << " t " << t;
        EXPECT_LE(v, k.v_hi) << k.motion << " t " << t;
        // Sensor height above the ground below it (sky is free, ground below).
        const double down = sim.raycast(p.translation(), -Eigen::Vector3d::UnitZ(), 5.0);
        EXPECT_GT(down, 1.0) << k.scene << "/" << k.motion;
        EXPECT_LT(down, 2.1) << k.scene << "/" << k.motion;
      }
    }
  }
}

TEST(Simulator, MotionIsSmooth) {
  // Second differences of the position stay bounded as the step shrinks (no kinks).
  for (const std::string& motion : fs::motion_names()) {
    const fs::Simulator sim(options("urban", "vlp16", motion));
    double worst = 0.0;
    const double h = 1e-3;
    for (double t = 0.1; t < 4.0; t += 0.013) {
      const Eigen::Vector3d a = (sim.pose_at(t + h).translation() - 2.0 * sim.pose_at(t).translation() +
                                 sim.pose_at(t - h).translation()) / (h * h);
      worst = std::max(worst, a.norm());
    }
    EXPECT_LT(worst, 30.0) << motion;  // m/s^2
  }
}

TEST(Simulator, Errors) {
  EXPECT_THROW(fs::Simulator(options("moon", "vlp16", "car")), form::Error);
  EXPECT_THROW(fs::Simulator(options("urban", "vlp99", "car")), form::Error);
  EXPECT_THROW(fs::Simulator(options("urban", "vlp16", "rocket")), form::Error);
  fs::SimOptions o = options("urban", "vlp16", "car");
  o.duration = -1.0;
  EXPECT_THROW(fs::Simulator{o}, form::Error);
  o = options("urban", "vlp16", "car");
  o.cols = 3;
  EXPECT_THROW(fs::Simulator{o}, form::Error);
  try {
    fs::Simulator{options("moon", "vlp16", "car")};
  } catch (const form::Error& e) {
    EXPECT_NE(std::string(e.what()).find("corridor"), std::string::npos);
  }
  const fs::Simulator sim(options("urban", "vlp16", "car"));
  EXPECT_EQ(sim.num_scans(), 40);
  EXPECT_THROW(sim.scan(40), form::Error);
  EXPECT_THROW(sim.scan(-1), form::Error);
}

TEST(Simulator, Timing) {
  // Measured, not asserted: the issue asks for well under 100 ms for a 64 x 1024 scan.
  for (const int cols : {1024, 2048}) {
    fs::SimOptions o;
    o.sensor = "hdl64";
    o.cols = cols;
    o.duration = 3.0;
    const auto t0 = std::chrono::steady_clock::now();
    const fs::Simulator sim(o);
    const auto t1 = std::chrono::steady_clock::now();
    const int n = sim.num_scans();
    int valid = 0;
    for (int i = 0; i < n; ++i) valid += form::count_valid(sim.scan(i).scan);
    const auto t2 = std::chrono::steady_clock::now();
    std::printf("[timing] hdl64 64x%d urban/car: setup %.1f ms, %.1f ms per scan, %.0f valid points per scan\n", cols,
                std::chrono::duration<double, std::milli>(t1 - t0).count(),
                std::chrono::duration<double, std::milli>(t2 - t1).count() / n, double(valid) / n);
  }
}
