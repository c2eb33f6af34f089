#include <gtest/gtest.h>

#include <random>

#include "form/voxel_map.hpp"

namespace form {
namespace {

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
    double best = 0.8;
    int best_i = -1;
    for (const MapEntry& e : entries) {
      const double d = (e.world.cast<double>() - query).norm();
      if (d < best) {
        best = d;
        best_i = e.index;
      }
    }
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
