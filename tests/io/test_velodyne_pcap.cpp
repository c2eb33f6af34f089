// Velodyne pcaps: the real VLP-16 and HDL-32E captures decode into full rotations with
// plausible ranges; corrupt and truncated captures fail with the file name.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "form/error.hpp"
#include "form_io/scan_source.hpp"
#include "form_io/velodyne_model.hpp"
#include "io_test_utils.hpp"

namespace {

const std::string kDir = std::string(FORM_SHARED_DIR) + "/data/pcap/velodyne";

form::io::SourceOptions as_velodyne() {
  form::io::SourceOptions o;
  o.format = "velodyne";
  return o;
}

struct Stats {
  int frames = 0;
  int rows = 0, cols = 0;
  int min_points = 1 << 30, max_points = 0;
  double min_range = 1e9, max_range = 0;
  double max_time = 0;
  std::vector<double> stamps;
};

Stats read_all(const std::string& path, const form::io::SourceOptions& options = {}) {
  auto source = form::io::open_source(path, options);
  std::cout << source->description() << "\n";
  Stats s;
  while (auto f = source->next()) {
    ++s.frames;
    s.rows = f->scan.rows;
    s.cols = f->scan.cols;
    const int n = form::count_valid(f->scan);
    s.min_points = std::min(s.min_points, n);
    s.max_points = std::max(s.max_points, n);
    for (int i = 0; i < f->scan.size(); ++i) {
      if (!f->scan.valid[static_cast<size_t>(i)]) continue;
      const double r = f->scan.points[static_cast<size_t>(i)].norm();
      s.min_range = std::min(s.min_range, r);
      s.max_range = std::max(s.max_range, r);
      s.max_time = std::max(s.max_time, static_cast<double>(f->scan.times[static_cast<size_t>(i)]));
    }
    s.stamps.push_back(f->stamp);
  }
  std::cout << "frames " << s.frames << " grid " << s.rows << "x" << s.cols << " points/rotation " << s.min_points
            << ".." << s.max_points << " range " << s.min_range << ".." << s.max_range << " max t " << s.max_time << "\n";
  return s;
}

TEST(VelodynePcap, Vlp16Rotations) {
  const std::string path = kDir + "/vlp16_50frames.pcap";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no fixture " << path;
  EXPECT_EQ(form::io::detect_format(path), "velodyne");
  const Stats s = read_all(path);
  EXPECT_GE(s.frames, 50);
  EXPECT_LE(s.frames, 52);
  EXPECT_EQ(s.rows, 16);
  EXPECT_EQ(s.cols, 905);  // one column per firing: ~0.398 degree steps at 20 Hz
  EXPECT_GT(s.min_points, 8000);
  EXPECT_LE(s.max_points, 16 * 1024);
  EXPECT_GT(s.min_range, 0.3);
  EXPECT_LT(s.max_range, 120.0);
  EXPECT_NEAR(s.max_time, 0.05, 0.005);  // 20 Hz
  for (size_t i = 1; i < s.stamps.size(); ++i) EXPECT_NEAR(s.stamps[i] - s.stamps[i - 1], 0.05, 0.003);
}

TEST(VelodynePcap, Hdl32eRotations) {
  const std::string path = kDir + "/hdl32e_first100packets.pcap";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no fixture " << path;
  const Stats s = read_all(path);
  EXPECT_GE(s.frames, 17);
  EXPECT_LE(s.frames, 19);
  EXPECT_EQ(s.rows, 32);
  EXPECT_GT(s.min_points, 20000);
  EXPECT_GT(s.min_range, 0.3);
  EXPECT_LT(s.max_range, 120.0);
}

TEST(VelodynePcap, ModelFromTiming) {
  // Some VLP-16 firmware reports the HDL-32E byte; the 1327 us packet spacing tells.
  EXPECT_EQ(form::io::detect_velodyne_model(0x21, 1327.0, false, false, "x"), form::io::VelodyneModel::Vlp16);
  EXPECT_EQ(form::io::detect_velodyne_model(0x21, 553.0, false, false, "x"), form::io::VelodyneModel::Hdl32e);
  EXPECT_EQ(form::io::detect_velodyne_model(0x28, 663.5, false, false, "x"), form::io::VelodyneModel::Vlp32c);
  EXPECT_EQ(form::io::detect_velodyne_model(0x22, 663.5, true, false, "x"), form::io::VelodyneModel::Vlp16);
  EXPECT_EQ(form::io::detect_velodyne_model(0x00, 0.0, false, true, "x"), form::io::VelodyneModel::Hdl64e);
  EXPECT_THROW(form::io::detect_velodyne_model(0x77, 10.0, false, false, "x"), form::Error);
  // VLP-16 rows follow elevation, not laser id: laser 1 (+1 deg) is above laser 0 (-15 deg).
  const auto beams = form::io::velodyne_beams(form::io::VelodyneModel::Vlp16);
  EXPECT_EQ(beams.row[15], 0);
  EXPECT_EQ(beams.row[0], 15);
  EXPECT_EQ(beams.row[1], 7);
}

TEST(VelodynePcap, TruncatedAndCorruptCapturesNameTheFile) {
  const std::string path = kDir + "/vlp16_50frames.pcap";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no fixture " << path;
  const form_test::TempDir dir("velodyne");
  const std::vector<std::uint8_t> bytes = form_test::read_bytes(path);
  // Cut in the middle of a packet.
  const std::string cut = dir.path + "/cut.pcap";
  form_test::write_bytes(cut, std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 300000));
  form_test::expect_error_naming(cut, [&] { read_all(cut); });
  // Header only.
  const std::string header = dir.path + "/header.pcap";
  form_test::write_bytes(header, std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 24));
  form_test::expect_error_naming(header, [&] { read_all(header, as_velodyne()); });
  // Not a capture at all.
  const std::string junk = dir.path + "/junk.pcap";
  form_test::write_bytes(junk, std::vector<std::uint8_t>(1000, 0x5a));
  form_test::expect_error_naming(junk, [&] { read_all(junk, as_velodyne()); });
  // A data packet whose block flags are overwritten.
  std::vector<std::uint8_t> bad = bytes;
  for (size_t i = 200000; i + 1 < bad.size() && i < 200000 + 2000; ++i) bad[i] = 0x11;
  const std::string flags = dir.path + "/flags.pcap";
  form_test::write_bytes(flags, bad);
  form_test::expect_error_naming(flags, [&] { read_all(flags); });
}

}  // namespace
