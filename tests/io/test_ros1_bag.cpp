// ROS 1 bag reader: synthetic bags (uncompressed, bz2, lz4 chunks; indexed or not) in
// each driver layout read back exactly; topic selection; truncated and corrupt files.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "form/error.hpp"
#include "form_io/bag_sources.hpp"
#include "form_io/pointcloud2.hpp"
#include "form_io/ros1_bag.hpp"
#include "io/bag_writers.hpp"

namespace form::test {
namespace {

TestTopic imu_topic(int n) {
  TestTopic t{"/imu/data", "sensor_msgs/Imu", {}};
  for (int k = 0; k < n; ++k) t.messages.push_back({1700000000000000000ull + 50000000ull * k, std::vector<std::uint8_t>(40, 7)});
  return t;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Reads every frame; returns how many.
int drain(io::ScanSource& source) {
  int n = 0;
  while (source.next()) ++n;
  return n;
}

struct Case {
  std::string compression;
  Layout layout;
  bool indexed;
};

class Ros1BagTest : public ::testing::TestWithParam<Case> {};

TEST_P(Ros1BagTest, ReadsBackExactly) {
  const Case c = GetParam();
  const std::string dir = temp_dir(std::string("ros1_") + ::testing::UnitTest::GetInstance()->current_test_info()->name() + std::to_string(static_cast<int>(c.layout)) + c.compression);
  const std::string path = dir + "/sweeps.bag";
  std::vector<Expected> expected;
  const int rows = 16, cols = 64;
  write_ros1_bag(path, {cloud_topic("/points", c.layout, rows, cols, 3, false, &expected), imu_topic(7)}, c.compression,
                 3, c.indexed);

  io::Ros1Bag bag(path);
  const auto topics = bag.topics();
  ASSERT_EQ(topics.size(), 2u);
  EXPECT_EQ(topics[0].name, "/imu/data");
  EXPECT_EQ(topics[0].count, 7u);
  EXPECT_EQ(topics[1].name, "/points");
  EXPECT_EQ(topics[1].type, "sensor_msgs/PointCloud2");
  EXPECT_EQ(topics[1].count, 3u);
  bag.select("/points");
  io::BagMessage m;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(bag.next(m));
    EXPECT_EQ(m.time_ns, 1700000000000000000ull + 250000000ull + 100000000ull * k + 120000000ull);
    const io::RawCloud raw = io::to_raw_cloud(io::decode_ros1_pointcloud2(m.data, m.size, m.origin), m.origin);
    EXPECT_TRUE(same_cloud(raw, expected[static_cast<std::size_t>(k)])) << "message " << k;
  }
  EXPECT_FALSE(bag.next(m));

  io::SourceOptions options;
  options.rows = rows;
  options.cols = cols;
  auto source = io::open_rosbag_source(path, options);
  EXPECT_EQ(source->size_hint(), std::optional<size_t>(3));
  EXPECT_NE(source->description().find("/points"), std::string::npos);
  for (int k = 0; k < 3; ++k) {
    const auto frame = source->next();
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->index, k);
    EXPECT_EQ(frame->scan.rows, rows);
    EXPECT_EQ(frame->scan.cols, cols);
    EXPECT_TRUE(same_frame(*frame, expected[static_cast<std::size_t>(k)], true)) << "frame " << k;
  }
  EXPECT_FALSE(source->next());
}

INSTANTIATE_TEST_SUITE_P(
    Chunks, Ros1BagTest,
    ::testing::Values(Case{"none", Layout::Ouster, true}, Case{"bz2", Layout::Ouster, true}, Case{"lz4", Layout::Ouster, true},
                      Case{"none", Layout::Velodyne, true}, Case{"lz4", Layout::Velodyne, true},
                      Case{"bz2", Layout::Hesai, true}, Case{"lz4", Layout::Hesai, true}, Case{"none", Layout::Xyz, true},
                      Case{"bz2", Layout::OusterColumnMajor, true},
                      Case{"lz4", Layout::Ouster, false}, Case{"bz2", Layout::Velodyne, false}));

TEST(Ros1Bag, MessagesComeInRecordTimeOrder) {
  const std::string path = temp_dir("ros1_order") + "/o.bag";
  TestTopic t = cloud_topic("/points", Layout::Xyz, 4, 8, 4, false);
  std::swap(t.messages[0], t.messages[2]);  // written 2,1,0,3; chunks of 1 so chunks overlap in time too
  write_ros1_bag(path, {t}, "lz4", 1);
  io::Ros1Bag bag(path);
  bag.select("/points");
  io::BagMessage m;
  std::uint64_t last = 0;
  int n = 0;
  while (bag.next(m)) {
    EXPECT_GT(m.time_ns, last);
    last = m.time_ns;
    ++n;
  }
  EXPECT_EQ(n, 4);
}

TEST(Ros1Bag, TopicSelection) {
  const std::string dir = temp_dir("ros1_topics");
  const std::string two = dir + "/two.bag";
  write_ros1_bag(two, {cloud_topic("/os/points", Layout::Ouster, 4, 8, 2, false),
                       cloud_topic("/velodyne_points", Layout::Velodyne, 4, 8, 3, false), imu_topic(2)},
                 "none");
  io::SourceOptions options;
  std::string err = error_of([&] { io::open_rosbag_source(two, options); });
  EXPECT_NE(err.find(two), std::string::npos) << err;
  EXPECT_NE(err.find("/os/points, /velodyne_points"), std::string::npos) << err;
  options.topic = "/velodyne_points";
  auto source = io::open_rosbag_source(two, options);
  EXPECT_EQ(drain(*source), 3);
  options.topic = "velodyne_points";  // leading '/' optional
  EXPECT_EQ(drain(*io::open_rosbag_source(two, options)), 3);
  options.topic = "/imu/data";
  err = error_of([&] { io::open_rosbag_source(two, options); });
  EXPECT_NE(err.find("is sensor_msgs/Imu, not sensor_msgs/PointCloud2"), std::string::npos) << err;
  options.topic = "/nope";
  err = error_of([&] { io::open_rosbag_source(two, options); });
  EXPECT_NE(err.find("no topic /nope"), std::string::npos) << err;

  const std::string imu_only = dir + "/imu.bag";
  write_ros1_bag(imu_only, {imu_topic(3)}, "bz2");
  err = error_of([&] { io::open_rosbag_source(imu_only, io::SourceOptions{}); });
  EXPECT_EQ(err, "no sensor_msgs/PointCloud2 topic in " + imu_only + " (topics: /imu/data [sensor_msgs/Imu])");
}

TEST(Ros1Bag, NotABag) {
  const std::string dir = temp_dir("ros1_notabag");
  write_bytes(dir + "/a.bag", {'#', 'R', 'O', 'S', 'B', 'A', 'G', ' ', 'V', '1', '.', '2', '\n', 0});
  EXPECT_NE(error_of([&] { io::Ros1Bag b(dir + "/a.bag"); }).find("unsupported ROS bag version"), std::string::npos);
  write_bytes(dir + "/b.bag", {'h', 'e', 'l', 'l', 'o'});
  EXPECT_NE(error_of([&] { io::Ros1Bag b(dir + "/b.bag"); }).find("not a ROS 1 bag"), std::string::npos);
  EXPECT_NE(error_of([&] { io::Ros1Bag b(dir + "/missing.bag"); }).find("cannot open"), std::string::npos);
}

TEST(Ros1Bag, BadChunkCompressionIsNamed) {
  const std::string path = temp_dir("ros1_badcomp") + "/c.bag";
  write_ros1_bag(path, {cloud_topic("/p", Layout::Xyz, 2, 4, 1, false)}, "none");
  std::vector<std::uint8_t> b = read_bytes(path);
  const std::string needle = "compression=none";
  auto it = std::search(b.begin(), b.end(), needle.begin(), needle.end());
  ASSERT_NE(it, b.end());
  std::copy_n("zzzz", 4, it + 12);
  write_bytes(path, b);
  const std::string err = error_of([&] { io::Ros1Bag bag(path); });
  EXPECT_NE(err.find(path), std::string::npos);
  EXPECT_NE(err.find("bad chunk compression 'zzzz'"), std::string::npos) << err;
}

// Every prefix of a bag is an error naming the file; every byte flip is an error or a
// clean read, never a crash.
void check_corruption(const std::string& compression) {
  const std::string path = temp_dir("ros1_corrupt_" + compression) + "/c.bag";
  write_ros1_bag(path, {cloud_topic("/p", Layout::Velodyne, 4, 8, 2, false), imu_topic(2)}, compression, 2);
  const std::vector<std::uint8_t> full = read_bytes(path);
  const std::string cut_path = path + ".cut";
  int errors = 0;
  const std::size_t step = full.size() / 200 + 1;
  for (std::size_t n = 0; n < full.size(); n += (n < 64 || (n > 4090 && n < 4200) ? 1 : step)) {
    write_bytes(cut_path, std::vector<std::uint8_t>(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n)));
    const std::string err = error_of([&] { drain(*io::open_rosbag_source(cut_path, io::SourceOptions{})); });
    EXPECT_NE(err.find(cut_path), std::string::npos) << "cut at " << n << ": '" << err << "'";
    errors += !err.empty();
  }
  EXPECT_GT(errors, 300);
  for (std::size_t i = 0; i < full.size(); i += step / 2 + 1) {
    std::vector<std::uint8_t> bad = full;
    bad[i] ^= 0x5A;
    write_bytes(cut_path, bad);
    const std::string err = error_of([&] { drain(*io::open_rosbag_source(cut_path, io::SourceOptions{})); });
    if (!err.empty()) {
      EXPECT_NE(err.find(cut_path), std::string::npos) << err;
    }
  }
}

