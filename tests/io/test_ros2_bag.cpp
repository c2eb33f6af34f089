// ROS 2 bags: sqlite3 .db3 + metadata.yaml (and an MCAP-storage bag folder), CDR
// PointCloud2 in each driver layout, per-message zstd, path forms, corrupt inputs.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>

#include <zstd.h>

#include "form/error.hpp"
#include "form_io/bag_sources.hpp"
#include "form_io/cdr.hpp"
#include "form_io/ros2_bag.hpp"
#include "io/bag_writers.hpp"

namespace form::test {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

int drain(io::ScanSource& s) {
  int n = 0;
  while (s.next()) ++n;
  return n;
}

class Ros2BagTest : public ::testing::TestWithParam<std::tuple<Layout, bool>> {};

TEST_P(Ros2BagTest, ReadsBackExactly) {
  const auto [layout, zstd] = GetParam();
  const std::string dir = temp_dir("ros2_" + std::to_string(static_cast<int>(layout)) + (zstd ? "z" : ""));
  std::vector<Expected> expected;
  TestTopic imu{"/imu/data", "sensor_msgs/msg/Imu", {{1700000000000000000ull, {0, 1, 0, 0, 9}}}};
  // Written out of time order: the reader must sort by timestamp.
  TestTopic clouds = cloud_topic("robot1/ouster/points", layout, 16, 64, 3, true, &expected);
  std::swap(clouds.messages[0], clouds.messages[1]);
  std::swap(expected[0], expected[1]);
  write_ros2_bag(dir, {clouds, imu}, zstd);

  io::Ros2Bag bag(dir);
  const auto topics = bag.topics();
  ASSERT_EQ(topics.size(), 2u);
  EXPECT_EQ(topics[1].name, "robot1/ouster/points");
  EXPECT_EQ(topics[1].type, "sensor_msgs/msg/PointCloud2");
  EXPECT_EQ(topics[1].count, 3u);
  bag.select("robot1/ouster/points");
  io::BagMessage m;
  const int order[3] = {1, 0, 2};
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(bag.next(m));
    EXPECT_EQ(m.time_ns, 1700000000000000000ull + 250000000ull + 100000000ull * k + 120000000ull);
    const io::RawCloud raw = io::to_raw_cloud(io::decode_cdr_pointcloud2(m.data, m.size, m.origin), m.origin);
    EXPECT_TRUE(same_cloud(raw, expected[static_cast<std::size_t>(order[k])])) << "message " << k;
  }
  EXPECT_FALSE(bag.next(m));

  io::SourceOptions options;
  options.rows = 16;
  options.cols = 64;
  for (const std::string& path : {dir, dir + "/metadata.yaml"}) {
    auto source = io::open_ros2_source(path, options);
    EXPECT_EQ(source->size_hint(), std::optional<size_t>(3));
    for (int k = 0; k < 3; ++k) {
      const auto frame = source->next();
      ASSERT_TRUE(frame);
      EXPECT_TRUE(same_frame(*frame, expected[static_cast<std::size_t>(order[k])], true));
    }
    EXPECT_FALSE(source->next());
  }
  if (!zstd) {  // a bare .db3 needs no metadata.yaml
    EXPECT_EQ(drain(*io::open_ros2_source(dir + "/bag_0.db3", options)), 3);
  }
}

INSTANTIATE_TEST_SUITE_P(Drivers, Ros2BagTest,
                         ::testing::Values(std::make_tuple(Layout::Ouster, false), std::make_tuple(Layout::Velodyne, false),
                                           std::make_tuple(Layout::Hesai, false), std::make_tuple(Layout::Xyz, false),
                                           std::make_tuple(Layout::Hesai, true)));

TEST(Ros2Bag, McapStorageFolder) {
  const std::string dir = temp_dir("ros2_mcap");
  std::vector<Expected> expected;
  write_mcap(dir + "/bag_0.mcap", {cloud_topic("/points", Layout::Ouster, 8, 16, 2, true, &expected)}, "zstd");
  std::ofstream(dir + "/metadata.yaml") << "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n"
                                        << "  relative_file_paths:\n    - bag_0.mcap\n";
  auto source = io::open_ros2_source(dir, io::SourceOptions{});
  const auto frame = source->next();
  ASSERT_TRUE(frame);
  EXPECT_TRUE(same_frame(*frame, expected[0], true));
  EXPECT_TRUE(source->next());
  EXPECT_FALSE(source->next());
}

