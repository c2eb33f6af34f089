// Ouster pcaps: every packet profile of the real captures decodes to rows x 1024 with plausible
// ranges; metadata problems and cut captures fail with the file name.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "form/error.hpp"
#include "form_io/ouster_metadata.hpp"
#include "form_io/ouster_pcap.hpp"
#include "form_io/scan_source.hpp"
#include "io_test_utils.hpp"

namespace {

const std::string kDir = std::string(FORM_SHARED_DIR) + "/data/pcap/ouster/";

struct Capture {
  const char* pcap;
  const char* json;
  int rows;
  int frames;
  const char* profile;
  double max_range;
};

const Capture kCaptures[] = {
    {"OS-1-64_1024x10_fw20.pcap", "OS-1-64_sensor_config_reduced.json", 64, 1, "LEGACY", 250},
    {"OS-1-32-G_v2.1.1_1024x10.pcap", "OS-1-32-G_v2.1.1_1024x10.json", 32, 1, "LEGACY", 250},
    {"OS-2-128-U1_v2.3.0_1024x10.pcap", "OS-2-128-U1_v2.3.0_1024x10.json", 128, 1, "RNG19_RFL8_SIG16_NIR16", 400},
    {"OS-0-32-U1_v2.2.0_1024x10.pcap", "OS-0-32-U1_v2.2.0_1024x10.json", 32, 1, "RNG19_RFL8_SIG16_NIR16_DUAL", 150},
    {"OS-0-128-U1_v2.3.0_1024x10.pcap", "OS-0-128-U1_v2.3.0_1024x10.json", 128, 1, "RNG15_RFL8_NIR8", 150},
    {"OS-1-128_v2.3.0_1024x10_lb_n3.pcap", "OS-1-128_v2.3.0_1024x10.json", 128, 3, "RNG15_RFL8_NIR8", 270},
};

std::vector<form::io::Frame> read_frames(const std::string& pcap, const std::string& json, bool last = false) {
  form::io::SourceOptions o;
  o.format = "ouster";
  o.metadata = json;
  o.last_return = last;
  auto source = form::io::open_source(pcap, o);
  std::vector<form::io::Frame> frames;
  while (auto f = source->next()) frames.push_back(std::move(*f));
  return frames;
}

TEST(OusterPcap, EveryProfileDecodes) {
  for (const Capture& c : kCaptures) {
    const std::string pcap = kDir + c.pcap;
    if (!std::filesystem::exists(pcap)) GTEST_SKIP() << "no fixture " << pcap;
    SCOPED_TRACE(c.pcap);
    EXPECT_EQ(form::io::detect_format(pcap), "ouster");
    EXPECT_EQ(form::io::read_ouster_metadata(kDir + c.json).profile_name, c.profile);
    const auto frames = read_frames(pcap, kDir + c.json);
    ASSERT_EQ(static_cast<int>(frames.size()), c.frames);
    for (const auto& f : frames) {
      EXPECT_EQ(f.scan.rows, c.rows);
      EXPECT_EQ(f.scan.cols, 1024);
      const int valid = form::count_valid(f.scan);
      EXPECT_GT(valid, f.scan.size() / 5);
      double max_t = 0;
      std::vector<float> ranges;
      for (int i = 0; i < f.scan.size(); ++i) {
        if (!f.scan.valid[static_cast<size_t>(i)]) continue;
        ranges.push_back(f.scan.points[static_cast<size_t>(i)].norm());
        max_t = std::max(max_t, static_cast<double>(f.scan.times[static_cast<size_t>(i)]));
      }
      std::sort(ranges.begin(), ranges.end());
      EXPECT_GT(ranges.front(), 0.1);
      EXPECT_GT(ranges[ranges.size() / 2], 1.0);  // median: rooms and streets
      EXPECT_LT(ranges[ranges.size() / 2], 30.0);
      EXPECT_LT(ranges[ranges.size() * 99 / 100], 100.0);
      EXPECT_LT(ranges.back(), c.max_range);
      EXPECT_GT(max_t, 0.09);  // 10 Hz sweep
      EXPECT_LT(max_t, 0.1);
      std::cout << c.pcap << " frame " << f.index << ": " << valid << " valid of " << f.scan.size() << "\n";
    }
    for (size_t i = 1; i < frames.size(); ++i) EXPECT_NEAR(frames[i].stamp - frames[i - 1].stamp, 0.1, 0.002);
  }
}

TEST(OusterPcap, DestaggeredColumnsFaceOneAzimuth) {
  const std::string pcap = kDir + "OS-2-128-U1_v2.3.0_1024x10.pcap";
  if (!std::filesystem::exists(pcap)) GTEST_SKIP() << "no fixture " << pcap;
  const auto frames = read_frames(pcap, kDir + "OS-2-128-U1_v2.3.0_1024x10.json");
  const form::Scan& s = frames.at(0).scan;
  // All beams of a column agree on the azimuth within a column or two; column 512 faces about +x
  // (forward) in the sensor frame, offset by the mean pixel shift (6 columns on this unit).
  const double column = 2.0 * 3.14159265358979 / 1024;
  for (int c : {256, 512, 768}) {
    const double want = (512 - c + 6) * column;
    for (int r = 0; r < s.rows; r += 8) {
      if (!s.is_valid(r, c)) continue;
      const auto& p = s.at(r, c);
      if (p.head<2>().norm() < 3.0) continue;  // the beam origin offset skews very close points
      const double az = std::atan2(p.y(), p.x());
      EXPECT_NEAR(std::remainder(az - want, 2 * 3.14159265358979), 0.0, 1.5 * column) << r << "," << c;
    }
  }
}

TEST(OusterPcap, DualReturnLastPicksTheFartherEcho) {
  const std::string pcap = kDir + "OS-0-32-U1_v2.2.0_1024x10.pcap";
  if (!std::filesystem::exists(pcap)) GTEST_SKIP() << "no fixture " << pcap;
  const std::string json = kDir + "OS-0-32-U1_v2.2.0_1024x10.json";
  const form::Scan strongest = read_frames(pcap, json).at(0).scan;
  const form::Scan last = read_frames(pcap, json, true).at(0).scan;
  int farther = 0;
  for (int i = 0; i < strongest.size(); ++i) {
    if (!strongest.valid[static_cast<size_t>(i)] || !last.valid[static_cast<size_t>(i)]) continue;
    const float a = strongest.points[static_cast<size_t>(i)].norm(), b = last.points[static_cast<size_t>(i)].norm();
    EXPECT_GE(b, a - 1e-3f);
    farther += b > a + 1e-3f ? 1 : 0;
  }
  EXPECT_GE(form::count_valid(last), form::count_valid(strongest));
  std::cout << "dual: " << farther << " cells take a farther second return\n";
}

TEST(OusterPcap, MetadataFoundBesideTheCapture) {
  const std::string pcap = kDir + "OS-1-128_v2.3.0_1024x10_lb_n3.pcap";
  if (!std::filesystem::exists(pcap)) GTEST_SKIP() << "no fixture " << pcap;
  EXPECT_EQ(form::io::find_ouster_metadata(pcap), kDir + "OS-1-128_v2.3.0_1024x10.json");
  EXPECT_EQ(form::io::find_ouster_metadata(kDir + "OS-1-64_1024x10_fw20.pcap"), kDir + "OS-1-64_sensor_config_reduced.json");
  auto source = form::io::open_source(pcap, {});
  EXPECT_NE(source->description().find("OS-1-128"), std::string::npos);
  // The reference poses beside the capture, one per frame.
  const auto gt = source->ground_truth();
  ASSERT_TRUE(gt);
  ASSERT_EQ(gt->size(), 3u);
  const auto first = source->next();
  ASSERT_TRUE(first);
  EXPECT_DOUBLE_EQ((*gt)[0].first, first->stamp);
  EXPECT_NEAR((*gt)[2].first - (*gt)[0].first, 0.2, 1e-6);
  EXPECT_GT(((*gt)[2].second.translation() - (*gt)[0].second.translation()).norm(), 0.01);  // it moves
}

TEST(OusterPcap, BadInputsNameTheFile) {
  const std::string pcap = kDir + "OS-2-128-U1_v2.3.0_1024x10.pcap";
  if (!std::filesystem::exists(pcap)) GTEST_SKIP() << "no fixture " << pcap;
  const form_test::TempDir dir("ouster");
  // Metadata of another sensor: the packet size does not match.
  form_test::expect_error_naming(pcap, [&] { read_frames(pcap, kDir + "OS-1-32-G_v2.1.1_1024x10.json"); });
  // Broken JSON, JSON without beam tables, unknown profile.
  const std::string broken = dir.path + "/broken.json";
  form_test::write_text(broken, "{\"beam_altitude_angles\": [1, 2,");
  form_test::expect_error_naming(broken, [&] { read_frames(pcap, broken); });
  const std::string empty = dir.path + "/empty.json";
  form_test::write_text(empty, "{\"lidar_mode\": \"1024x10\"}");
  form_test::expect_error_naming(empty, [&] { read_frames(pcap, empty); });
  const std::string profile = dir.path + "/profile.json";
  form_test::write_text(profile, "{\"beam_altitude_angles\": [1], \"beam_azimuth_angles\": [0], \"lidar_mode\": \"1024x10\","
                                 " \"udp_profile_lidar\": \"FUSA_RNG15_RFL8_NIR8_DUAL\"}");
  form_test::expect_error_naming(profile, [&] { read_frames(pcap, profile); });
  // Missing metadata.
  const std::string lone = dir.path + "/lone.pcap";
  std::filesystem::copy_file(pcap, lone);
  form_test::expect_error_naming(lone, [&] { read_frames(lone, ""); });
  // A capture cut inside a packet.
  const std::vector<std::uint8_t> bytes = form_test::read_bytes(pcap);
  const std::string cut = dir.path + "/cut.pcap";
  form_test::write_bytes(cut, std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<long>(bytes.size() / 2)));
  form_test::expect_error_naming(cut, [&] { read_frames(cut, kDir + "OS-2-128-U1_v2.3.0_1024x10.json"); });
}

}  // namespace
