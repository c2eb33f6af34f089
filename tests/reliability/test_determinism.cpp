// Determinism and thread safety: one thread gives the same trajectory bit for bit run after
// run; two estimators running at once in std::threads give what they give run one after the
// other; how far more threads move the result is printed for the reliability note.
#include <gtest/gtest.h>

#include <cstring>
#include <iostream>
#include <thread>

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
  for (int threads : {2, 4}) {
    const auto many = run(scans, threads);
    const auto again = run(scans, threads);
    const double d = max_difference(one, many);
    std::cout << "[determinism] " << threads << " threads: max translation difference to 1 thread " << d
              << " m; bit identical to 1 thread: " << bit_identical(one, many)
              << "; run to run with " << threads << " threads: " << max_difference(many, again) << " m\n";
    RecordProperty("max_difference_m_" + std::to_string(threads) + "_threads", std::to_string(d));
    EXPECT_LT(d, 0.01);
  }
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