TEST(Ros2Bag, TopicErrors) {
  const std::string dir = temp_dir("ros2_topics");
  write_ros2_bag(dir, {TestTopic{"/imu", "sensor_msgs/msg/Imu", {{1, {1}}}}});
  EXPECT_EQ(error_of([&] { io::open_ros2_source(dir, io::SourceOptions{}); }),
            "no sensor_msgs/PointCloud2 topic in " + dir + " (topics: /imu [sensor_msgs/msg/Imu])");
}

TEST(Ros2Bag, BadFoldersAndMetadata) {
  const std::string dir = temp_dir("ros2_bad");
  EXPECT_NE(error_of([&] { io::Ros2Bag b(dir); }).find("not a ROS 2 bag"), std::string::npos);
  EXPECT_NE(error_of([&] { io::Ros2Bag b(dir + "/nothing"); }).find("no such file"), std::string::npos);
  std::ofstream(dir + "/metadata.yaml") << "rosbag2_bagfile_information: [unclosed\n";
  std::string err = error_of([&] { io::Ros2Bag b(dir); });
  EXPECT_NE(err.find(dir + "/metadata.yaml: bad metadata.yaml"), std::string::npos) << err;
  std::ofstream(dir + "/metadata.yaml") << "something_else: 1\n";
  EXPECT_NE(error_of([&] { io::Ros2Bag b(dir); }).find("no rosbag2_bagfile_information"), std::string::npos);
  std::ofstream(dir + "/metadata.yaml") << "rosbag2_bagfile_information:\n  compression_mode: FILE\n"
                                        << "  compression_format: zstd\n  relative_file_paths: [bag_0.db3.zstd]\n";
  EXPECT_NE(error_of([&] { io::Ros2Bag b(dir); }).find("bag_0.db3.zstd: no such file"), std::string::npos);
  std::ofstream(dir + "/metadata.yaml") << "rosbag2_bagfile_information:\n  compression_mode: FILE\n"
                                        << "  compression_format: bz2\n  relative_file_paths: [bag_0.db3.bz2]\n";
  EXPECT_NE(error_of([&] { io::Ros2Bag b(dir); }).find("unsupported compression_format 'bz2'"), std::string::npos);
  std::ofstream(dir + "/metadata.yaml") << "rosbag2_bagfile_information:\n  relative_file_paths: [missing.db3]\n";
  EXPECT_NE(error_of([&] { io::Ros2Bag b(dir); }).find("missing.db3: no such file"), std::string::npos);
}

