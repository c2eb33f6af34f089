// Hard scenes: long corridor, open field far from structure, a static sensor for 30 s, a sudden
// 180 deg/s spin, empty scans in the middle of a run. No crash, no NaN pose, bounded error; the
// errors are printed (and recorded as test properties) for the reliability note.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <random>

#include "reliability/scene_render.hpp"

namespace {

using namespace form_reliability;

void report(const std::string& name, const RunErrors& e) {
  std::cout << "[hard scene] " << name << ": " << e.registered << " registered, " << e.rejected << " rejected, path "
            << e.path_length << " m, max error " << e.max_translation << " m / " << e.max_rotation_deg
            << " deg, final " << e.final_translation << " m\n";
  ::testing::Test::RecordProperty("max_translation_m", std::to_string(e.max_translation));
  ::testing::Test::RecordProperty("max_rotation_deg", std::to_string(e.max_rotation_deg));
  ::testing::Test::RecordProperty("final_translation_m", std::to_string(e.final_translation));
  EXPECT_TRUE(e.finite);
}

std::vector<form::Scan> simulated(const form::sim::Simulator& sim) {
  std::vector<form::Scan> scans;
  for (int i = 0; i < sim.num_scans(); ++i) scans.push_back(sim.scan(i).scan);
  return scans;
}

TEST(HardScenes, LongCorridor) {
  const form::sim::Simulator sim(vlp16("corridor", "handheld", 8.0));
  const RunErrors e = run_and_compare(simulated(sim), 10.0, [&](double t) { return sim.pose_at(t); });
  report("corridor", e);
  EXPECT_EQ(e.rejected, 0);
  // Degenerate along the axis: loose bound. Measured max error 0.98 m with the defaults;
  // without the prediction prior (prediction_sigma = 0) the pose slides: 9.2 m (docs/measurements.md,
  // "Choices made by measurement").
  EXPECT_LT(e.max_translation, 0.15 * e.path_length + 0.3);
}

TEST(HardScenes, OpenFieldFarFromStructure) {
  // The campus drive moved 60 m sideways, the sensor kept 1.8 m above the ground found there.
  const form::sim::Simulator sim(vlp16("campus", "car", 4.0));
  const PoseAt truth = [&](double t) {
    form::Pose p = sim.pose_at(t);
    Eigen::Vector3d at = p.translation() + Eigen::Vector3d(0.0, 60.0, 0.0);
    const double down = sim.raycast(at + Eigen::Vector3d(0, 0, 30.0), -Eigen::Vector3d::UnitZ(), 80.0);
    if (std::isfinite(down)) at.z() = at.z() + 30.0 - down + 1.8;
    p.translation() = at;
    return p;
  };
  std::vector<form::Scan> scans;
  for (int i = 0; i < sim.num_scans(); ++i) scans.push_back(render(sim, truth, i / 10.0));
  const RunErrors e = run_and_compare(scans, 10.0, truth);
  report("open field", e);
  EXPECT_LT(e.max_translation, 0.1 * e.path_length + 0.5);
}

TEST(HardScenes, StaticSensorFor30Seconds) {
  const form::sim::Simulator sim(vlp16("urban", "car", 1.0));
  const form::Pose still = sim.pose_at(0.0);
  const PoseAt truth = [&](double) { return still; };
  const form::Scan base = render(sim, truth, 0.0);
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  std::vector<form::Scan> scans;
  for (int i = 0; i < 300; ++i) {
    form::Scan s = base;
    for (auto& p : s.points) p *= 1.0f + noise(rng) / std::max(1.0f, p.norm());  // 1 cm range noise
    scans.push_back(std::move(s));
  }
  const RunErrors e = run_and_compare(scans, 10.0, truth);
  report("static 30 s", e);
  EXPECT_EQ(e.registered, 300);
  EXPECT_LT(e.max_translation, 0.05);
  EXPECT_LT(e.max_rotation_deg, 0.5);
}

TEST(HardScenes, SuddenFastRotation) {
  // Drives 1.5 s, stops and spins 180 deg/s for 1 s, then stands still 1 s.
  const form::sim::Simulator sim(vlp16("urban", "car", 4.0));
  const PoseAt truth = [&](double t) {
    if (t < 1.5) return sim.pose_at(t);
    return form::Pose(sim.pose_at(1.5) * yaw(M_PI * (std::min(t, 2.5) - 1.5)));
  };
  std::vector<form::Scan> scans;
  for (int i = 0; i < 35; ++i) scans.push_back(render(sim, truth, i / 10.0));
  const RunErrors e = run_and_compare(scans, 10.0, truth);
  report("180 deg/s spin", e);
  EXPECT_LT(e.max_translation, 1.0);
  EXPECT_LT(e.max_rotation_deg, 10.0);  // measured 7.2 deg at the spin (distortion of 18 deg a sweep)
  // The tight kernel (robust_scale_floor 0.25, and 0.5 before) needs its outlier guard when the spin stops:
  // the prediction still turns 18 deg a sweep, the ground agrees with it, a quarter of the
  // matches (the walls) fall under half weight, and without the guard the prediction won
  // (measured at 0.5: 1.8, 12.8, 26.8, ... 107 deg off; at 0.25 116 deg). If this ever passes without the guard, the
  // guard's reason is gone and its default should be measured again.
  form::Config unguarded;
  unguarded.robust_outlier_fraction = 0.0;
  const RunErrors u = run_and_compare(scans, 10.0, truth, unguarded);
  report("180 deg/s spin, no outlier guard", u);
  EXPECT_GT(u.max_rotation_deg, 3.0 * e.max_rotation_deg);
}

TEST(HardScenes, EmptyScansInTheMiddleAreRejectedAndTheRunGoesOn) {
  const form::sim::Simulator sim(vlp16("urban", "car", 4.0));
  std::vector<form::Scan> scans = simulated(sim);
  for (int i : {15, 16, 17}) {
    std::fill(scans[static_cast<size_t>(i)].valid.begin(), scans[static_cast<size_t>(i)].valid.end(), 0);
  }
  // The estimator names the problem.
  form::Estimator probe;
  probe.register_scan(scans[0], 0.0);
  try {
    probe.register_scan(scans[15], 0.1);
    ADD_FAILURE() << "an empty scan was accepted";
  } catch (const form::Error& err) {
    EXPECT_FALSE(std::string(err.what()).empty());
  }
  const RunErrors e = run_and_compare(scans, 10.0, [&](double t) { return sim.pose_at(t); });
  report("3 empty scans", e);
  EXPECT_EQ(e.rejected, 3);
  EXPECT_EQ(e.registered, sim.num_scans() - 3);
  EXPECT_LT(e.max_translation, 0.05 * e.path_length + 0.3);
}

}  // namespace
