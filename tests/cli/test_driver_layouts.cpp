// `form run` on one simulated drive delivered the way different drivers publish it: heads
// turning clockwise or counter-clockwise from different start azimuths, Velodyne / Ouster /
// Hesai / xyz-only field layouts in ROS 1 bags, MCAP and ROS 2 bags, and a KITTI folder
// (times from the azimuth). The reader has to infer rows, spin, sweep start and point times;
// whatever it gets wrong shows as motion distortion the deskew cannot remove. Each run's
// smoothed RTE_1 must match the estimator fed the simulator's exact scans in process.
#include <cmath>

#include "cli/cli_fixture.hpp"
#include "form/estimator.hpp"
#include "form_eval/match.hpp"
#include "form_eval/metrics.hpp"
#include "io/bag_writers.hpp"

namespace {

using namespace form_cli_test;
using form::test::Layout;

constexpr double kBase = 1700000000.0;  // the bags' clock: a realistic epoch stamp

struct Case {
  const char* name;
  const char* sensor;
  int cols;
  bool clockwise;
  double start_deg;
  Layout layout;
  const char* container;  // "ros1", "mcap", "ros2" or "kitti"
  double rate_hz = 10.0;
};

form::sim::SimOptions drive(const Case& c) {
  form::sim::SimOptions o;
  o.scene = "campus";
  o.motion = "handheld";
  o.sensor = c.sensor;
  o.cols = c.cols;
  o.duration = 4.0;
  o.seed = 2;
  o.clockwise = c.clockwise;
  o.start_azimuth_deg = c.start_deg;
  o.rate_hz = c.rate_hz;
  return o;
}

// Sweep starts on the bags' clock (base kBase) or the KITTI folder's (times.txt from 0).
form::io::Trajectory ground_truth(const form::sim::Simulator& sim, double base = kBase) {
  form::io::Trajectory gt;
  for (int i = 0; i < sim.num_scans(); ++i) gt.push_back({base + i / sim.options().rate_hz, sim.pose_at(i / sim.options().rate_hz)});
  return gt;
}

double rte1(const form::io::Trajectory& gt, const form::io::Trajectory& est) {
  return form::eval::rte(form::eval::match_and_align(gt, est), 1.0).trans_rmse_m;
}

// The estimator on the simulator's scans (exact grid and times), smoothed poses.
form::io::Trajectory in_process(const form::sim::Simulator& sim) {
  form::Config config;
  config.num_threads = 2;
  form::Estimator estimator(config);
  form::io::Trajectory out;
  for (int i = 0; i < sim.num_scans(); ++i) {
    const form::sim::SimScan s = sim.scan(i);
    estimator.register_scan(s.scan, kBase + s.stamp);
    for (const form::SmoothedPose& p : estimator.pop_smoothed()) out.push_back({p.stamp, p.pose});
  }
  // The window still holds the newest scans (and keyscans already popped).
  for (const form::SmoothedPose& p : estimator.window_poses()) {
    if (out.empty() || p.stamp > out.back().stamp) out.push_back({p.stamp, p.pose});
  }
  return out;
}

// Writes the drive in the case's layout and container; returns the path to run on.
fs::path write_recording(const Case& c, const form::sim::Simulator& sim, const fs::path& dir) {
  if (std::string(c.container) == "kitti") {
    write_kitti_sequence(dir / "kitti", sim.options());
    return dir / "kitti";
  }
  const double period = 1.0 / sim.options().rate_hz;
  form::test::TestTopic topic{"/points", std::string(c.container) == "ros1" ? "sensor_msgs/PointCloud2"
                                                                              : "sensor_msgs/msg/PointCloud2", {}};
  for (int i = 0; i < sim.num_scans(); ++i) {
    const form::sim::SimScan s = sim.scan(i);
    const form::test::Cloud cloud = form::test::sweep_cloud(c.layout, s.scan, kBase + s.stamp, period);
    const auto ns = static_cast<std::uint64_t>(cloud.sec) * 1000000000ull + cloud.nsec;
    topic.messages.push_back({ns, std::string(c.container) == "ros1" ? form::test::encode_ros1(cloud)
                                                                     : form::test::encode_cdr(cloud)});
  }
  const std::string container = c.container;
  if (container == "ros1") {
    form::test::write_ros1_bag((dir / "drive.bag").string(), {topic}, "lz4", 4);
    return dir / "drive.bag";
  }
  if (container == "mcap") {
    form::test::write_mcap((dir / "drive.mcap").string(), {topic}, "zstd", "cdr", 4);
    return dir / "drive.mcap";
  }
  form::test::write_ros2_bag((dir / "drive_bag").string(), {topic});
  return dir / "drive_bag";
}

form::io::Trajectory run_cli(const fs::path& input, const fs::path& out, const std::string& extra = "") {
  const CliResult r = run_form("run " + input.string() + " -j 2 -q -o " + out.string() + extra);
  EXPECT_EQ(r.code, 0) << r.err;
  return form::io::read_trajectory((out / "poses_smoothed.tum").string(), form::io::TrajectoryFormat::Tum);
}

class DriverLayouts : public ::testing::TestWithParam<Case> {};

TEST_P(DriverLayouts, OdometryMatchesTheExactScans) {
  const Case& c = GetParam();
  const form::sim::Simulator sim(drive(c));
  const double reference = rte1(ground_truth(sim), in_process(sim));
  const fs::path dir = fresh_dir(std::string("layout_") + c.name);
  const fs::path input = write_recording(c, sim, dir);
  const form::io::Trajectory est = run_cli(input, dir / "out");
  const form::io::Trajectory gt = ground_truth(sim, std::string(c.container) == "kitti" ? 0.0 : kBase);
  ASSERT_EQ(est.size(), gt.size());
  const double got = rte1(gt, est);
  std::printf("[ %-22s ] smoothed RTE_1 %.4f m, exact scans in process %.4f m\n", c.name, got, reference);
  EXPECT_LT(got, 1.25 * reference + 0.002) << c.name;
  if (!HasFailure()) fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    Drives, DriverLayouts,
    ::testing::Values(Case{"velodyne_vlp16_cw_90", "vlp16", 900, true, 90.0, Layout::Velodyne, "ros1"},
                      Case{"ouster_os1_cw_180", "os1-64", 512, true, 180.0, Layout::Ouster, "mcap"},
                      Case{"ouster_colmajor_ccw_m45", "os1-64", 512, false, -45.0, Layout::OusterColumnMajor, "ros2"},
                      Case{"hesai_xt32_cw_0", "pandarxt32", 1000, true, 0.0, Layout::Hesai, "ros2"},
                      Case{"xyz_hdl64_cw_270", "hdl64", 1024, true, 270.0, Layout::Xyz, "ros1"},
                      Case{"xyz_vlp16_ccw_30", "vlp16", 900, false, 30.0, Layout::Xyz, "mcap"},
                      Case{"velodyne_xyz_vlp16_cw_200", "vlp16", 900, true, 200.0, Layout::VelodyneXyz, "ros1"},
                      Case{"xyz_vlp16_20hz", "vlp16", 900, true, 0.0, Layout::Xyz, "ros2", 20.0},
                      Case{"kitti_vlp16_cw_135", "vlp16", 900, true, 135.0, Layout::Xyz, "kitti"}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

// The ROS 1 Velodyne driver without a cut angle publishes a fixed number of packets a message
// (76 for a VLP-16 at 600 rpm, 75.4 a turn): each cloud covers a bit more than a turn and
// starts a few degrees later than the one before. Here every message holds 1.5 % more firings
// than a turn, cut from the simulator's continuous firing stream.
TEST(DriverLayouts, VelodyneMessagesOfMoreThanATurnDriftingStart) {
  const Case c{"velodyne_overlap", "vlp16", 900, true, 90.0, Layout::Velodyne, "ros1"};
  const form::sim::Simulator sim(drive(c));
  const int rows = sim.sensor().rows, cols = sim.sensor().cols;
  const double rate = sim.options().rate_hz, firing = 1.0 / (cols * rate);
  const int per_message = cols + cols * 3 / 200;
  const int messages = (sim.num_scans() - 1) * cols / per_message;
  form::test::TestTopic topic{"/points", "sensor_msgs/PointCloud2", {}};
  form::io::Trajectory gt;
  std::vector<form::sim::SimScan> scans;
  for (int i = 0; i < sim.num_scans(); ++i) scans.push_back(sim.scan(i));
  for (int k = 0; k < messages; ++k) {
    form::Scan m;
    m.rows = rows;
    m.cols = per_message;
    m.points.resize(static_cast<size_t>(rows) * per_message);
    m.times.resize(m.points.size());
    m.valid.resize(m.points.size());
    for (int j = 0; j < per_message; ++j) {
      const int g = k * per_message + j;  // firing index in the whole recording
      const form::Scan& from = scans[static_cast<size_t>(g / cols)].scan;
      for (int r = 0; r < rows; ++r) {
        const size_t dst = static_cast<size_t>(r) * per_message + j, src = static_cast<size_t>(r) * cols + g % cols;
        m.points[dst] = from.points[src];
        m.valid[dst] = from.valid[src];
        m.times[dst] = static_cast<float>(j * firing);
      }
    }
    const double start = k * per_message * firing;
    const form::test::Cloud cloud = form::test::sweep_cloud(c.layout, m, kBase + start, per_message * firing);
    topic.messages.push_back({static_cast<std::uint64_t>(cloud.sec) * 1000000000ull + cloud.nsec, form::test::encode_ros1(cloud)});
    gt.push_back({kBase + start, sim.pose_at(start)});
  }
  const fs::path dir = fresh_dir("layout_overlap");
  form::test::write_ros1_bag((dir / "drive.bag").string(), {topic}, "lz4", 4);
  const form::io::Trajectory est = run_cli(dir / "drive.bag", dir / "out");
  ASSERT_EQ(est.size(), gt.size());
  const double got = rte1(gt, est);
  const double reference = rte1(ground_truth(sim), in_process(sim));
  std::printf("[ overlapping messages ] smoothed RTE_1 %.4f m, exact scans in process %.4f m\n", got, reference);
  // Unlike the layouts above these are not the simulator's sweeps in another container but
  // other sweeps (longer, each starting later, 9.85 Hz) of the same walk, so the bound is
  // wider: measured 0.0236 against 0.0171 m (0.0319 against 0.0279 before the second scan's
  // velocity was estimated); with deskew off the walk is 0.056 m (below).
  EXPECT_LT(got, 1.5 * reference + 0.002);
  if (!HasFailure()) fs::remove_all(dir);
}

// The check can fail: the same Velodyne bag with deskew off (the error the reader's times must
// remove) is far outside the bound.
TEST(DriverLayouts, WithoutDeskewTheBoundFails) {
  const Case c{"velodyne_nodeskew", "vlp16", 900, true, 90.0, Layout::Velodyne, "ros1"};
  const form::sim::Simulator sim(drive(c));
  const form::io::Trajectory gt = ground_truth(sim);
  const double reference = rte1(gt, in_process(sim));
  const fs::path dir = fresh_dir("layout_nodeskew");
  const fs::path input = write_recording(c, sim, dir);
  std::ofstream(dir / "nodeskew.yaml") << "deskew: false\n";
  const double got = rte1(gt, run_cli(input, dir / "out", " -c " + (dir / "nodeskew.yaml").string()));
  std::printf("[ deskew off ] smoothed RTE_1 %.4f m, exact scans with deskew %.4f m\n", got, reference);
  EXPECT_GT(got, 2.0 * (1.25 * reference + 0.002));
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
