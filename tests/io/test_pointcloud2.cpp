// PointCloud2 decoding (ROS 1 and CDR wire formats) and conversion to RawCloud for each
// driver layout, plus malformed messages.
#include <gtest/gtest.h>

#include <cstring>

#include "form/error.hpp"
#include "form_io/cdr.hpp"
#include "form_io/pointcloud2.hpp"
#include "io/bag_writers.hpp"

namespace form::test {
namespace {

io::RawCloud decode(const std::vector<std::uint8_t>& bytes, bool cdr) {
  const io::PointCloud2 c = cdr ? io::decode_cdr_pointcloud2(bytes.data(), bytes.size(), "msg")
                                : io::decode_ros1_pointcloud2(bytes.data(), bytes.size(), "msg");
  return io::to_raw_cloud(c, "msg");
}

class LayoutTest : public ::testing::TestWithParam<std::tuple<Layout, bool>> {};

TEST_P(LayoutTest, DecodesExactly) {
  const auto [layout, cdr] = GetParam();
  Expected e;
  const Cloud c = make_cloud(layout, 16, 32, 1700000000u, 250000000u, &e);
  const io::RawCloud raw = decode(cdr ? encode_cdr(c) : encode_ros1(c), cdr);
  EXPECT_TRUE(same_cloud(raw, e));
  EXPECT_EQ(raw.origin, "msg");
}

INSTANTIATE_TEST_SUITE_P(Drivers, LayoutTest,
                         ::testing::Combine(::testing::Values(Layout::Ouster, Layout::Velodyne, Layout::Hesai, Layout::Xyz, Layout::OusterColumnMajor),
                                            ::testing::Bool()));

TEST(PointCloud2, DriverTimeConventions) {
  Expected e;
  // Ouster: t u32 ns from the header stamp; organized 4 x 8, stamp = header.
  make_cloud(Layout::Ouster, 4, 8, 10, 500000000u, &e);
  EXPECT_EQ(e.rows, 4);
  EXPECT_DOUBLE_EQ(e.stamp, 10.5);
  EXPECT_DOUBLE_EQ(e.time[1], 0.0125);  // column 1 of 8 in 100 ms
  // Velodyne: times relative to the header (sweep end) are negative; the sweep starts
  // 0.1 s - one column earlier.
  const Cloud v = make_cloud(Layout::Velodyne, 4, 8, 10, 500000000u, &e);
  const io::RawCloud rv = io::to_raw_cloud(v.view(), "v");
  EXPECT_NEAR(rv.stamp, 10.5 - 0.1 + 0.1 / 8, 1e-6);
  EXPECT_DOUBLE_EQ(rv.time[0], 0.0);
  // Hesai: absolute timestamps; stamp = earliest point.
  const Cloud h = make_cloud(Layout::Hesai, 4, 8, 1700000000u, 500000000u, &e);
  const io::RawCloud rh = io::to_raw_cloud(h.view(), "h");
  EXPECT_NEAR(rh.stamp, 1700000000.5 + 5e-5, 1e-6);
  // Last column, fourth laser; float64 epoch seconds resolve ~0.24 us, hence the tolerance.
  EXPECT_NEAR(rh.time.back(), 7 * 0.1 / 8 + 3e-6, 5e-7);
  EXPECT_EQ(rh.ring.size(), rh.xyz.size());
}

TEST(PointCloud2, CdrAlignmentForEveryFrameIdLength) {
  for (int n = 0; n < 9; ++n) {
    Expected e;
    Cloud c = make_cloud(Layout::Velodyne, 4, 6, 5, 7, &e);
    c.frame_id = std::string(static_cast<std::size_t>(n), 'f');
    c.fields[3].name = std::string(static_cast<std::size_t>(n + 1), 'i');  // odd-length names shift the padding
    const std::vector<std::uint8_t> bytes = encode_cdr(c);
    const io::PointCloud2 d = io::decode_cdr_pointcloud2(bytes.data(), bytes.size(), "m");
    EXPECT_EQ(d.frame_id, c.frame_id);
    ASSERT_EQ(d.fields.size(), c.fields.size());
    EXPECT_EQ(d.fields[3].name, c.fields[3].name);
    EXPECT_EQ(d.fields[5].offset, 18u);
    EXPECT_EQ(d.point_step, 22u);
    EXPECT_EQ(d.data_size, c.data.size());
    EXPECT_EQ(std::memcmp(d.data, c.data.data(), c.data.size()), 0);
    EXPECT_TRUE(d.is_dense);
  }
}

TEST(PointCloud2, BigEndianPointData) {
  Expected e;
  Cloud c = make_cloud(Layout::Hesai, 4, 8, 1600000000u, 0, &e);
  // Swap every field of every point to big-endian.
  for (std::size_t p = 0; p < c.width; ++p) {
    for (const io::Pc2Field& f : c.fields) {
      std::uint8_t* at = c.data.data() + p * c.point_step + f.offset;
      std::reverse(at, at + io::point_field_size(f.datatype));
    }
  }
  c.is_bigendian = true;
  EXPECT_TRUE(same_cloud(io::to_raw_cloud(c.view(), "be"), e));
}

TEST(PointCloud2, RowStepPaddingIsSkipped) {
  Expected e;
  Cloud c = make_cloud(Layout::Ouster, 3, 4, 1, 0, &e);
  std::vector<std::uint8_t> padded;
  const std::uint32_t row = c.row_step;
  for (std::uint32_t r = 0; r < c.height; ++r) {
    padded.insert(padded.end(), c.data.begin() + r * row, c.data.begin() + (r + 1) * row);
    padded.insert(padded.end(), 8, 0xAB);
  }
  c.data = padded;
  c.row_step = row + 8;
  EXPECT_TRUE(same_cloud(io::to_raw_cloud(c.view(), "pad"), e));
}

void expect_error(const Cloud& c, const std::string& needle) {
  try {
    io::to_raw_cloud(c.view(), "file.bag message 3");
    ADD_FAILURE() << "no error, expected " << needle;
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("file.bag message 3"), std::string::npos) << err.what();
    EXPECT_NE(std::string(err.what()).find(needle), std::string::npos) << err.what();
  }
}

TEST(PointCloud2, MalformedCloudsAreErrors) {
  Cloud c = make_cloud(Layout::Velodyne, 4, 8, 1, 0, nullptr);
  Cloud no_x = c;
  no_x.fields[0].name = "q";
  expect_error(no_x, "no x/y/z field");
  Cloud int_x = c;
  int_x.fields[0].datatype = io::kUint16;
  expect_error(int_x, "must be float32 or float64");
  Cloud short_data = c;
  short_data.data.resize(c.data.size() - 1);
  expect_error(short_data, "data holds");
  Cloud outside = c;
  outside.fields[5].offset = 20;  // float32 time at 20..24 > point_step 22
  expect_error(outside, "does not fit in point_step");
  Cloud bad_type = c;
  bad_type.fields[4].datatype = 9;
  expect_error(bad_type, "unknown datatype");
  Cloud zero_step = c;
  zero_step.point_step = 0;
  expect_error(zero_step, "point_step is 0");
  Cloud bad_ring = c;
  std::uint16_t big = 60000;
  std::memcpy(bad_ring.data.data() + 16, &big, 2);
  expect_error(bad_ring, "outside [0, 4096)");
  Cloud huge = c;  // sizes whose product overflows 64 bits must not fool the bounds check
  huge.height = 0xFFFFFFFFu;
  huge.width = 1;
  huge.row_step = 0xFFFFFFFFu;
  expect_error(huge, "data holds");
  Cloud small_row = make_cloud(Layout::Ouster, 3, 4, 1, 0, nullptr);
  small_row.row_step -= 1;
  expect_error(small_row, "row_step");
}

TEST(PointCloud2, TruncatedMessagesNeverCrash) {
  const Cloud c = make_cloud(Layout::Ouster, 2, 3, 1, 0, nullptr);
  for (bool cdr : {false, true}) {
    const std::vector<std::uint8_t> full = cdr ? encode_cdr(c) : encode_ros1(c);
    for (std::size_t n = 0; n < full.size(); ++n) {
      const std::vector<std::uint8_t> cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
      try {
        decode(cut, cdr);
        ADD_FAILURE() << "truncated to " << n << " bytes decoded";
      } catch (const Error& err) {
        EXPECT_NE(std::string(err.what()).find("msg"), std::string::npos);
      }
    }
    // Every single-byte corruption either decodes or is a form::Error.
    for (std::size_t i = 0; i < full.size(); ++i) {
      std::vector<std::uint8_t> bad = full;
      bad[i] ^= 0xFF;
      try {
        decode(bad, cdr);
      } catch (const Error&) {
      }
    }
  }
}

TEST(PointCloud2, CdrErrorsNameTheProblem) {
  const Cloud c = make_cloud(Layout::Xyz, 2, 3, 1, 0, nullptr);
  std::vector<std::uint8_t> b = encode_cdr(c);
  b[1] = 7;  // XCDR2, not plain CDR
  EXPECT_THROW(io::decode_cdr_pointcloud2(b.data(), b.size(), "x.db3 message 0"), Error);
  try {
    io::decode_cdr_pointcloud2(b.data(), 3, "x.db3 message 0");
    ADD_FAILURE();
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("x.db3 message 0"), std::string::npos);
    EXPECT_NE(std::string(err.what()).find("truncated"), std::string::npos);
  }
}

}  // namespace
}  // namespace form::test
