// Determinism and thread safety: one thread gives the same trajectory bit for bit run after
// run; two estimators running at once in std::threads give what they give run one after the
// other; how far more threads move the result (simulated urban drive, real KITTI sample) is
// printed for the reliability note.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <thread>

#include "form_io/scan_source.hpp"
#include "reliability/scene_render.hpp"

namespace {

using namespace form_reliability;

std::vector<form::Scan> sequence(const std::string& scene, int n) {
  const form::sim::Simulator sim(vlp16(scene, "car", n / 10.0));
  std::vector<form::Scan> scans;
  for (int i = 0; i < sim.num_scans(); ++i) scans.push_back(sim.scan(i).scan);
  return scans;
}

std::vector<form::Pose> run(const std::vector<form::Scan>& scans, int threads) {
  form::Config config;
  config.num_threads = threads;
  form::Estimator estimator(config);
  std::vector<form::Pose> poses;
  for (size_t i = 0; i < scans.size(); ++i) poses.push_back(estimator.register_scan(scans[i], i / 10.0));
  for (const auto& p : estimator.window_poses()) poses.push_back(p.pose);  // the smoothed tail too
  return poses;
}

bool bit_identical(const std::vector<form::Pose>& a, const std::vector<form::Pose>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(a[i].matrix().data(), b[i].matrix().data(), sizeof(double) * 16) != 0) return false;
  }
  return true;
}

double max_difference(const std::vector<form::Pose>& a, const std::vector<form::Pose>& b) {
  double d = 0.0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) d = std::max(d, (a[i].translation() - b[i].translation()).norm());
  return d;
}

// Largest angle between matching rotations [deg].
double max_rotation_difference(const std::vector<form::Pose>& a, const std::vector<form::Pose>& b) {
  double d = 0.0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    const Eigen::AngleAxisd delta(a[i].rotation().transpose() * b[i].rotation());
    d = std::max(d, std::abs(delta.angle()) * 180.0 / M_PI);
  }
  return d;
}

// Prints (and records as test properties) how far `threads` move the result from 1 thread and
// from one run to the next; returns the translation difference to 1 thread [m].
double report_threads(const std::string& name, const std::vector<form::Scan>& scans, const std::vector<form::Pose>& one,
                      int threads) {
  const auto many = run(scans, threads);
  const auto again = run(scans, threads);
  const double dt = max_difference(one, many), dr = max_rotation_difference(one, many);
  std::cout << "[determinism] " << name << ", " << threads << " threads vs 1: max translation difference " << dt
            << " m, max rotation difference " << dr << " deg, bit identical " << bit_identical(one, many)
            << "; run to run with " << threads << " threads: " << max_difference(many, again) << " m, "
            << max_rotation_difference(many, again) << " deg\n";
  ::testing::Test::RecordProperty(name + "_max_translation_m_" + std::to_string(threads) + "_threads", std::to_string(dt));
  ::testing::Test::RecordProperty(name + "_max_rotation_deg_" + std::to_string(threads) + "_threads", std::to_string(dr));
  EXPECT_LT(dr, 0.5);
  return dt;
}

TEST(Determinism, OneThreadIsBitIdenticalRunAfterRun) {
  const auto scans = sequence("urban", 30);
  const auto first = run(scans, 1);
  const auto second = run(scans, 1);
  EXPECT_TRUE(bit_identical(first, second));
  for (const auto& p : first) ASSERT_TRUE(p.matrix().allFinite());
}

TEST(Determinism, MoreThreadsMoveTheResultLittle) {
  const auto scans = sequence("urban", 30);
  const auto one = run(scans, 1);
  for (int threads : {2, 4}) EXPECT_LT(report_threads("urban", scans, one, threads), 0.01);
}

// The first 15 real KITTI HDL-64E scans of ../shared (64 x 2000), with 1 and 2 threads.
TEST(Determinism, KittiSampleWithTwoThreads) {
  const std::string folder = std::string(FORM_SHARED_DIR) + "/data/kitti_raw_hdl64_154seq_first100/pcd";
  if (!std::filesystem::is_directory(folder)) GTEST_SKIP() << "no " << folder;
  auto source = form::io::open_source(folder, form::io::SourceOptions{});
  std::vector<form::Scan> scans;
  while (scans.size() < 15) {
    auto frame = source->next();
    if (!frame) break;
    scans.push_back(std::move(frame->scan));
  }
  ASSERT_EQ(scans.size(), 15u);
  const auto one = run(scans, 1);
  EXPECT_TRUE(bit_identical(one, run(scans, 1)));
  EXPECT_LT(report_threads("kitti", scans, one, 2), 0.05);
}

TEST(Determinism, TwoEstimatorsInParallelThreadsDoNotInterfere) {
  const auto a = sequence("urban", 25);
  const auto b = sequence("campus", 25);
  const auto seq_a = run(a, 1), seq_b = run(b, 1);
  std::vector<form::Pose> par_a, par_b;
  std::thread ta([&] { par_a = run(a, 1); });
  std::thread tb([&] { par_b = run(b, 1); });
  ta.join();
  tb.join();
  EXPECT_TRUE(bit_identical(seq_a, par_a));
  EXPECT_TRUE(bit_identical(seq_b, par_b));
  // Also with both estimators using the shared TBB pool.
  std::vector<form::Pose> pool_a, pool_b;
  std::thread tc([&] { pool_a = run(a, 2); });
  std::thread td([&] { pool_b = run(b, 2); });
  tc.join();
  td.join();
  EXPECT_LT(max_difference(seq_a, pool_a), 0.01);
  EXPECT_LT(max_difference(seq_b, pool_b), 0.01);
}

}  // namespace
