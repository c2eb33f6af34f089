// KITTI folders: what the KITTI writer (form simulate) produces reads back into the same grid,
// with stamps from times.txt and reference poses from poses.txt; corrupt parts name the file.
#include <gtest/gtest.h>

#include <filesystem>

#include <cmath>

#include "form/error.hpp"
#include "form_io/kitti_reader.hpp"
#include "form_io/azimuth.hpp"
#include "form_io/kitti_writer.hpp"
#include "form_io/organize.hpp"
#include "form_io/scan_source.hpp"
#include "io_test_utils.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

// A 32 x 720 sweep turning clockwise from 100 deg, with holes (no return) in every row.
form::Scan make_sweep(int seed) {
  const int rows = 32, cols = 720;
  std::vector<Eigen::Vector3f> pts(static_cast<size_t>(rows * cols), Eigen::Vector3f::Zero());
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (c > 0 && (r * 13 + c * 7 + seed) % 9 == 0) continue;  // dropped return
      const double az = 100.0 * kPi / 180.0 - c * 2.0 * kPi / cols;
      const double el = (10.0 - r) * kPi / 180.0;
      const double d = 8.0 + 3.0 * std::sin(3 * az) + 0.1 * seed;
      pts[static_cast<size_t>(r * cols + c)] = Eigen::Vector3f(static_cast<float>(d * std::cos(el) * std::cos(az)),
                                                               static_cast<float>(d * std::cos(el) * std::sin(az)),
                                                               static_cast<float>(d * std::sin(el)));
    }
  }
  return form::make_scan(rows, cols, std::move(pts));
}

