// Trajectory files: round trips per format, stamps, header, detection and error paths.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "form/error.hpp"
#include "form_io/trajectory_io.hpp"

namespace {

namespace fs = std::filesystem;
using form::io::read_trajectory;
using form::io::Trajectory;
using form::io::TrajectoryFormat;

class TrajectoryFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("form_traj_io_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write_text(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  static std::string read_text(const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // Error message of read_trajectory(p), or "" when it does not throw.
  static std::string error_of(const std::string& p) {
    try {
      read_trajectory(p);
    } catch (const form::Error& e) {
      return e.what();
    }
    return "";
  }

  // Random poses at epoch stamps with sub-microsecond parts.
  static Trajectory random_trajectory(int count) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-100.0, 100.0);
    Trajectory t;
    double stamp = 1646304541.527137;
    for (int k = 0; k < count; ++k) {
      form::Pose p = form::Pose::Identity();
      p.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
      p.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
      t.push_back({stamp, p});
      stamp += 0.1 + 1e-7 * k;
    }
    return t;
  }

  static void expect_same(const Trajectory& a, const Trajectory& b, bool stamps) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (stamps) {
        EXPECT_EQ(a[k].stamp, b[k].stamp) << k;  // exact
      }
      EXPECT_EQ(a[k].pose.translation(), b[k].pose.translation()) << k;  // exact
      EXPECT_TRUE(a[k].pose.linear().isApprox(b[k].pose.linear(), 1e-14)) << k;
    }
  }

  fs::path dir_;
};

TEST(TrajectoryStamp, FormatAndParse) {
  using form::io::format_stamp;
  using form::io::parse_stamp;
  EXPECT_EQ(format_stamp(1646304541.527137), "1646304541.527137000");
  EXPECT_EQ(parse_stamp("1646304541.527137000"), 1646304541.527137);
  EXPECT_EQ(format_stamp(0.1), "0.100000000");
  EXPECT_EQ(format_stamp(12.0), "12.000000000");
  EXPECT_EQ(format_stamp(1e-10), "0.000000000");  // finer than 1 ns rounds
  EXPECT_EQ(format_stamp(1.0000000007), "1.000000001");
  EXPECT_EQ(parse_stamp("1.5e2"), 150.0);  // scientific notation (evalio issue #70)
  EXPECT_EQ(parse_stamp("+3.25"), 3.25);
  EXPECT_THROW(parse_stamp("12.5s"), form::Error);
  EXPECT_THROW(parse_stamp("nan"), form::Error);
  // Double -> text -> double is exact for epoch stamps.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(1.6e9, 1.7e9);
  for (int k = 0; k < 2000; ++k) {
    const double s = u(rng);
    ASSERT_EQ(parse_stamp(format_stamp(s)), s) << format_stamp(s);
  }
}

TEST(TrajectoryFormatName, Names) {
  EXPECT_EQ(form::io::parse_trajectory_format("tum"), TrajectoryFormat::Tum);
  EXPECT_EQ(form::io::parse_trajectory_format("kitti"), TrajectoryFormat::Kitti);
  EXPECT_EQ(form::io::parse_trajectory_format("csv"), TrajectoryFormat::EvalioCsv);
  EXPECT_EQ(form::io::parse_trajectory_format("evalio"), TrajectoryFormat::EvalioCsv);
  EXPECT_THROW(form::io::parse_trajectory_format("g2o"), form::Error);
}

TEST_F(TrajectoryFiles, TumRoundTrip) {
  const Trajectory t = random_trajectory(50);
  form::io::write_trajectory(path("a.tum"), t, TrajectoryFormat::Tum);
  EXPECT_EQ(form::io::detect_trajectory_format(path("a.tum")), TrajectoryFormat::Tum);
  expect_same(t, read_trajectory(path("a.tum")), true);
}

TEST_F(TrajectoryFiles, EvalioCsvRoundTripAndHeader) {
  const Trajectory t = random_trajectory(20);
  form::io::write_trajectory(path("gt.csv"), t, TrajectoryFormat::EvalioCsv,
                             form::io::evalio_ground_truth_metadata("newer_college_2020/short_experiment"));
  const std::string text = read_text(path("gt.csv"));
  EXPECT_EQ(text.substr(0, text.find("\n1646304541")),
            "# sequence: newer_college_2020/short_experiment\n"
            "# type: ground_truth\n"
            "# \n"
            "# timestamp, x, y, z, qx, qy, qz, qw");
  EXPECT_EQ(form::io::detect_trajectory_format(path("gt.csv")), TrajectoryFormat::EvalioCsv);
  expect_same(t, read_trajectory(path("gt.csv")), true);
  const auto meta = form::io::read_csv_metadata(path("gt.csv"));
  ASSERT_EQ(meta.size(), 2u);
  EXPECT_EQ(meta[1], (std::pair<std::string, std::string>("type", "ground_truth")));
}

