// MCAP reader: chunks uncompressed / lz4 / zstd, cdr and ros1 message encodings, with and
// without message indexes and summary; topic selection; truncated and corrupt files.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "form/error.hpp"
#include "form_io/bag_sources.hpp"
#include "form_io/cdr.hpp"
#include "form_io/mcap_reader.hpp"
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

TEST(Mcap, Crc32MatchesTheStandardCheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(io::crc32(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()), 0xCBF43926u);
}

struct Case {
  std::string compression;
  std::string encoding;
  Layout layout;
  bool indexed;
};

class McapTest : public ::testing::TestWithParam<Case> {};

TEST_P(McapTest, ReadsBackExactly) {
  const Case c = GetParam();
  const std::string path = temp_dir("mcap_" + c.compression + c.encoding + std::to_string(static_cast<int>(c.layout)) +
                                    (c.indexed ? "i" : "u")) +
                           "/sweeps.mcap";
  const bool cdr = c.encoding == "cdr";
  std::vector<Expected> expected;
  TestTopic other{"/imu", cdr ? "sensor_msgs/msg/Imu" : "sensor_msgs/Imu", {{1700000000100000000ull, {1, 2, 3}}}};
  write_mcap(path, {cloud_topic("/lidar/points", c.layout, 16, 64, 3, cdr, &expected), other}, c.compression, c.encoding,
             2, c.indexed);

  io::McapReader reader(path);
  const auto topics = reader.topics();
  ASSERT_EQ(topics.size(), 2u);
  EXPECT_EQ(topics[0].name, "/imu");
  EXPECT_EQ(topics[1].name, "/lidar/points");
  EXPECT_EQ(topics[1].count, 3u);
  reader.select("/lidar/points");
  io::BagMessage m;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(reader.next(m));
    EXPECT_EQ(m.time_ns, 1700000000000000000ull + 250000000ull + 100000000ull * k + 120000000ull);
    const io::PointCloud2 cloud = cdr ? io::decode_cdr_pointcloud2(m.data, m.size, m.origin)
                                      : io::decode_ros1_pointcloud2(m.data, m.size, m.origin);
    EXPECT_TRUE(same_cloud(io::to_raw_cloud(cloud, m.origin), expected[static_cast<std::size_t>(k)]));
  }
  EXPECT_FALSE(reader.next(m));

  io::SourceOptions options;
  options.rows = 16;
  options.cols = 64;
  auto source = io::open_mcap_source(path, options);
  for (int k = 0; k < 3; ++k) {
    const auto frame = source->next();
    ASSERT_TRUE(frame);
    EXPECT_TRUE(same_frame(*frame, expected[static_cast<std::size_t>(k)], true));
  }
  EXPECT_FALSE(source->next());
}

INSTANTIATE_TEST_SUITE_P(Chunks, McapTest,
                         ::testing::Values(Case{"", "cdr", Layout::Ouster, true}, Case{"lz4", "cdr", Layout::Ouster, true},
                                           Case{"zstd", "cdr", Layout::Ouster, true},
                                           Case{"zstd", "cdr", Layout::Velodyne, true},
                                           Case{"lz4", "cdr", Layout::Hesai, true}, Case{"", "ros1", Layout::Hesai, true},
                                           Case{"lz4", "ros1", Layout::Velodyne, true},
                                           Case{"zstd", "cdr", Layout::Xyz, false},
                                           Case{"lz4", "cdr", Layout::OusterColumnMajor, true},
                                           Case{"lz4", "cdr", Layout::Ouster, false}));

