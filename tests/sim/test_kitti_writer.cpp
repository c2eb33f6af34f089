// Simulated sequences written as KITTI folders read back exactly with the form_io readers.
#include <gtest/gtest.h>

#include <filesystem>

#include "form/error.hpp"
#include "form_io/file_utils.hpp"
#include "form_io/kitti_reader.hpp"
#include "form_io/kitti_writer.hpp"
#include "form_io/organize.hpp"
#include "form_sim/simulator.hpp"

namespace fs = form::sim;

TEST(KittiWriter, RoundTripThroughTheReader) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "form_sim_kitti_writer_test";
  std::filesystem::remove_all(dir);
  fs::SimOptions o;
  o.sensor = "vlp16";
  o.cols = 512;
  o.duration = 0.3;
  const fs::Simulator sim(o);
  std::vector<fs::SimScan> scans;
  {
    form::io::KittiSequenceWriter writer(dir.string());
    for (int i = 0; i < sim.num_scans(); ++i) {
      scans.push_back(sim.scan(i));
      writer.write(scans.back().scan, scans.back().stamp, scans.back().pose);
    }
    EXPECT_EQ(writer.count(), 3);
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "velodyne" / "000002.bin"));
  const std::vector<form::Pose> poses = form::io::read_kitti_poses((dir / "poses.txt").string());
  const std::vector<double> times = form::io::read_number_column((dir / "times.txt").string());
  ASSERT_EQ(poses.size(), 3u);
  ASSERT_EQ(times.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(times[i], scans[i].stamp);
    EXPECT_TRUE(poses[i].matrix().isApprox(scans[i].pose.matrix(), 1e-12));
    // Points: valid cells in row-major order (ring by ring from the top, columns in order).
    const form::io::RawCloud cloud = form::io::read_kitti_bin((dir / "velodyne" / (std::string("00000") + char('0' + i) + ".bin")).string());
    const form::Scan& scan = scans[i].scan;
    std::vector<int> rows;
    size_t k = 0;
    for (int c = 0; c < scan.size(); ++c) {
      if (!scan.valid[static_cast<size_t>(c)]) continue;
      ASSERT_LT(k, cloud.xyz.size());
      EXPECT_EQ(cloud.xyz[k], scan.points[static_cast<size_t>(c)]);
      rows.push_back(c / scan.cols);
      ++k;
    }
    EXPECT_EQ(k, cloud.xyz.size());
    // The rows come back from the exact beam elevations.
    EXPECT_EQ(form::io::rings_from_elevation(cloud.xyz, scan.rows), rows);
  }
  std::filesystem::remove_all(dir);
}

TEST(KittiWriter, Errors) {
  form::Scan scan;
  scan.rows = 1;
  scan.cols = 2;
  scan.points.assign(2, Eigen::Vector3f::Ones());
  scan.valid.assign(2, 1);
  EXPECT_THROW(form::io::write_kitti_bin("/nonexistent_dir_form/x.bin", scan), form::Error);
  EXPECT_THROW(form::io::write_kitti_bin("/tmp/x.bin", scan, {1.0f}), form::Error);
  EXPECT_EQ(form::io::format_kitti_pose(form::Pose::Identity()), "1 0 0 0 0 1 0 0 0 0 1 0");
}