TEST_F(TrajectoryFiles, EvalioCsvRowFormat) {
  form::Pose p = form::Pose::Identity();
  p.translation() = Eigen::Vector3d(1.5, -2.0, 0.000001);
  form::io::write_trajectory(path("e.csv"), {{1646304541.5, p}}, TrajectoryFormat::EvalioCsv);
  EXPECT_EQ(read_text(path("e.csv")), "# timestamp, x, y, z, qx, qy, qz, qw\n1646304541.500000000,1.5,-2,1e-06,0,0,0,1\n");
}

TEST_F(TrajectoryFiles, ExperimentMetadataAndRewrite) {
  form::io::EvalioExperiment e;
  e.name = "form";
  e.sequence = "hilti_2022/basement_2";
  e.pipeline = "form";
  e.pipeline_version = "0.1.0";
  e.sequence_length = 740;
  e.pipeline_params = {{"voxel_width", "0.5"}, {"fixed_lag", "10"}};
  const auto started = form::io::evalio_experiment_metadata(e);
  EXPECT_EQ(started.front(), "max_step_elapsed: null");
  EXPECT_EQ(started[3], "pipeline_params:");
  EXPECT_EQ(started[4], "  fixed_lag: 10");  // nested keys sorted too
  EXPECT_EQ(started.back(), "type: experiment");
  {
    form::io::TrajectoryWriter writer(path("form.csv"), TrajectoryFormat::EvalioCsv, started);
    writer.write({1.0, form::Pose::Identity()});
    writer.write({2.0, form::Pose::Identity()});
  }
  e.status = "complete";
  e.total_elapsed = 12.5;
  e.max_step_elapsed = 0.25;
  form::io::rewrite_csv_metadata(path("form.csv"), form::io::evalio_experiment_metadata(e));
  const auto meta = form::io::read_csv_metadata(path("form.csv"));
  std::map<std::string, std::string> m(meta.begin(), meta.end());
  EXPECT_EQ(m["status"], "complete");
  EXPECT_EQ(m["total_elapsed"], "12.5");
  EXPECT_EQ(m["sequence"], "hilti_2022/basement_2");
  EXPECT_EQ(m.count("voxel_width"), 0u);  // nested
  EXPECT_EQ(read_trajectory(path("form.csv")).size(), 2u);
}

TEST_F(TrajectoryFiles, WriterFlushesEveryLine) {
  form::io::TrajectoryWriter writer(path("live.tum"), TrajectoryFormat::Tum);
  writer.write({0.0, form::Pose::Identity()});
  writer.write({0.1, form::Pose::Identity()});
  // Still open: what is on disk must already be a valid file.
  EXPECT_EQ(read_trajectory(path("live.tum")).size(), 2u);
}

TEST_F(TrajectoryFiles, KittiRoundTripWithTimes) {
  const Trajectory t = random_trajectory(10);
  form::io::write_trajectory(path("poses.txt"), t, TrajectoryFormat::Kitti);
  EXPECT_EQ(form::io::detect_trajectory_format(path("poses.txt")), TrajectoryFormat::Kitti);
  // No times: index * 0.1 s.
  const Trajectory no_times = read_trajectory(path("poses.txt"));
  expect_same(t, no_times, false);
  EXPECT_DOUBLE_EQ(no_times[3].stamp, 0.3);
  // Explicit times file.
  form::io::write_kitti_times(path("stamps.txt"), t);
  expect_same(t, read_trajectory(path("poses.txt"), TrajectoryFormat::Kitti, path("stamps.txt")), true);
  // times.txt beside the poses is picked up.
  fs::copy_file(path("stamps.txt"), path("times.txt"));
  expect_same(t, read_trajectory(path("poses.txt")), true);
}

TEST_F(TrajectoryFiles, KittiTimesInScientificNotation) {
  write_text("p.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n");
  write_text("t.txt", "0.000000e+00\n1.036224e-01\n");
  const Trajectory t = read_trajectory(path("p.txt"), TrajectoryFormat::Kitti, path("t.txt"));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[1].stamp, 0.1036224);
  EXPECT_EQ(t[1].pose.translation().x(), 1.0);
  write_text("short.txt", "0.0\n");
  EXPECT_THROW(read_trajectory(path("p.txt"), TrajectoryFormat::Kitti, path("short.txt")), form::Error);
}