form::Pose pose_at(int i) {
  form::Pose p = form::Pose::Identity();
  p.translation() = Eigen::Vector3d(1.5 * i, 0.25 * i, 0.0);
  p.linear() = Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

TEST(KittiReader, ReadsWhatTheWriterWrites) {
  const form_test::TempDir dir("kitti");
  std::vector<form::Scan> scans;
  {
    form::io::KittiSequenceWriter writer(dir.path);
    for (int i = 0; i < 3; ++i) {
      scans.push_back(make_sweep(i));
      writer.write(scans.back(), 100.0 + 0.1 * i, pose_at(i));
    }
  }
  EXPECT_EQ(form::io::detect_format(dir.path), "kitti");
  form::io::SourceOptions options;
  options.cols = 720;
  auto source = form::io::open_source(dir.path, options);
  EXPECT_EQ(source->size_hint().value_or(0), 3u);
  EXPECT_NE(source->description().find("32 x 720"), std::string::npos) << source->description();
  int i = 0;
  while (auto f = source->next()) {
    const form::Scan& want = scans[static_cast<size_t>(i)];
    ASSERT_EQ(f->scan.rows, want.rows);
    ASSERT_EQ(f->scan.cols, want.cols);
    EXPECT_NEAR(f->stamp, 100.0 + 0.1 * i, 1e-9);
    int wrong = 0;
    for (int k = 0; k < want.size(); ++k) {
      const size_t c = static_cast<size_t>(k);
      if (want.valid[c] != f->scan.valid[c] || (want.valid[c] && want.points[c] != f->scan.points[c])) ++wrong;
    }
    EXPECT_EQ(wrong, 0) << "scan " << i;
    ++i;
  }
  EXPECT_EQ(i, 3);
  const auto gt = source->ground_truth();
  ASSERT_TRUE(gt);
  ASSERT_EQ(gt->size(), 3u);
  EXPECT_NEAR((*gt)[2].first, 100.2, 1e-9);
  EXPECT_TRUE((*gt)[2].second.isApprox(pose_at(2), 1e-12));
  // The velodyne/ folder itself works too (times.txt one level up); rows are inferred.
  auto inner = form::io::open_source(dir.path + "/velodyne", {});
  const auto first = inner->next();
  ASSERT_TRUE(first);
  EXPECT_EQ(first->scan.rows, 32);
  EXPECT_NEAR(first->stamp, 100.0, 1e-9);
  EXPECT_NE(source->description().find("stamps from times.txt"), std::string::npos) << source->description();
  // Without times.txt nothing says when the scans were taken: the description says what is assumed.
  std::filesystem::remove(dir.path + "/times.txt");
  auto untimed = form::io::open_source(dir.path, options);
  EXPECT_NE(untimed->description().find("stamps every 0.1 s (10 Hz) assumed (no times.txt; --rate sets it)"),
            std::string::npos)
      << untimed->description();
  options.rate_hz = 20.0;
  auto given = form::io::open_source(dir.path, options);
  EXPECT_NE(given->description().find("stamps every 0.05 s (20 Hz) (--rate)"), std::string::npos) << given->description();
}

TEST(ScanSource, LikelyBeamCountRoundsUpToASensorsBeams) {
  // {found, rows}; the last four are not a few missing beams and are kept (a cloud with
  // every other ring, an unusual sensor).
  const std::vector<std::pair<int, int>> cases = {{15, 16}, {16, 16},  {12, 16}, {30, 32}, {37, 40}, {61, 64}, {76, 80},
                                                  {120, 128}, {8, 8}, {20, 20}, {44, 44}, {200, 200}};
  for (const auto& [found, rows] : cases) EXPECT_EQ(form::io::likely_beam_count(found), rows) << found;
}

// A folder of xyz-only VLP-16 sweeps whose top beam (+15 deg) returns nothing in any of them
// (open sky): the grid still has the sensor's 16 rows, the missing one empty at the top, so a
// later sweep where that beam returns has a row for it.
TEST(KittiReader, ABeamThatNeverReturnsInTheSampleKeepsItsRow) {
  const form_test::TempDir dir("kitti_sky");
  const int rows = 16, cols = 900;
  const auto sweep = [&](bool top) {
    std::vector<Eigen::Vector3f> pts(static_cast<size_t>(rows * cols), Eigen::Vector3f::Zero());
    for (int r = top ? 0 : 1; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const double az = -c * 2.0 * kPi / cols, el = (15.0 - 2.0 * r) * kPi / 180.0;
        const double d = 9.0 + 2.0 * std::sin(2 * az);
        pts[static_cast<size_t>(r * cols + c)] =
            Eigen::Vector3f(static_cast<float>(d * std::cos(el) * std::cos(az)),
                            static_cast<float>(d * std::cos(el) * std::sin(az)), static_cast<float>(d * std::sin(el)));
      }
    }
    return form::make_scan(rows, cols, std::move(pts));
  };
  {
    form::io::KittiSequenceWriter writer(dir.path);
    for (int i = 0; i < 4; ++i) writer.write(sweep(false), 0.1 * i, form::Pose::Identity());
  }
  auto source = form::io::open_source(dir.path, {});
  EXPECT_NE(source->description().find("16 x 900"), std::string::npos) << source->description();
  const auto f = source->next();
  ASSERT_TRUE(f);
  ASSERT_EQ(f->scan.rows, 16);
  for (int c = 0; c < cols; ++c) EXPECT_FALSE(f->scan.valid[static_cast<size_t>(c)]) << c;  // the top row
  int valid = 0;
  for (int k = cols; k < f->scan.size(); ++k) valid += f->scan.valid[static_cast<size_t>(k)];
  EXPECT_EQ(valid, 15 * cols);
  // The beam returning later: with the 16 rows given, each beam keeps its own row.
  form::io::OrganizeOptions options;
  options.rows = 16;
  const form::Scan full = sweep(true);
  form::io::RawCloud cloud;
  for (int k = 0; k < full.size(); ++k) cloud.xyz.push_back(full.points[static_cast<size_t>(k)]);
  const form::Scan grid = form::io::organize(cloud, options);
  ASSERT_EQ(grid.rows, 16);
  for (int r = 0; r < 16; ++r) {
    int in_row = 0;
    for (int c = 0; c < grid.cols; ++c) {
      const size_t k = static_cast<size_t>(r * grid.cols + c);
      if (!grid.valid[k]) continue;
      ++in_row;
      EXPECT_NEAR(form::io::elevation(grid.points[k]) * 180.0 / kPi, 15.0 - 2.0 * r, 1e-3) << r << " " << c;
    }
    EXPECT_EQ(in_row, cols) << r;
  }
  // With one row too few (the sample's 15) two beams would share a row.
  options.rows = 15;
  const form::Scan short_grid = form::io::organize(cloud, options);
  ASSERT_EQ(short_grid.rows, 15);
  double widest = 0.0;  // the largest elevation spread within one row [deg]
  for (int r = 0; r < 15; ++r) {
    double lo = 90.0, hi = -90.0;
    for (int c = 0; c < short_grid.cols; ++c) {
      const size_t k = static_cast<size_t>(r * short_grid.cols + c);
      if (!short_grid.valid[k]) continue;
      const double el = form::io::elevation(short_grid.points[k]) * 180.0 / kPi;
      lo = std::min(lo, el);
      hi = std::max(hi, el);
    }
    widest = std::max(widest, hi - lo);
  }
  EXPECT_GT(widest, 1.9);
}

