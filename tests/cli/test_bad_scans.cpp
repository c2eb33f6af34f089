// `form run` on readable files holding bad scans: all points invalid or NaN, no points at all
// (files and bag messages), too few points for any feature, a grid of another size, timestamps repeated or going backwards, dropped scans.
// The documented recovery: the scan is skipped with a `form: warning: scan N (...) skipped:`
// line, the run goes on and exits 0 with one pose per registered scan.
#include <algorithm>
#include <cstring>
#include <limits>

#include "cli/cli_fixture.hpp"
#include "io/bag_writers.hpp"

namespace {

using namespace form_cli_test;

// `form run DIR` must skip exactly the scans in `skipped` (by index) and register the others.
// `result` (if given) receives the run's output.
void expect_skips(const fs::path& dir, int total, const std::vector<int>& skipped, const std::string& why,
                  CliResult* result = nullptr) {
  const CliResult r = run_form("run " + dir.string() + " -o " + (dir / "out").string());
  if (result != nullptr) *result = r;
  ASSERT_EQ(r.code, 0) << r.err;
  for (int i : skipped) {
    EXPECT_NE(r.err.find("form: warning: scan " + std::to_string(i) + " "), std::string::npos) << r.err;
  }
  if (!why.empty()) {
    EXPECT_NE(r.err.find(why), std::string::npos) << r.err;
  }
  size_t warnings = 0;
  for (size_t at = r.err.find("skipped:"); at != std::string::npos; at = r.err.find("skipped:", at + 1)) ++warnings;
  EXPECT_EQ(warnings, skipped.size()) << r.err;
  expect_valid_trajectory(dir / "out" / "poses_causal.tum", total - static_cast<int>(skipped.size()));
  expect_valid_trajectory(dir / "out" / "poses_smoothed.tum", total - static_cast<int>(skipped.size()));
}

void make_all_nan(form::Scan& s) {
  for (auto& p : s.points) p.setConstant(std::numeric_limits<float>::quiet_NaN());
  std::fill(s.valid.begin(), s.valid.end(), 0);
}

// A readable file with no usable point (all NaN, or none at all) is skipped with a warning
// naming it, wherever it sits in the folder (the first file is read when the source opens).
TEST(BadScans, AllNanAndEmptyPcdFilesAreSkipped) {
  const fs::path dir = fresh_dir("nan_scan");
  const int n = write_pcd_sequence(dir, small_sequence(), [](int i, form::Scan& s) {
    if (i == 0 || i == 5) make_all_nan(s);
  });
  std::ofstream(dir / "000009.pcd", std::ios::trunc)
      << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA ascii\n";
  CliResult r;
  expect_skips(dir, n, {0, 5, 9}, "no usable point", &r);
  EXPECT_NE(r.err.find("scan 0 skipped: " + (dir / "000000.pcd").string() + ": no usable point"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("scan 5 skipped: " + (dir / "000005.pcd").string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("scan 9 skipped: " + (dir / "000009.pcd").string() + ": no points"), std::string::npos) << r.err;
}

// The same for KITTI .bin scans: one all NaN, one of 0 bytes.
TEST(BadScans, AllNanAndEmptyKittiScansAreSkipped) {
  const fs::path dir = fresh_dir("nan_kitti");
  const int n = write_kitti_sequence(dir, small_sequence());
  const fs::path nan_bin = dir / "velodyne" / "000004.bin";
  std::vector<float> values(slurp(nan_bin).size() / sizeof(float), std::numeric_limits<float>::quiet_NaN());
  std::ofstream(nan_bin, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(values.data()), static_cast<std::streamsize>(values.size() * sizeof(float)));
  std::ofstream(dir / "velodyne" / "000007.bin", std::ios::binary | std::ios::trunc);
  CliResult r;
  expect_skips(dir, n, {4, 7}, "", &r);
  EXPECT_NE(r.err.find("000004.bin: no usable point"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("000007.bin: no points"), std::string::npos) << r.err;
}

// Scan 5 keeps 3 valid points. Today the estimator registers it (with a finite pose) rather
// than rejecting it; either way the run must go on and every written pose be finite.
TEST(BadScans, ScanWithThreePointsDoesNotBreakTheRun) {
  const fs::path dir = fresh_dir("few_points");
  const int n = write_pcd_sequence(dir, small_sequence(), [](int i, form::Scan& s) {
    if (i != 5) return;
    int kept = 0;
    for (size_t k = 0; k < s.valid.size(); ++k) {
      if (s.valid[k] && kept < 3) {
        ++kept;
      } else {
        s.valid[k] = 0;
      }
    }
  });
  const CliResult r = run_form("run " + dir.string() + " -o " + (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const int poses = count_lines(dir / "out" / "poses_causal.tum");
  EXPECT_TRUE(poses == n || poses == n - 1) << poses;
  expect_valid_trajectory(dir / "out" / "poses_causal.tum", poses);
}

TEST(BadScans, ScanOfAnotherGridSizeIsSkipped) {
  // Scan 4 has 8 rows instead of 16 (a different sensor setting mid-recording).
  const fs::path dir = fresh_dir("grid_size");
  const int n = write_pcd_sequence(dir, small_sequence(), [](int i, form::Scan& s) {
    if (i != 4) return;
    const int cells = 8 * s.cols;
    s.rows = 8;
    s.points.resize(static_cast<size_t>(cells));
    s.valid.resize(static_cast<size_t>(cells));
    if (s.has_times()) s.times.resize(static_cast<size_t>(cells));
  });
  expect_skips(dir, n, {4}, "");
}

// KITTI times.txt with scan 5 repeating scan 4's stamp and scan 8 going back before scan 7.
TEST(BadScans, RepeatedAndBackwardStampsAreSkipped) {
  const fs::path dir = fresh_dir("stamps");
  const int n = write_kitti_sequence(dir, small_sequence());
  std::vector<std::string> lines;
  {
    std::ifstream in(dir / "times.txt");
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  ASSERT_EQ(static_cast<int>(lines.size()), n);
  lines[5] = lines[4];
  lines[8] = lines[6];
  std::ofstream out(dir / "times.txt", std::ios::trunc);
  for (const auto& l : lines) out << l << '\n';
  out.close();
  expect_skips(dir, n, {5, 8}, "");
}

// Scans 4 and 5 never recorded (files and stamps missing): the run bridges the gap.
TEST(BadScans, DroppedScansAreBridged) {
  const fs::path dir = fresh_dir("dropped");
  const int n = write_kitti_sequence(dir, small_sequence());
  std::vector<std::string> times;
  {
    std::ifstream in(dir / "times.txt");
    for (std::string l; std::getline(in, l);) times.push_back(l);
  }
  fs::remove(dir / "poses.txt");
  std::ofstream out(dir / "times.txt", std::ios::trunc);
  for (int i = 0; i < n; ++i) {
    if (i == 4 || i == 5) continue;
    out << times[static_cast<size_t>(i)] << '\n';
  }
  out.close();
  fs::remove(dir / "velodyne" / "000004.bin");
  fs::remove(dir / "velodyne" / "000005.bin");
  const CliResult r = run_form("run " + dir.string() + " -o " + (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.err;
  expect_valid_trajectory(dir / "out" / "poses_causal.tum", n - 2);
  // The motion stays on the true path across the gap (the car moves ~1 m per scan).
  const form::sim::Simulator sim(small_sequence());
  const auto est = form::io::read_trajectory((dir / "out" / "poses_causal.tum").string());
  const auto& last = est.back();
  const form::Pose truth = sim.pose_at(last.stamp);
  EXPECT_LT((last.pose.translation() - truth.translation()).norm(), 0.5) << r.err;
}

// Bag messages (ROS 1 bag and MCAP) with every point NaN, or with no point at all, are skipped
// like files; the other messages are registered.
TEST(BadScans, AllNanAndEmptyBagMessagesAreSkipped) {
  using form::test::Layout;
  const fs::path dir = fresh_dir("nan_bag");
  for (const bool cdr : {false, true}) {
    SCOPED_TRACE(cdr ? "mcap" : "ros1 bag");
    form::test::TestTopic t{"/points", cdr ? "sensor_msgs/msg/PointCloud2" : "sensor_msgs/PointCloud2", {}};
    const int n = 8;
    for (int k = 0; k < n; ++k) {
      const std::uint32_t sec = 1700000000u, nsec = 100000000u * static_cast<std::uint32_t>(k);
      form::test::Cloud c = form::test::make_cloud(Layout::Ouster, 16, 64, sec, nsec, nullptr);
      if (k == 3) {  // every x, y, z NaN
        const float nan = std::numeric_limits<float>::quiet_NaN();
        for (size_t at = 0; at + 12 <= c.data.size(); at += c.point_step) {
          for (size_t f = 0; f < 3; ++f) std::memcpy(c.data.data() + at + 4 * f, &nan, sizeof(float));
        }
      }
      if (k == 5) {  // an empty message
        c.height = 1;
        c.width = 0;
        c.row_step = 0;
        c.data.clear();
      }
      t.messages.push_back({std::uint64_t{sec} * 1000000000ull + nsec, cdr ? form::test::encode_cdr(c) : form::test::encode_ros1(c)});
    }
    const fs::path bag = dir / (cdr ? "a.mcap" : "a.bag");
    cdr ? form::test::write_mcap(bag.string(), {t}, "zstd", "cdr", 2) : form::test::write_ros1_bag(bag.string(), {t}, "lz4", 2);
    const fs::path out = dir / (cdr ? "out_mcap" : "out_bag");
    const CliResult r = run_form("run " + bag.string() + " -o " + out.string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("form: warning: scan 3 skipped: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("no usable point (all 1024 are NaN"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("form: warning: scan 5 skipped: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(bag.filename().string()), std::string::npos) << r.err;
    expect_valid_trajectory(out / "poses_causal.tum", n - 2);
    expect_valid_trajectory(out / "poses_smoothed.tum", n - 2);
  }
}

}  // namespace
