// Keyscan decisions (Sec. III-C) on constructed match counts.
#include <gtest/gtest.h>

#include <map>

#include "form/keyscans.hpp"

namespace form {
namespace {

struct Counts {
  std::map<std::pair<int, int>, int> m;
  int operator()(int from, int to) const {
    auto it = m.find({from, to});
    return it == m.end() ? 0 : it->second;
  }
};

TEST(Keyscans, FirstScanIsKeyscanAndRecentWindowFills) {
  Config c;
  c.max_num_recent_scans = 3;
  KeyscanManager k(c);
  Counts counts;
  auto kp = [](int) { return 100; };
  // Every scan matches the previous one and scan 0 heavily, so nothing leaves early.
  for (int s = 0; s <= 3; ++s) {
    if (s > 0) {
      counts.m[{s, s - 1}] = 50;
      counts.m[{s, 0}] = 10;
    }
    EXPECT_TRUE(k.step(s, std::cref(counts), kp).empty()) << s;
  }
  EXPECT_TRUE(k.is_keyscan(0));
  EXPECT_EQ(k.recent().size(), 3u);
}

TEST(Keyscans, OldestBecomesKeyscanOnlyAboveRatio) {
  Config c;
  c.max_num_recent_scans = 2;
  c.keyscan_match_ratio = 0.1;
  KeyscanManager k(c);
  Counts counts;
  auto kp = [](int) { return 100; };
  k.step(0, std::cref(counts), kp);
  counts.m[{1, 0}] = 5;
  k.step(1, std::cref(counts), kp);
  counts.m[{2, 1}] = 5;
  counts.m[{2, 0}] = 5;
  k.step(2, std::cref(counts), kp);
  // Scan 3 arrives: recent = {1, 2, 3} > 2, so scan 1 is scored against recent {2, 3}:
  // (matches 2->1 + 3->1) / (2 * 100). With 3->1 = 15: 20 / 200 = 0.1, not > 0.1.
  counts.m[{3, 1}] = 15;
  counts.m[{3, 0}] = 1;
  std::vector<int> out = k.step(3, std::cref(counts), kp);
  EXPECT_EQ(out, std::vector<int>{1});
  EXPECT_FALSE(k.is_keyscan(1));
  // Scan 4: scan 2 scored with (3->2 + 4->2) = 30 / 200 = 0.15 > 0.1: keyscan.
  counts.m[{3, 2}] = 10;
  counts.m[{4, 2}] = 20;
  counts.m[{4, 0}] = 1;
  out = k.step(4, std::cref(counts), kp);
  EXPECT_TRUE(out.empty());
  EXPECT_TRUE(k.is_keyscan(2));
}

TEST(Keyscans, UnusedKeyscanMarginalizedAfterNSteps) {
  Config c;
  c.max_num_recent_scans = 1;
  c.max_steps_unused_keyscan = 2;
  KeyscanManager k(c);
  Counts counts;
  auto kp = [](int) { return 10; };
  k.step(0, std::cref(counts), kp);
  // No scan ever matches scan 0 again: unused counts 1, 2 are kept, 3 > 2 leaves.
  EXPECT_TRUE(k.step(1, std::cref(counts), kp).empty());  // recent {1}
  std::vector<int> out = k.step(2, std::cref(counts), kp);  // 1 scored: 0 matches -> marginalized
  EXPECT_EQ(out, std::vector<int>{1});
  out = k.step(3, std::cref(counts), kp);
  EXPECT_EQ(out, (std::vector<int>{0, 2}));
}

// One recent scan and keyscans never unused: at every step the previous scan qualifies.
struct Chain {
  Counts counts;
  KeyscanManager k;
  explicit Chain(int max_keyscans) : k(config(max_keyscans)) { k.step(0, std::cref(counts), keypoints); }
  std::vector<int> step(int s, int cap = 0) {
    counts.m[{s, s - 1}] = 5;
    return k.step(s, std::cref(counts), keypoints, cap);
  }
  static Config config(int max_keyscans) {
    Config c;
    c.max_num_recent_scans = 1;
    c.max_num_keyscans = max_keyscans;
    c.max_steps_unused_keyscan = 100;
    return c;
  }
  static int keypoints(int) { return 1; }
};

TEST(Keyscans, CapOnKeyscansDropsOldest) {
  Chain chain(2);
  for (int s = 1; s < 6; ++s) {
    const std::vector<int> out = chain.step(s);
    EXPECT_LE(chain.k.keyscans().size(), 2u);
    if (s >= 3) {
      EXPECT_EQ(out, std::vector<int>{s - 3});
    }
  }
}

// The time budget's last lever lowers N_key for a step: the oldest keyscans leave at once,
// and without it the count grows back one keyscan per step at most.
TEST(Keyscans, StepCapLowersTheKeyscansForThatStep) {
  Chain chain(10);
  for (int s = 1; s < 7; ++s) chain.step(s);
  ASSERT_EQ(chain.k.keyscans(), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(chain.step(7, 3), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(chain.k.keyscans(), (std::vector<int>{4, 5, 6}));
  EXPECT_TRUE(chain.step(8).empty());
  EXPECT_EQ(chain.k.keyscans(), (std::vector<int>{4, 5, 6, 7}));
  EXPECT_EQ(chain.step(9, 20), std::vector<int>{});  // above N_key: N_key holds
}

}  // namespace
}  // namespace form