TEST_F(TrajectoryFiles, CommentsBlankLinesAndCrlf) {
  write_text("c.tum", "# stamp x y z qx qy qz qw\n\n0.0 1 2 3 0 0 0 1\r\n  \n0.5\t4 5 6 0 0 0 1\n");
  const Trajectory t = read_trajectory(path("c.tum"));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[1].stamp, 0.5);
  EXPECT_EQ(t[1].pose.translation(), Eigen::Vector3d(4, 5, 6));
}

TEST_F(TrajectoryFiles, QuaternionsAreNormalized) {
  write_text("q.tum", "0 0 0 0 0 0 0 2\n1 0 0 0 0 0 1 1\n");
  const Trajectory t = read_trajectory(path("q.tum"));
  EXPECT_TRUE(t[0].pose.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-15));
  const Eigen::Matrix3d rz90 = Eigen::AngleAxisd(EIGEN_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(t[1].pose.linear().isApprox(rz90, 1e-15));
}

TEST_F(TrajectoryFiles, ErrorsNameFileAndLine) {
  const std::string p = write_text("poses.tum", "0 0 0 0 0 0 0 1\n# note\n1 0 0 0 0\n");
  EXPECT_EQ(error_of(p), p + ":3: expected 8 numbers, got 5");
  EXPECT_EQ(error_of(write_text("bad.tum", "0 0 0 0 0 0 0 1\n1 0 x 0 0 0 0 1\n")),
            path("bad.tum") + ":2: field 3 is not a number: 'x'");
  EXPECT_EQ(error_of(write_text("zero.tum", "0 0 0 0 0 0 0 0\n")), path("zero.tum") + ":1: zero quaternion");
  EXPECT_EQ(error_of(write_text("order.tum", "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n")),
            path("order.tum") + ":3: stamp 1.000000000 does not increase (previous 1.000000000)");
  EXPECT_NE(error_of(write_text("back.csv", "# timestamp, x, y, z, qx, qy, qz, qw\n2.0,0,0,0,0,0,0,1\n1.0,0,0,0,0,0,0,1\n"))
                .find("back.csv:3: stamp"),
            std::string::npos);
  EXPECT_EQ(error_of(write_text("rot.txt", "2 0 0 0 0 1 0 0 0 0 1 0\n")),
            path("rot.txt") + ":1: the 3x3 block is not a rotation matrix");
  EXPECT_EQ(error_of(write_text("six.txt", "1 2 3 4 5 6\n")),
            path("six.txt") +
                ": cannot tell the trajectory format: first data line has 6 fields (expected 8 for TUM, 12 for "
                "KITTI, or commas for evalio CSV)");
  EXPECT_EQ(error_of(write_text("empty.tum", "# nothing\n")), path("empty.tum") + ": no poses in file");
  EXPECT_EQ(error_of(path("missing.tum")), path("missing.tum") + ": cannot open file");
  EXPECT_THROW(read_trajectory(write_text("nine.csv", "1.0,0,0,0,0,0,0,1,9\n")), form::Error);
}

TEST_F(TrajectoryFiles, HeaderOnlyCsvIsEmpty) {
  write_text("h.csv", "# type: experiment\n# timestamp, x, y, z, qx, qy, qz, qw\n");
  EXPECT_TRUE(read_trajectory(path("h.csv")).empty());
}

TEST(TrajectoryRealData, OusterKittiPoses) {
  const fs::path file = fs::path(FORM_SHARED_DIR) / "data/pcap/ouster/OS-1-128_v2.3.0_1024x10_lb_n3_poses_kitti.txt";
  if (!fs::exists(file)) GTEST_SKIP() << "no " << file;
  const Trajectory t = read_trajectory(file.string());
  ASSERT_EQ(t.size(), 3u);
  EXPECT_DOUBLE_EQ(t[2].stamp, 0.2);
  EXPECT_DOUBLE_EQ(t[1].pose.translation().x(), 2.454105091588855148e-01);
  EXPECT_DOUBLE_EQ(t[2].pose.translation().z(), -5.543355931162466388e-04);
  EXPECT_NEAR(t[1].pose.linear()(0, 0), 9.999972560089028795e-01, 1e-12);
}

}  // namespace
