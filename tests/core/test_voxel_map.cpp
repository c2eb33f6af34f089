#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>

#include "form/voxel_map.hpp"

namespace form {
namespace {

// The exact nearest entry within `radius` by trying every one: its index and distance, or
// index -1.
std::pair<int, double> brute_force_nearest(const std::vector<MapEntry>& entries, const Eigen::Vector3d& query,
                                           double radius) {
  double best = radius;
  int best_i = -1;
  for (const MapEntry& e : entries) {
    const double d = (e.world.cast<double>() - query).norm();
    if (d < best) {
      best = d;
      best_i = e.index;
    }
  }
  return {best_i, best};
}

TEST(VoxelMap, NearestMatchesBruteForce) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-5.f, 5.f);
  std::vector<MapEntry> entries;
  for (int i = 0; i < 5000; ++i) entries.push_back({Eigen::Vector3f(u(rng), u(rng), u(rng)), i % 7, i});
  VoxelMap map(0.8);
  map.build(entries);
  ASSERT_EQ(map.size(), entries.size());
  for (int q = 0; q < 500; ++q) {
    const Eigen::Vector3d query(u(rng), u(rng), u(rng));
    const auto [best_i, best] = brute_force_nearest(entries, query, 0.8);
    const Neighbor nb = map.nearest(query, 0.8);
    if (best_i < 0) {
      EXPECT_EQ(nb.entry, -1);
    } else {
      ASSERT_GE(nb.entry, 0);
      EXPECT_EQ(map.entries()[static_cast<size_t>(nb.entry)].index, best_i);
      EXPECT_NEAR(nb.distance, best, 1e-5);
    }
  }
}

// Dense enough that the query's own cell usually holds a match, so the neighbours across the
// farther faces are skipped: the result must still be the exact nearest.
TEST(VoxelMap, DenseMapSkipsOnlyCellsThatCannotWin) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<MapEntry> entries;
  for (int i = 0; i < 20000; ++i) entries.push_back({Eigen::Vector3f(u(rng), u(rng), u(rng)), 0, i});
  VoxelMap map(0.8);  // cells of 0.4 m: about 130 entries each
  map.build(entries);
  for (int q = 0; q < 2000; ++q) {
    const Eigen::Vector3d query(u(rng), u(rng), u(rng));
    const int best_i = brute_force_nearest(entries, query, 0.8).first;
    const Neighbor nb = map.nearest(query, 0.8);
    ASSERT_GE(nb.entry, 0);
    EXPECT_EQ(map.entries()[static_cast<size_t>(nb.entry)].index, best_i);
  }
  // The nearest across a corner of the query's cell, nearer than its own cell's entry.
  map.build({{Eigen::Vector3f(0.2f, 0.2f, 0.2f), 0, 0}, {Eigen::Vector3f(0.41f, 0.41f, 0.41f), 0, 1},
             {Eigen::Vector3f(-0.02f, 0.2f, 0.2f), 0, 2}});
  const Neighbor corner = map.nearest({0.39, 0.39, 0.39}, 0.8);
  ASSERT_GE(corner.entry, 0);
  EXPECT_EQ(map.entries()[static_cast<size_t>(corner.entry)].index, 1);
  EXPECT_NEAR(corner.distance, std::sqrt(3.0) * 0.02, 1e-6);
  // Across the lower face (the cell below in x), nearer than the own cell's entry.
  const Neighbor below = map.nearest({0.01, 0.2, 0.2}, 0.8);
  ASSERT_GE(below.entry, 0);
  EXPECT_EQ(map.entries()[static_cast<size_t>(below.entry)].index, 2);  // 0.03 against 0.19
  EXPECT_NEAR(below.distance, 0.03, 1e-6);
}

TEST(VoxelMap, EmptyAndRebuild) {
  VoxelMap map(1.0);
  map.build({});
  EXPECT_EQ(map.nearest({0, 0, 0}, 1.0).entry, -1);
  map.build({{Eigen::Vector3f(0.5f, 0.5f, 0.5f), 3, 9}});
  const Neighbor nb = map.nearest({0.4, 0.5, 0.5}, 1.0);
  ASSERT_EQ(nb.entry, 0);
  EXPECT_NEAR(nb.distance, 0.1, 1e-6);
  // Across a voxel boundary and at negative coordinates.
  map.build({{Eigen::Vector3f(-0.05f, 0.f, 0.f), 1, 1}});
  EXPECT_EQ(map.nearest({0.05, 0, 0}, 1.0).entry, 0);
  EXPECT_EQ(map.nearest({1.5, 0, 0}, 1.0).entry, -1);
}

}  // namespace
}  // namespace form