TEST(KittiReader, CorruptPartsNameTheFile) {
  const form_test::TempDir dir("kitti_bad");
  {
    form::io::KittiSequenceWriter writer(dir.path);
    writer.write(make_sweep(0), 0.0, pose_at(0));
    writer.write(make_sweep(1), 0.1, pose_at(1));
  }
  const std::string bin = dir.path + "/velodyne/000001.bin";
  std::vector<std::uint8_t> bytes = form_test::read_bytes(bin);
  bytes.resize(bytes.size() - 6);
  form_test::write_bytes(bin, bytes);
  form_test::expect_error_naming("000001.bin", [&] {
    auto s = form::io::open_source(dir.path, {});
    while (s->next()) {
    }
  });
  form_test::write_text(dir.path + "/poses.txt", "1 0 0 0 0 1 0 0 0 0 1\n");
  form_test::expect_error_naming("poses.txt", [&] { form::io::open_source(dir.path, {}); });
  form_test::write_text(dir.path + "/poses.txt", "");
  form_test::write_text(dir.path + "/times.txt", "0.0\n");
  form_test::expect_error_naming(dir.path, [&] { form::io::open_source(dir.path, {}); });
  form_test::write_text(dir.path + "/times.txt", "0.0\nabc\n");
  form_test::expect_error_naming("times.txt:2", [&] { form::io::open_source(dir.path, {}); });
  // An all-zero scan has nothing to organize.
  form_test::write_text(dir.path + "/times.txt", "");
  form_test::write_bytes(bin, std::vector<std::uint8_t>(64, 0));
  form_test::expect_error_naming("000001.bin", [&] { form::io::organize(form::io::read_kitti_bin(bin), {}); });
}

TEST(KittiReader, DetectFormatErrorsListFormats) {
  const form_test::TempDir dir("detect");
  try {
    form::io::detect_format(dir.path);
    FAIL();
  } catch (const form::Error& e) {
    EXPECT_NE(std::string(e.what()).find("supported"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find(dir.path), std::string::npos);
  }
  form_test::write_text(dir.path + "/x.dat", "hello");
  form_test::expect_error_naming(dir.path + "/x.dat", [&] { form::io::detect_format(dir.path + "/x.dat"); });
  form_test::expect_error_naming(dir.path + "/nope", [&] { form::io::open_source(dir.path + "/nope", {}); });
  form::io::SourceOptions bad;
  bad.format = "laz";
  form_test::expect_error_naming("laz", [&] { form::io::open_source(dir.path, bad); });
}

}  // namespace
