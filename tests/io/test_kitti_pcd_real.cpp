// The 100 real KITTI HDL-64E scans (binary PCD, ring after ring, no ring field): 64 scanlines
// must come back from the storage order in every frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "form_io/organize.hpp"
#include "form_io/pcd_reader.hpp"
#include "form_io/scan_source.hpp"

namespace {

const std::string kFolder = std::string(FORM_SHARED_DIR) + "/data/kitti_raw_hdl64_154seq_first100/pcd";

TEST(KittiRealPcd, SixtyFourRingsInEveryFrame) {
  if (!std::filesystem::is_directory(kFolder)) GTEST_SKIP() << "no fixture at " << kFolder;
  form::io::SourceOptions options;
  auto source = form::io::open_source(kFolder, options);
  ASSERT_EQ(source->size_hint().value_or(0), 100u);
  int frames = 0;
  size_t min_valid = SIZE_MAX, max_valid = 0;
  while (auto frame = source->next()) {
    EXPECT_EQ(frame->scan.rows, 64) << frame->origin;
    // One column per firing: 0.18 degree steps (a scanline holds up to ~1995 returns), the
    // same grid for every frame.
    EXPECT_EQ(frame->scan.cols, 2000) << frame->origin;
    EXPECT_NEAR(frame->stamp, 0.1 * frame->index, 1e-9);
    // Every row holds a full ring (the dropped points are few), and row 0 is the top one.
    const form::Scan& s = frame->scan;
    for (int r = 0; r < s.rows; ++r) {
      int n = 0;
      for (int c = 0; c < s.cols; ++c) n += s.is_valid(r, c) ? 1 : 0;
      EXPECT_GT(n, 500) << frame->origin << " row " << r;
    }
    const size_t valid = static_cast<size_t>(form::count_valid(s));
    min_valid = std::min(min_valid, valid);
    max_valid = std::max(max_valid, valid);
    ++frames;
  }
  EXPECT_EQ(frames, 100);
  RecordProperty("min_valid", static_cast<int>(min_valid));
  RecordProperty("max_valid", static_cast<int>(max_valid));
  std::cout << "valid cells per frame: " << min_valid << " .. " << max_valid << "\n";
}

TEST(KittiRealPcd, RingsFromWrapsMatchReadme) {
  if (!std::filesystem::is_directory(kFolder)) GTEST_SKIP() << "no fixture at " << kFolder;
  for (int i : {0, 42, 99}) {
    char name[32];
    std::snprintf(name, sizeof(name), "/%010d.pcd", i);
    const form::io::RawCloud cloud = form::io::read_pcd(kFolder + name);
    EXPECT_GT(cloud.xyz.size(), 122000u);
    EXPECT_TRUE(cloud.ring.empty());
    const std::vector<int> rings = form::io::rings_from_azimuth_wraps(cloud.xyz);
    EXPECT_EQ(*std::max_element(rings.begin(), rings.end()), 63) << name;
    EXPECT_EQ(rings.back(), -1) << "the trailing (0,0,0) point is invalid";
    // Top ring above the bottom one.
    double z_top = 0, z_bottom = 0, n_top = 0, n_bottom = 0;
    for (size_t k = 0; k < rings.size(); ++k) {
      const auto& p = cloud.xyz[k];
      const double el = std::atan2(p.z(), std::hypot(p.x(), p.y()));
      if (rings[k] == 0) z_top += el, ++n_top;
      if (rings[k] == 63) z_bottom += el, ++n_bottom;
    }
    EXPECT_GT(z_top / n_top, z_bottom / n_bottom);
  }
}

}  // namespace
