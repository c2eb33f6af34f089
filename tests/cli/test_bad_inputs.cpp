// `form run` on the bad-input catalog: missing or empty inputs, truncated and corrupt files of
// each format, bags without PointCloud2. Each must end with exit 1 and one clear
// `form: error:` line naming the file (never a crash), or with a documented recovery; outputs
// written before a mid-run error stay valid.
#include <signal.h>

#include <cstdio>

#include "cli/cli_fixture.hpp"
#include "io/bag_writers.hpp"

namespace {

using namespace form_cli_test;

// Exit 1 with a `form: error:` line that contains `name`.
void expect_clear_error(const CliResult& r, const std::string& name) {
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("form: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(name), std::string::npos) << "message does not name " << name << ": " << r.err;
}

void truncate_file(const fs::path& path, double keep) {
  std::string bytes = slurp(path);
  bytes.resize(static_cast<size_t>(static_cast<double>(bytes.size()) * keep));
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

void corrupt_middle(const fs::path& path) {
  std::string bytes = slurp(path);
  for (size_t i = bytes.size() / 3; i < bytes.size() / 3 + 64 && i < bytes.size(); ++i) bytes[i] = static_cast<char>(0xA5);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

TEST(BadInputs, MissingFile) {
  const fs::path out = fresh_dir("missing_out");
  const CliResult r = run_form("run /nonexistent/form/scans.bag -o " + out.string());
  expect_clear_error(r, "/nonexistent/form/scans.bag");
}

TEST(BadInputs, EmptyFolder) {
  const fs::path dir = fresh_dir("empty");
  const CliResult r = run_form("run " + dir.string() + " -o " + (dir / "out").string());
  expect_clear_error(r, dir.string());
}

TEST(BadInputs, TruncatedKittiScanMidRunKeepsEarlierPoses) {
  const fs::path dir = fresh_dir("kitti_trunc");
  write_kitti_sequence(dir, small_sequence());
  const fs::path bad = dir / "velodyne" / "000006.bin";
  truncate_file(bad, 0.5);
  std::string bytes = slurp(bad);
  bytes.resize(bytes.size() / 16 * 16 + 5);  // not whole records
  std::ofstream(bad, std::ios::binary | std::ios::trunc) << bytes;
  const CliResult r = run_form("run " + dir.string() + " -o " + (dir / "out").string());
  expect_clear_error(r, "000006.bin");
  expect_valid_trajectory(dir / "out" / "poses_causal.tum", 6);  // scans 0..5
  expect_valid_trajectory(dir / "out" / "poses_smoothed.tum", 6);
}

TEST(BadInputs, TruncatedPcdMidRunKeepsEarlierPoses) {
  const fs::path dir = fresh_dir("pcd_trunc");
  write_pcd_sequence(dir / "scans", small_sequence());
  truncate_file(dir / "scans" / "000004.pcd", 0.4);
  const CliResult r = run_form("run " + (dir / "scans").string() + " -o " + (dir / "out").string());
  expect_clear_error(r, "000004.pcd");
  expect_valid_trajectory(dir / "out" / "poses_causal.tum", 4);
}

// A recording whose last file was cut short (the recorder was killed): exit 1 naming the file,
// and every output holds all the scans before it, the smoothed trajectory and stats included.
TEST(BadInputs, TruncatedFinalFileKeepsCompleteOutputs) {
  const fs::path dir = fresh_dir("kitti_trunc_last");
  const int n = write_kitti_sequence(dir, small_sequence());
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.bin", n - 1);
  truncate_file(dir / "velodyne" / name, 0.5);
  std::string bytes = slurp(dir / "velodyne" / name);
  bytes.resize(bytes.size() / 16 * 16 + 7);
  std::ofstream(dir / "velodyne" / name, std::ios::binary | std::ios::trunc) << bytes;
  const CliResult r = run_form("run " + dir.string() + " --map -o " + (dir / "out").string());
  expect_clear_error(r, name);
  expect_valid_trajectory(dir / "out" / "poses_causal.tum", n - 1);
  expect_valid_trajectory(dir / "out" / "poses_smoothed.tum", n - 1);
  EXPECT_EQ(count_lines(dir / "out" / "stats.csv"), n);  // header + one line per scan
  EXPECT_TRUE(fs::exists(dir / "out" / "map.ply"));
}

// Ctrl-C (SIGINT) stops after the current scan: exit status 130, the outputs hold the scans
// done so far and are valid.
TEST(BadInputs, InterruptedRunExits130WithValidOutputs) {
  const fs::path dir = fresh_dir("sigint");
  const int n = write_kitti_sequence(dir / "seq", small_sequence(8.0));
  const fs::path out = dir / "out";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen((dir / "stdout.txt").c_str(), "w", stdout);
    std::freopen((dir / "stderr.txt").c_str(), "w", stderr);
    ::execl(FORM_CLI_PATH, FORM_CLI_PATH, "run", (dir / "seq").c_str(), "-o", out.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  // Wait until a few scans are written, then interrupt.
  int status = 0;
  bool exited = false;
  for (int waited_ms = 0; waited_ms < 120000; waited_ms += 2) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    if (fs::exists(out / "poses_causal.tum") && count_lines(out / "poses_causal.tum") >= 3) break;
    ::usleep(2000);
  }
  ASSERT_FALSE(exited) << "form ended before it could be interrupted: " << slurp(dir / "stderr.txt");
  ::kill(pid, SIGINT);
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(dir / "stderr.txt");
  EXPECT_NE(slurp(dir / "stdout.txt").find("interrupted"), std::string::npos) << slurp(dir / "stdout.txt");
  const int done = count_lines(out / "poses_causal.tum");
  EXPECT_GE(done, 3);
  EXPECT_LT(done, n);
  expect_valid_trajectory(out / "poses_causal.tum", done);
  expect_valid_trajectory(out / "poses_smoothed.tum", done);
}

TEST(BadInputs, CorruptPcdHeader) {
  const fs::path dir = fresh_dir("pcd_header");
  std::ofstream(dir / "000000.pcd") << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                                       "POINTS 3\nDATA ascii\n1 2 3\n";
  expect_clear_error(run_form("run " + dir.string() + " -o " + (dir / "out").string()), "000000.pcd");
}

TEST(BadInputs, TruncatedPly) {
  const fs::path dir = fresh_dir("ply_trunc");
  std::ofstream(dir / "000000.ply") << "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\n"
                                       "property float y\nproperty float z\nend_header\n"
                                    << std::string(100, '\0');
  expect_clear_error(run_form("run " + dir.string() + " -o " + (dir / "out").string()), "000000.ply");
}

// Bag formats: truncated and corrupted copies of small valid bags.
struct BagCase {
  std::string name;
  std::function<void(const fs::path&)> write;  // writes the bag at the path
  std::string file;                            // what to pass to `form run`
};

std::vector<BagCase> bag_cases() {
  using form::test::Layout;
  const auto ros1 = form::test::cloud_topic("/points", Layout::Velodyne, 16, 64, 6, false);
  const auto cdr = form::test::cloud_topic("/points", Layout::Ouster, 16, 64, 6, true);
  return {
      {"ros1_lz4", [ros1](const fs::path& p) { form::test::write_ros1_bag(p.string(), {ros1}, "lz4", 2); }, "a.bag"},
      {"ros1_none", [ros1](const fs::path& p) { form::test::write_ros1_bag(p.string(), {ros1}, "none", 2); }, "a.bag"},
      {"mcap_zstd", [cdr](const fs::path& p) { form::test::write_mcap(p.string(), {cdr}, "zstd", "cdr", 2); }, "a.mcap"},
      {"mcap_none", [cdr](const fs::path& p) { form::test::write_mcap(p.string(), {cdr}, "", "cdr", 2); }, "a.mcap"},
      {"ros2_db3",
       [cdr](const fs::path& p) {
         form::test::write_ros2_bag((p.parent_path() / "bag").string(), {cdr});
         fs::copy_file(p.parent_path() / "bag" / "bag_0.db3", p);
       },
       "a.db3"},
  };
}

// A truncated or corrupt bag ends with a clear error naming it, or, when the reader can recover
// (unindexed bags are rescanned), with exit 0; never a crash, and the outputs stay valid.
TEST(BadInputs, TruncatedAndCorruptBags) {
  for (const BagCase& c : bag_cases()) {
    for (const std::string damage : {"truncated", "corrupt"}) {
      SCOPED_TRACE(c.name + " " + damage);
      const fs::path dir = fresh_dir("bag_" + c.name + "_" + damage);
      const fs::path bag = dir / c.file;
      c.write(bag);
      damage == "truncated" ? truncate_file(bag, 0.6) : corrupt_middle(bag);
      const CliResult r = run_form("run " + bag.string() + " -o " + (dir / "out").string());
      ASSERT_TRUE(r.code == 0 || r.code == 1) << "exit " << r.code << ": " << r.err;
      if (r.code == 1) {
        EXPECT_NE(r.err.find("form: error: "), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(c.file), std::string::npos) << r.err;
      }
      if (fs::exists(dir / "out" / "poses_causal.tum")) expect_valid_trajectory(dir / "out" / "poses_causal.tum", -1);
    }
  }
}

TEST(BadInputs, BagWithoutPointCloud2) {
  const fs::path dir = fresh_dir("no_cloud");
  const form::test::TestTopic imu{"/imu", "sensor_msgs/Imu", {{1700000000000000000ull, std::vector<std::uint8_t>(40, 1)}}};
  form::test::write_ros1_bag((dir / "imu.bag").string(), {imu}, "none", 1);
  const CliResult r = run_form("run " + (dir / "imu.bag").string() + " -o " + (dir / "out").string());
  expect_clear_error(r, "imu.bag");
  EXPECT_NE(r.err.find("PointCloud2"), std::string::npos) << r.err;
  form::test::write_mcap((dir / "imu.mcap").string(), {imu}, "", "cdr", 1);
  const CliResult m = run_form("run " + (dir / "imu.mcap").string() + " -o " + (dir / "out2").string());
  expect_clear_error(m, "imu.mcap");
}

TEST(BadInputs, CorruptConfigAndGroundTruth) {
  const fs::path dir = fresh_dir("bad_yaml");
  write_kitti_sequence(dir / "seq", small_sequence(0.5));
  std::ofstream(dir / "bad.yaml") << "max_dist_matching: [1, 2\n";
  expect_clear_error(run_form("run " + (dir / "seq").string() + " -c " + (dir / "bad.yaml").string() + " -o " +
                              (dir / "out").string()),
                     "bad.yaml");
  std::ofstream(dir / "gt.tum") << "0.0 0 0 0 0 0 0 1\n0.1 1 2 three 0 0 0 1\n";
  const CliResult r = run_form("run " + (dir / "seq").string() + " --ground-truth " + (dir / "gt.tum").string() +
                               " -o " + (dir / "out").string());
  expect_clear_error(r, "gt.tum");
  expect_valid_trajectory(dir / "out" / "poses_causal.tum", 5);  // the run itself completed
}

TEST(BadInputs, TruncatedVelodyneCaptureAndCorruptOusterJson) {
  const fs::path data = fs::path(FORM_SHARED_DIR) / "data" / "pcap";
  if (!fs::exists(data / "velodyne" / "vlp16_50frames.pcap")) GTEST_SKIP() << "no " << data;
  const fs::path dir = fresh_dir("pcaps");
  fs::copy_file(data / "velodyne" / "vlp16_50frames.pcap", dir / "cut.pcap");
  truncate_file(dir / "cut.pcap", 0.3);
  const CliResult v = run_form("run " + (dir / "cut.pcap").string() + " -n 6 -o " + (dir / "out_v").string());
  ASSERT_TRUE(v.code == 0 || v.code == 1) << v.err;
  if (v.code == 1) expect_clear_error(v, "cut.pcap");
  expect_valid_trajectory(dir / "out_v" / "poses_causal.tum", -1);

  const fs::path ouster = data / "ouster" / "OS-0-32-U1_v2.2.0_1024x10.pcap";
  if (!fs::exists(ouster)) return;
  fs::copy_file(ouster, dir / "os.pcap");
  std::string json = slurp(fs::path(ouster).replace_extension(".json"));
  json.resize(json.size() / 2);
  std::ofstream(dir / "os.json") << json;
  expect_clear_error(run_form("run " + (dir / "os.pcap").string() + " --metadata " + (dir / "os.json").string() +
                              " -o " + (dir / "out_o").string()),
                     "os.json");
}

}  // namespace
