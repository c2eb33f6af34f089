// A readable sweep with no usable point makes a source throw io::EmptyScan (not a plain
// form::Error) and move past it, so `form run` can skip it. Checked on the real captures of
// every streaming reader with a range limit no point can meet (every sweep empty): each sweep,
// the first one included (read when the source opens), is reported once, with consecutive
// indices, and the stream then ends as it would with valid sweeps.
#include <gtest/gtest.h>

#include <filesystem>

#include "form/error.hpp"
#include "form_io/scan_source.hpp"

namespace {

const std::string kData = std::string(FORM_SHARED_DIR) + "/data/";

// Sweeps in `path`, read normally.
int count_frames(const std::string& path, form::io::SourceOptions o) {
  auto source = form::io::open_source(path, o);
  int n = 0;
  while (source->next()) ++n;
  return n;
}

// With max_range 1 mm no point is usable (usable points are farther than 1 mm): every next()
// must throw EmptyScan naming the sweep, with index 0, 1, 2, ..., then return nullopt.
void expect_every_sweep_empty(const std::string& path, form::io::SourceOptions o, int frames) {
  o.max_range = 0.001;
  auto source = form::io::open_source(path, o);
  int index = 0;
  while (true) {
    try {
      const auto f = source->next();
      ASSERT_FALSE(f.has_value()) << "a sweep without usable points was returned: " << f->origin;
      break;
    } catch (const form::io::EmptyScan& e) {
      EXPECT_EQ(e.index, index) << e.what();
      EXPECT_FALSE(e.origin.empty());
      EXPECT_NE(std::string(e.what()).find("no usable point"), std::string::npos) << e.what();
      ++index;
      ASSERT_LE(index, frames + 1) << "the source does not move past empty sweeps";
    }
  }
  EXPECT_EQ(index, frames);
}

TEST(EmptyScans, OusterCaptureEverySweep) {
  const std::string pcap = kData + "pcap/ouster/OS-1-128_v2.3.0_1024x10_lb_n3.pcap";
  if (!std::filesystem::exists(pcap)) GTEST_SKIP() << "no " << pcap;
  form::io::SourceOptions o;
  o.metadata = kData + "pcap/ouster/OS-1-128_v2.3.0_1024x10.json";
  const int frames = count_frames(pcap, o);
  ASSERT_EQ(frames, 3);
  expect_every_sweep_empty(pcap, o, frames);
}

TEST(EmptyScans, VelodyneCaptureEverySweep) {
  const std::string pcap = kData + "pcap/velodyne/vlp16_50frames.pcap";
  if (!std::filesystem::exists(pcap)) GTEST_SKIP() << "no " << pcap;
  const int frames = count_frames(pcap, {});
  ASSERT_GT(frames, 10);
  expect_every_sweep_empty(pcap, {}, frames);
}

TEST(EmptyScans, PcdFolderEveryFile) {
  const std::string folder = kData + "kitti_raw_hdl64_154seq_first100/pcd";
  if (!std::filesystem::is_directory(folder)) GTEST_SKIP() << "no " << folder;
  expect_every_sweep_empty(folder, {}, 100);
}

}  // namespace
