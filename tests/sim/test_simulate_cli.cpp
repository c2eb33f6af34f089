// `form simulate` end to end (skipped when the form binary has not been built).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "form_io/file_utils.hpp"
#include "form_io/kitti_reader.hpp"
#include "form_io/trajectory_io.hpp"
#include "form_sim/simulator.hpp"

namespace {

const std::filesystem::path kForm = std::filesystem::path(FORM_BINARY_DIR) / "bin" / "form";

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(SimulateCli, WritesTheSequenceTheSimulatorMakes) {
  if (!std::filesystem::exists(kForm)) GTEST_SKIP() << kForm << " not built";
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "form_simulate_cli_test";
  std::filesystem::remove_all(dir);
  const std::string cmd = kForm.string() +
                          " simulate --scene corridor --sensor vlp16 --motion handheld --duration 0.3 --cols 256"
                          " --no-noise --seed 5 --progress 0 --out " + dir.string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);

  form::sim::SimOptions o;
  o.scene = "corridor";
  o.sensor = "vlp16";
  o.motion = "handheld";
  o.duration = 0.3;
  o.cols = 256;
  o.noise = false;
  o.seed = 5;
  const form::sim::Simulator sim(o);
  const form::io::Trajectory tum = form::io::read_trajectory((dir / "ground_truth.tum").string());
  const std::vector<form::Pose> poses = form::io::read_kitti_poses((dir / "poses.txt").string());
  const std::vector<double> times = form::io::read_number_column((dir / "times.txt").string());
  ASSERT_EQ(tum.size(), 3u);
  ASSERT_EQ(poses.size(), 3u);
  ASSERT_EQ(times.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const form::sim::SimScan s = sim.scan(i);
    EXPECT_DOUBLE_EQ(times[static_cast<size_t>(i)], s.stamp);
    EXPECT_NEAR(tum[static_cast<size_t>(i)].stamp, s.stamp, 1e-9);
    EXPECT_TRUE(tum[static_cast<size_t>(i)].pose.isApprox(s.pose, 1e-9));
    EXPECT_TRUE(poses[static_cast<size_t>(i)].isApprox(s.pose, 1e-12));
    char name[16];
    std::snprintf(name, sizeof(name), "%06d.bin", i);
    const form::io::RawCloud cloud = form::io::read_kitti_bin((dir / "velodyne" / name).string());
    ASSERT_EQ(cloud.xyz.size(), static_cast<size_t>(form::count_valid(s.scan)));
  }
  const std::string meta = slurp(dir / "form_sim.txt");
  EXPECT_NE(meta.find("rows: 16\n"), std::string::npos);
  EXPECT_NE(meta.find("cols: 256\n"), std::string::npos);
  EXPECT_NE(meta.find("noise: false\n"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(SimulateCli, UnknownSceneFails) {
  if (!std::filesystem::exists(kForm)) GTEST_SKIP() << kForm << " not built";
  const std::filesystem::path err = std::filesystem::temp_directory_path() / "form_simulate_cli_err.txt";
  const std::string cmd = kForm.string() + " simulate --scene moon --out /tmp/form_never 2> " + err.string();
  EXPECT_NE(std::system(cmd.c_str()), 0);
  const std::string text = slurp(err);
  EXPECT_NE(text.find("unknown scene 'moon'"), std::string::npos) << text;
  EXPECT_NE(text.find("urban"), std::string::npos) << text;
  EXPECT_FALSE(std::filesystem::exists("/tmp/form_never"));
}