TEST(Ros1Bag, TruncatedAndCorruptUncompressed) { check_corruption("none"); }
TEST(Ros1Bag, TruncatedAndCorruptBz2) { check_corruption("bz2"); }
TEST(Ros1Bag, TruncatedAndCorruptLz4) { check_corruption("lz4"); }

}  // namespace
}  // namespace form::test

namespace form::test {
namespace {

TEST(Ros1Bag, FolderOfSplitBagsReadsInTimeOrder) {
  const std::string dir = temp_dir("ros1_split");
  std::vector<Expected> expected;
  const TestTopic all = cloud_topic("/points", Layout::Ouster, 4, 8, 5, false, &expected);
  TestTopic first = all, second = all;
  first.messages.assign(all.messages.begin(), all.messages.begin() + 2);
  second.messages.assign(all.messages.begin() + 2, all.messages.end());
  // Names sort the later half first ("_10" < "_9"); the reader orders files by time.
  write_ros1_bag(dir + "/run_10.bag", {second}, "lz4");
  write_ros1_bag(dir + "/run_9.bag", {first}, "bz2");
  write_ros1_bag(dir + "/imu.bag", {imu_topic(4)}, "none");
  auto source = io::open_rosbag_source(dir, io::SourceOptions{});
  EXPECT_EQ(source->size_hint(), std::optional<size_t>(5));
  for (int k = 0; k < 5; ++k) {
    const auto frame = source->next();
    ASSERT_TRUE(frame);
    EXPECT_TRUE(same_frame(*frame, expected[static_cast<std::size_t>(k)], true)) << k;
  }
  EXPECT_FALSE(source->next());
  EXPECT_NE(error_of([&] { io::Ros1Bag b(dir); }).find("is a folder"), std::string::npos);
}

}  // namespace
}  // namespace form::test
