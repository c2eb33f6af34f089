// `form run` on readable files holding bad scans: all points invalid or NaN, too few points for
// any feature, a grid of another size, timestamps repeated or going backwards, dropped scans.
// The documented recovery: the scan is skipped with a `form: warning: scan N (...) skipped:`
// line, the run goes on and exits 0 with one pose per registered scan.
#include <algorithm>
#include <limits>

#include "cli/cli_fixture.hpp"

namespace {

using namespace form_cli_test;

// `form run DIR` must skip exactly the scans in `skipped` (by index) and register the others.
void expect_skips(const fs::path& dir, int total, const std::vector<int>& skipped, const std::string& why) {
  const CliResult r = run_form("run " + dir.string() + " -o " + (dir / "out").string());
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

// An all-NaN file is refused by the reader (organize: "scan has no valid point"), which ends
// the run with a clear error; the poses of the scans before it stay valid.
TEST(BadScans, AllNanScanStopsWithAClearErrorAndKeepsEarlierPoses) {
  const fs::path dir = fresh_dir("nan_scan");
  write_pcd_sequence(dir, small_sequence(), [](int i, form::Scan& s) {
    if (i != 5) return;
    for (auto& p : s.points) p.setConstant(std::numeric_limits<float>::quiet_NaN());
    std::fill(s.valid.begin(), s.valid.end(), 0);
  });
  const CliResult r = run_form("run " + dir.string() + " -o " + (dir / "out").string());
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("form: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("000005.pcd"), std::string::npos) << r.err;
  expect_valid_trajectory(dir / "out" / "poses_causal.tum", 5);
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

}  // namespace