// compression_mode: file — the .db3 is one zstd stream; it is inflated to a temp file
// that disappears with the source. A cut stream is an error naming the .zstd file.
TEST(Ros2Bag, FileCompressedBag) {
  const std::string dir = temp_dir("ros2_filezstd");
  std::vector<Expected> expected;
  write_ros2_bag(dir, {cloud_topic("/points", Layout::Velodyne, 16, 64, 3, true, &expected)});
  const std::vector<std::uint8_t> db = read_bytes(dir + "/bag_0.db3");
  std::vector<std::uint8_t> packed(ZSTD_compressBound(db.size()));
  packed.resize(ZSTD_compress(packed.data(), packed.size(), db.data(), db.size(), 3));
  std::filesystem::remove(dir + "/bag_0.db3");
  write_bytes(dir + "/bag_0.db3.zstd", packed);
  std::ofstream(dir + "/metadata.yaml") << "rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n"
                                        << "  compression_format: zstd\n  compression_mode: FILE\n"
                                        << "  relative_file_paths:\n    - bag_0.db3.zstd\n";
  // A private temp folder, so concurrent runs cannot disturb the count.
  const std::string tmp = temp_dir("ros2_filezstd_tmp");
  const char* old_tmpdir = std::getenv("TMPDIR");
  const bool had_tmpdir = old_tmpdir != nullptr;
  const std::string saved = had_tmpdir ? old_tmpdir : "";
  setenv("TMPDIR", tmp.c_str(), 1);
  auto temp_files = [&] {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator(tmp)) n += e.path().filename().string().rfind("form-", 0) == 0;
    return n;
  };
  const int before = 0;
  EXPECT_EQ(temp_files(), 0);
  {
    io::SourceOptions options;
    options.rows = 16;
    options.cols = 64;
    auto source = io::open_ros2_source(dir, options);
    EXPECT_EQ(temp_files(), before + 1);
    for (int k = 0; k < 3; ++k) {
      const auto frame = source->next();
      ASSERT_TRUE(frame);
      EXPECT_TRUE(same_frame(*frame, expected[static_cast<std::size_t>(k)], true));
      EXPECT_NE(frame->origin.find("bag_0.db3.zstd message"), std::string::npos) << frame->origin;
    }
  }
  EXPECT_EQ(temp_files(), before);
  packed.resize(packed.size() / 2);
  write_bytes(dir + "/bag_0.db3.zstd", packed);
  EXPECT_NE(error_of([&] { io::Ros2Bag b(dir); }).find(dir + "/bag_0.db3.zstd: truncated zstd stream"), std::string::npos);
  EXPECT_EQ(temp_files(), before);
  if (had_tmpdir) setenv("TMPDIR", saved.c_str(), 1);
  else unsetenv("TMPDIR");
}

TEST(Ros2Bag, CorruptAndTruncatedDb3) {
  const std::string dir = temp_dir("ros2_corrupt");
  write_ros2_bag(dir, {cloud_topic("/p", Layout::Velodyne, 4, 8, 3, true)});
  const std::string db = dir + "/bag_0.db3";
  const std::vector<std::uint8_t> full = read_bytes(db);
  const std::string cut_dir = temp_dir("ros2_corrupt_cut");
  const std::string cut = cut_dir + "/bag_0.db3";
  for (std::size_t n = 0; n < full.size(); n += full.size() / 40) {
    write_bytes(cut, std::vector<std::uint8_t>(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n)));
    const std::string err = error_of([&] { drain(*io::open_ros2_source(cut, io::SourceOptions{})); });
    EXPECT_NE(err.find(cut), std::string::npos) << "cut at " << n << ": '" << err << "'";
  }
  for (std::size_t i = 0; i < full.size(); i += 97) {
    std::vector<std::uint8_t> bad = full;
    bad[i] ^= 0xFF;
    write_bytes(cut, bad);
    const std::string err = error_of([&] { drain(*io::open_ros2_source(cut, io::SourceOptions{})); });
    if (!err.empty()) {
      EXPECT_NE(err.find(cut), std::string::npos) << err;
    }
  }
  write_bytes(cut, std::vector<std::uint8_t>(5000, 'x'));
  EXPECT_NE(error_of([&] { io::Db3File f(cut); }).find("file is not a database"), std::string::npos);
}

}  // namespace
}  // namespace form::test

namespace form::test {
namespace {

TEST(BagSources, OpenSourceDetectsEveryBagFormat) {
  const std::string dir = temp_dir("bag_detect");
  const TestTopic ros1 = cloud_topic("/points", Layout::Ouster, 4, 8, 2, false);
  const TestTopic cdr = cloud_topic("/points", Layout::Ouster, 4, 8, 2, true);
  write_ros1_bag(dir + "/a.bag", {ros1}, "lz4");
  write_mcap(dir + "/b.mcap", {cdr}, "zstd");
  write_ros2_bag(dir + "/ros2", {cdr});
  for (const std::string& path : {dir + "/a.bag", dir + "/b.mcap", dir + "/ros2", dir + "/ros2/bag_0.db3"}) {
    auto source = io::open_source(path, io::SourceOptions{});
    EXPECT_EQ(drain(*source), 2) << path;
    EXPECT_NE(source->description().find("/points"), std::string::npos) << source->description();
  }
}

}  // namespace
}  // namespace form::test
