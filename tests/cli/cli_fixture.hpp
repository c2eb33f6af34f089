#pragma once
// Helpers for the `form` end-to-end tests: run the binary, make small simulated sequences as
// KITTI and organized PCD folders, and check that written trajectories are valid.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "form/scan.hpp"
#include "run_binary.hpp"
#include "form_io/kitti_writer.hpp"
#include "form_io/trajectory_io.hpp"
#include "form_sim/simulator.hpp"

namespace form_cli_test {

namespace fs = std::filesystem;

using form_test::slurp;
using CliResult = form_test::RunResult;

// Runs `form ARGS` with stdout and stderr captured.
inline CliResult run_form(const std::string& args) { return form_test::run_binary(FORM_CLI_PATH, args, "form_cli_test"); }

// A fresh folder under the temp dir.
inline fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("form_cli_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A short simulated drive: VLP-16 (16 x 512) in the campus scene, 10 Hz.
inline form::sim::SimOptions small_sequence(double duration = 1.5) {
  form::sim::SimOptions o;
  o.scene = "campus";
  o.sensor = "vlp16";
  o.motion = "car";
  o.cols = 512;
  o.duration = duration;
  o.seed = 3;
  return o;
}

// Organized ASCII PCD (HEIGHT = rows), invalid cells as NaN.
inline void write_organized_pcd(const fs::path& path, const form::Scan& scan) {
  std::ofstream out(path);
  out << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << scan.cols << "\nHEIGHT "
      << scan.rows << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << scan.size() << "\nDATA ascii\n";
  for (int i = 0; i < scan.size(); ++i) {
    const auto& p = scan.points[static_cast<size_t>(i)];
    if (scan.valid[static_cast<size_t>(i)]) {
      out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    } else {
      out << "nan nan nan\n";
    }
  }
}

// Writes the sequence as DIR/NNNNNN.pcd; `edit(i, scan)` may change scan i first.
inline int write_pcd_sequence(const fs::path& dir, const form::sim::SimOptions& o,
                              const std::function<void(int, form::Scan&)>& edit = {}) {
  const form::sim::Simulator sim(o);
  fs::create_directories(dir);
  for (int i = 0; i < sim.num_scans(); ++i) {
    form::sim::SimScan s = sim.scan(i);
    if (edit) edit(i, s.scan);
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.pcd", i);
    write_organized_pcd(dir / name, s.scan);
  }
  return sim.num_scans();
}

// KITTI folder (velodyne/, times.txt, poses.txt) of the sequence.
inline int write_kitti_sequence(const fs::path& dir, const form::sim::SimOptions& o) {
  const form::sim::Simulator sim(o);
  form::io::KittiSequenceWriter writer(dir.string());
  for (int i = 0; i < sim.num_scans(); ++i) {
    const form::sim::SimScan s = sim.scan(i);
    writer.write(s.scan, s.stamp, s.pose);
  }
  return sim.num_scans();
}

// Every pose of a written trajectory is finite, stamps strictly increase (read_trajectory checks
// that) and there are `expected` of them (< 0: any number).
inline void expect_valid_trajectory(const fs::path& path, int expected) {
  ASSERT_TRUE(fs::exists(path)) << path;
  form::io::Trajectory t;
  ASSERT_NO_THROW(t = form::io::read_trajectory(path.string(), form::io::TrajectoryFormat::Tum)) << path;
  if (expected >= 0) {
    EXPECT_EQ(static_cast<int>(t.size()), expected) << path;
  }
  for (const auto& p : t) {
    ASSERT_TRUE(p.pose.matrix().allFinite()) << path << " at " << p.stamp;
  }
}

inline int count_lines(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) n += !line.empty() && line[0] != '#';
  return n;
}

}  // namespace form_cli_test
