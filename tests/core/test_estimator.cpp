// End to end: a ray-cast street sequence with known motion is tracked, and bad input
// gives clear exceptions.
#include <gtest/gtest.h>

#include "form/error.hpp"
#include "form/estimator.hpp"
#include "synthetic_scene.hpp"

namespace form {
namespace {

struct RunResult {
  std::vector<Pose> causal;
  std::vector<Pose> smoothed;  // final estimate of each scan
  std::vector<Pose> truth;
};

RunResult run_street(const Config& config, int num_scans, double noise) {
  const test::StreetScene scene(3);
  const test::Sensor sensor;
  Estimator est(config);
  RunResult out;
  const Pose origin_inv = test::street_pose(0).inverse();
  out.smoothed.resize(static_cast<size_t>(num_scans));
  for (int i = 0; i < num_scans; ++i) {
    const double t = 0.1 * i;
    const Pose gt = test::street_pose(t);
    out.truth.push_back(origin_inv * gt);
    out.causal.push_back(est.register_scan(test::render(scene, sensor, gt, noise, 100u + static_cast<unsigned>(i)), t));
    for (const SmoothedPose& s : est.pop_smoothed()) out.smoothed[static_cast<size_t>(s.scan)] = s.pose;
  }
  for (const SmoothedPose& s : est.window_poses()) out.smoothed[static_cast<size_t>(s.scan)] = s.pose;
  return out;
}

double rms_translation_error(const std::vector<Pose>& est, const std::vector<Pose>& truth) {
  double sum = 0;
  for (size_t i = 0; i < est.size(); ++i) sum += (est[i].translation() - truth[i].translation()).squaredNorm();
  return std::sqrt(sum / static_cast<double>(est.size()));
}

TEST(Estimator, TracksSyntheticStreetSequence) {
  const RunResult r = run_street(Config(), 30, 0.02);
  const double causal = rms_translation_error(r.causal, r.truth);
  const double smoothed = rms_translation_error(r.smoothed, r.truth);
  // 30 scans, 17 m of travel with 2 cm range noise: errors stay at millimetres
  // (measured 2.2 mm causal, 1.4 mm smoothed, 6.1 mm filtered).
  EXPECT_LT(causal, 0.01);
  EXPECT_LT(smoothed, 0.01);
  const Pose last = r.causal.back().inverse() * r.truth.back();
  EXPECT_LT(last.translation().norm(), 0.02);
  EXPECT_LT(Eigen::AngleAxisd(last.linear()).angle(), 0.002);

  Config filtered;
  filtered.disable_smoothing = true;
  const RunResult f = run_street(filtered, 30, 0.02);
  const double filtered_err = rms_translation_error(f.causal, f.truth);
  EXPECT_LE(smoothed, filtered_err) << "smoothed " << smoothed << " filtered " << filtered_err;
  std::printf("street: causal %.4f m, smoothed %.4f m, filtered %.4f m\n", causal, smoothed, filtered_err);
}

TEST(Estimator, PlanarOnlyAblationTracks) {
  Config c;
  c.point_feats_per_sector = 0;
  const RunResult r = run_street(c, 15, 0.0);
  EXPECT_LT(rms_translation_error(r.causal, r.truth), 0.02);
}

TEST(Estimator, RejectsBadInputAndStaysUsable) {
  const test::StreetScene scene(3);
  const test::Sensor sensor;
  Estimator est;
  const Scan good = test::render(scene, sensor, test::street_pose(0), 0.0, 1);
  est.register_scan(good, 0.0);
  // Different grid size.
  test::Sensor small = sensor;
  small.cols = 512;
  EXPECT_THROW(est.register_scan(test::render(scene, small, test::street_pose(0.1), 0.0, 2), 0.1), Error);
  // Stamp not increasing.
  EXPECT_THROW(est.register_scan(good, 0.0), Error);
  // A grid that was not built with make_scan.
  Scan broken = good;
  broken.points.pop_back();
  EXPECT_THROW(est.register_scan(broken, 0.2), Error);
  // All points out of range: no features.
  Scan far = good;
  for (auto& p : far.points) p *= 1000.0f;
  EXPECT_THROW(est.register_scan(far, 0.3), Error);
  EXPECT_EQ(est.num_scans(), 1);
  // Still works afterwards.
  est.register_scan(test::render(scene, sensor, test::street_pose(0.1), 0.0, 3), 0.1);
  EXPECT_EQ(est.num_scans(), 2);
  EXPECT_LT((est.current_pose().translation() - (test::street_pose(0).inverse() * test::street_pose(0.1)).translation()).norm(), 0.05);
}

TEST(Estimator, MakeScanValidation) {
  EXPECT_THROW(make_scan(0, 10, std::vector<Eigen::Vector3f>{}), Error);
  EXPECT_THROW(make_scan(2, 2, std::vector<Eigen::Vector3f>(3, Eigen::Vector3f::Ones())), Error);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(make_scan(1, 2, std::vector<Eigen::Vector3f>(2, Eigen::Vector3f(nan, 0, 0))), Error);
  EXPECT_THROW(make_scan(1, 2, std::vector<Eigen::Vector3f>(2, Eigen::Vector3f::Zero())), Error);
  const Scan s = make_scan(1, 3, {Eigen::Vector3f(1, 2, 3), Eigen::Vector3f(nan, 1, 1), Eigen::Vector3f(0, 0, 0)});
  EXPECT_EQ(count_valid(s), 1);
}

TEST(Estimator, InvalidConfigThrows) {
  // Each case changes one parameter of the defaults.
  struct Case {
    const char* what;
    void (*set)(Config&);
  };
  const Case rejected[] = {
      {"max_dist_matching -1", [](Config& c) { c.max_dist_matching = -1; }},
      {"sweep_curve_nodes 1", [](Config& c) { c.sweep_curve_nodes = 1; }},
      {"sweep_curve_nodes 7", [](Config& c) { c.sweep_curve_nodes = 7; }},
      // Broken neighbour pairs: 0 to neighbor_points - 1 (the nearest pair is always needed).
      {"max_invalid_neighbor_pairs -1", [](Config& c) { c.max_invalid_neighbor_pairs = -1; }},
      {"max_invalid_neighbor_pairs 5", [](Config& c) { c.max_invalid_neighbor_pairs = 5; }},
      {"normal_adjacent_reach 0", [](Config& c) { c.normal_adjacent_reach = 0.0; }},
      {"joint_deskew_sweeps -1", [](Config& c) { c.joint_deskew_sweeps = -1; }},
  };
  const Case accepted[] = {
      {"sweep_curve_nodes 6", [](Config& c) { c.sweep_curve_nodes = 6; }},
      {"max_invalid_neighbor_pairs 4", [](Config& c) { c.max_invalid_neighbor_pairs = 4; }},
      {"joint_deskew_sweeps 0", [](Config& c) { c.joint_deskew_sweeps = 0; }},
  };
  for (const Case& k : rejected) {
    Config c;
    k.set(c);
    EXPECT_THROW(Estimator{c}, Error) << k.what;
  }
  for (const Case& k : accepted) {
    Config c;
    k.set(c);
    EXPECT_NO_THROW(Estimator{c}) << k.what;
  }
}

}  // namespace
}  // namespace form