TEST(Mcap, TopicSelectionAndErrors) {
  const std::string dir = temp_dir("mcap_topics");
  const std::string path = dir + "/two.mcap";
  write_mcap(path, {cloud_topic("a/points", Layout::Xyz, 4, 8, 2, true), cloud_topic("b/points", Layout::Xyz, 4, 8, 1, true)},
             "zstd");
  std::string err = error_of([&] { io::open_mcap_source(path, io::SourceOptions{}); });
  EXPECT_NE(err.find("several PointCloud2 topics (a/points, b/points)"), std::string::npos) << err;
  io::SourceOptions o;
  o.topic = "/b/points";  // ROS 2 topics may lack the leading '/'
  EXPECT_EQ(drain(*io::open_mcap_source(path, o)), 1);

  // A declared but empty PointCloud2 topic does not make the choice ambiguous.
  const std::string one_used = dir + "/one_used.mcap";
  write_mcap(one_used, {cloud_topic("a/points", Layout::Xyz, 4, 8, 2, true), cloud_topic("b/points", Layout::Xyz, 4, 8, 0, true)},
             "lz4");
  EXPECT_EQ(drain(*io::open_mcap_source(one_used, io::SourceOptions{})), 2);

  const std::string none = dir + "/none.mcap";
  write_mcap(none, {TestTopic{"/imu", "sensor_msgs/msg/Imu", {{5, {1}}}}}, "");
  err = error_of([&] { io::open_mcap_source(none, io::SourceOptions{}); });
  EXPECT_EQ(err, "no sensor_msgs/PointCloud2 topic in " + none + " (topics: /imu [sensor_msgs/msg/Imu])");

  write_bytes(dir + "/bad.mcap", {0x89, 'M', 'C', 'A', 'P', '1', '\r', '\n'});
  EXPECT_NE(error_of([&] { io::McapReader r(dir + "/bad.mcap"); }).find("unsupported MCAP major version"), std::string::npos);
  write_bytes(dir + "/junk.mcap", {'j', 'u', 'n', 'k', 'j', 'u', 'n', 'k', 0});
  EXPECT_NE(error_of([&] { io::McapReader r(dir + "/junk.mcap"); }).find("not an MCAP file"), std::string::npos);
}

TEST(Mcap, BadChunkCompressionAndCrcAreNamed) {
  const std::string dir = temp_dir("mcap_badchunk");
  const std::string path = dir + "/c.mcap";
  write_mcap(path, {cloud_topic("/p", Layout::Xyz, 2, 4, 1, true)}, "zstd");
  std::vector<std::uint8_t> b = read_bytes(path);
  const std::string z = "zstd";
  auto it = std::search(b.begin(), b.end(), z.begin(), z.end());
  ASSERT_NE(it, b.end());
  std::vector<std::uint8_t> renamed = b;
  std::copy_n("brot", 4, renamed.begin() + (it - b.begin()));
  write_bytes(path, renamed);
  std::string err = error_of([&] { io::McapReader r(path); });
  EXPECT_NE(err.find(path), std::string::npos);
  EXPECT_NE(err.find("bad chunk compression 'brot'"), std::string::npos) << err;

  // Uncompressed chunk: a flipped point byte is caught by the chunk CRC.
  write_mcap(path, {cloud_topic("/p", Layout::Xyz, 2, 4, 1, true)}, "");
  b = read_bytes(path);
  b[b.size() / 2] ^= 0x01;
  write_bytes(path, b);
  err = error_of([&] { drain(*io::open_mcap_source(path, io::SourceOptions{})); });
  EXPECT_NE(err.find("CRC mismatch"), std::string::npos) << err;
}

void check_corruption(const std::string& compression, bool indexed) {
  const std::string path = temp_dir("mcap_corrupt_" + compression + (indexed ? "i" : "u")) + "/c.mcap";
  write_mcap(path, {cloud_topic("/p", Layout::Velodyne, 4, 8, 3, true)}, compression, "cdr", 2, indexed);
  const std::vector<std::uint8_t> full = read_bytes(path);
  const std::string cut = path + ".cut";
  const std::size_t step = full.size() / 200 + 1;
  for (std::size_t n = 0; n < full.size(); n += (n < 64 || n + 64 > full.size() ? 1 : step)) {
    write_bytes(cut, std::vector<std::uint8_t>(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n)));
    const std::string err = error_of([&] { drain(*io::open_mcap_source(cut, io::SourceOptions{})); });
    EXPECT_NE(err.find(cut), std::string::npos) << "cut at " << n << ": '" << err << "'";
  }
  for (std::size_t i = 0; i < full.size(); i += step / 2 + 1) {
    std::vector<std::uint8_t> bad = full;
    bad[i] ^= 0xA5;
    write_bytes(cut, bad);
    const std::string err = error_of([&] { drain(*io::open_mcap_source(cut, io::SourceOptions{})); });
    if (!err.empty()) {
      EXPECT_NE(err.find(cut), std::string::npos) << err;
    }
  }
}

TEST(Mcap, TruncatedAndCorruptUncompressed) { check_corruption("", true); }
TEST(Mcap, TruncatedAndCorruptLz4) { check_corruption("lz4", true); }
TEST(Mcap, TruncatedAndCorruptZstdUnindexed) { check_corruption("zstd", false); }

}  // namespace
}  // namespace form::test
