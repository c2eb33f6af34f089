// Scan organization on synthetic sweeps with known grids: every storage layout must put each
// point back in its (row, col) cell.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "form/error.hpp"
#include "form_io/organize.hpp"

namespace {

using form::io::RawCloud;

constexpr double kPi = 3.14159265358979323846;

struct Synthetic {
  int rows = 16, cols = 360;
  double start = 0.0;      // azimuth of column 0 [rad]
  double direction = 1.0;  // +1 counter-clockwise
  double top = 15.0, step = 2.0;  // elevation of row 0 and spacing [deg]
  // A distinct range per cell, so every point is identifiable.
  double range(int r, int c) const { return 5.0 + 0.25 * r + 0.01 * c; }
  Eigen::Vector3f point(int r, int c) const {
    const double az = start + direction * c * 2.0 * kPi / cols;
    const double el = (top - step * r) * kPi / 180.0;
    const double d = range(r, c);
    return Eigen::Vector3f(static_cast<float>(d * std::cos(el) * std::cos(az)), static_cast<float>(d * std::cos(el) * std::sin(az)),
                           static_cast<float>(d * std::sin(el)));
  }
};

struct Cell {
  int r, c;
};

// Builds a cloud from cells in the given order; ring given when `with_ring` (numbered as `ring_of`).
RawCloud make_cloud(const Synthetic& s, const std::vector<Cell>& order, bool with_ring, bool bottom_first = false) {
  RawCloud cloud;
  cloud.origin = "synthetic.cloud";
  for (const Cell& cell : order) {
    cloud.xyz.push_back(s.point(cell.r, cell.c));
    if (with_ring) cloud.ring.push_back(bottom_first ? s.rows - 1 - cell.r : cell.r);
  }
  return cloud;
}

std::vector<Cell> row_major(const Synthetic& s) {
  std::vector<Cell> v;
  for (int r = 0; r < s.rows; ++r) {
    for (int c = 0; c < s.cols; ++c) v.push_back({r, c});
  }
  return v;
}

std::vector<Cell> column_major(const Synthetic& s) {
  std::vector<Cell> v;
  for (int c = 0; c < s.cols; ++c) {
    for (int r = 0; r < s.rows; ++r) v.push_back({r, c});
  }
  return v;
}

// Drops every cell where keep(r, c) is false.
template <typename F>
std::vector<Cell> drop(std::vector<Cell> v, F keep) {
  std::vector<Cell> out;
  for (const Cell& c : v) {
    if (keep(c.r, c.c)) out.push_back(c);
  }
  return out;
}

// Every cell in `present` holds exactly its synthetic point; all others are invalid.
void expect_grid(const form::Scan& scan, const Synthetic& s, const std::vector<Cell>& present) {
  ASSERT_EQ(scan.rows, s.rows);
  ASSERT_EQ(scan.cols, s.cols);
  std::vector<int> expected(static_cast<size_t>(s.rows * s.cols), 0);
  for (const Cell& c : present) expected[static_cast<size_t>(c.r * s.cols + c.c)] = 1;
  int mismatches = 0;
  for (int r = 0; r < s.rows; ++r) {
    for (int c = 0; c < s.cols; ++c) {
      const bool want = expected[static_cast<size_t>(r * s.cols + c)] != 0;
      if (want != scan.is_valid(r, c) || (want && (scan.at(r, c) - s.point(r, c)).norm() > 1e-5f)) ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(Organize, RingGivenRowMajorAllPoints) {
  Synthetic s;
  const auto order = row_major(s);
  const form::Scan scan = form::io::organize(make_cloud(s, order, true), {});
  expect_grid(scan, s, order);
}

TEST(Organize, RingGivenColumnMajorAllPointsIsRankInRing) {
  Synthetic s;
  s.start = 1.0;
  const auto order = column_major(s);
  expect_grid(form::io::organize(make_cloud(s, order, true), {}), s, order);
}

TEST(Organize, RingNumberedFromTheBottomIsFlipped) {
  Synthetic s;
  const auto order = column_major(s);
  expect_grid(form::io::organize(make_cloud(s, order, true, /*bottom_first=*/true), {}), s, order);
}

TEST(Organize, RingAsLaserIdIsSortedByElevation) {
  // VLP-16 laser ids: elevations -15, 1, -13, 3, ..., -1, 15 deg.
  Synthetic s;
  const auto order = column_major(s);
  RawCloud cloud = make_cloud(s, order, true);
  for (size_t i = 0; i < order.size(); ++i) {
    const int elevation = 15 - 2 * order[i].r;
    cloud.ring[i] = elevation > 0 ? elevation : elevation + 15;
  }
  expect_grid(form::io::organize(cloud, {}), s, order);
}

TEST(Organize, UnorganizedWithDroppedPointsUsesAzimuthBins) {
  for (double direction : {1.0, -1.0}) {
    for (double start : {0.0, 2.0, -2.5}) {
      Synthetic s;
      s.direction = direction;
      s.start = start;
      // Keep column 0 of row 0 (it defines the sweep start) and drop ~1/7 of the rest.
      const auto order = drop(column_major(s), [](int r, int c) { return (r == 0 && c == 0) || (r * 31 + c * 17) % 7 != 0; });
      form::io::OrganizeOptions options;
      options.cols = s.cols;
      SCOPED_TRACE("direction " + std::to_string(direction) + " start " + std::to_string(start));
      expect_grid(form::io::organize(make_cloud(s, order, true), options), s, order);
    }
  }
}

TEST(Organize, InterleavedVelodyneFiringOrder) {
  // VLP-16 style: column-major, rings fired 0, 8, 1, 9, ... (ring numbered from the bottom),
  // clockwise, points without a return dropped.
  Synthetic s;
  s.direction = -1.0;
  s.start = 0.7;
  std::vector<Cell> order;
  for (int c = 0; c < s.cols; ++c) {
    for (int k = 0; k < 16; ++k) {
      const int ring_from_bottom = k % 2 == 0 ? k / 2 : 8 + k / 2;
      const int r = s.rows - 1 - ring_from_bottom;
      if ((c * 13 + r) % 11 != 0 || c == 0) order.push_back({r, c});
    }
  }
  form::io::OrganizeOptions options;
  options.cols = s.cols;
  expect_grid(form::io::organize(make_cloud(s, order, true, true), options), s, order);
}

TEST(Organize, NoRingRowMajorRecoversRingsFromAzimuthWraps) {
  for (double direction : {1.0, -1.0}) {
    Synthetic s;
    s.rows = 64;
    s.cols = 512;
    s.top = 2.0;
    s.step = 0.4;
    s.direction = direction;
    s.start = 0.3;
    const auto order = drop(row_major(s), [](int r, int c) { return c == 0 || (r * 7 + c * 3) % 5 != 0; });
    const RawCloud cloud = make_cloud(s, order, false);
    const std::vector<int> rings = form::io::rings_from_azimuth_wraps(cloud.xyz);
    ASSERT_EQ(rings.size(), order.size());
    for (size_t i = 0; i < order.size(); ++i) ASSERT_EQ(rings[i], order[i].r) << "point " << i;
    form::io::OrganizeOptions options;
    options.cols = s.cols;
    expect_grid(form::io::organize(cloud, options), s, order);
  }
}

// Organized at 10 Hz without a time field: every point in its exact cell, with the time of its
// column from the azimuth.
void expect_grid_and_azimuth_times(const RawCloud& cloud, const Synthetic& s, const std::vector<Cell>& order) {
  form::io::OrganizeOptions options;
  options.rate_hz = 10.0;
  const form::Scan scan = form::io::organize(cloud, options);
  expect_grid(scan, s, order);
  for (const Cell& c : order) {
    ASSERT_NEAR(scan.times[static_cast<size_t>(scan.index(c.r, c.c))], 0.1 * c.c / s.cols, 1e-6) << c.r << " " << c.c;
  }
}

TEST(Organize, TopRingWithoutReturnStraightAheadDoesNotMoveTheSweepStart) {
  // KITTI order, but the top rings see sky over the first columns: the first stored point is
  // not the sweep start. Rings, columns and azimuth times must still be exact.
  for (double direction : {1.0, -1.0}) {
    Synthetic s;
    s.rows = 64;
    s.cols = 512;
    s.top = 2.0;
    s.step = 0.4;
    s.direction = direction;
    s.start = -2.8;
    const auto order = drop(row_major(s), [](int r, int c) { return c >= 14 - r && (r * 7 + c * 3) % 5 != 0; });
    const RawCloud cloud = make_cloud(s, order, false);
    SCOPED_TRACE("direction " + std::to_string(direction));
    const std::vector<int> rings = form::io::rings_from_azimuth_wraps(cloud.xyz);
    for (size_t i = 0; i < order.size(); ++i) ASSERT_EQ(rings[i], order[i].r) << "point " << i;
    expect_grid_and_azimuth_times(cloud, s, order);  // columns inferred: 512
  }
}

TEST(Organize, TopRingsThatSeeOnlyTheEndOfTheTurnKeepTheSweepStart) {
  // A 16-beam sweep in KITTI order whose two top rings return only over the last 40 and 60
  // columns of 900 (sky everywhere else): the first stored point lies far past the middle of
  // the turn, so neither it nor half a turn before it is the start. Rings, columns and azimuth
  // times must still be exact (a walk with such sweeps lost 37 % of its RTE_1 before).
  for (double direction : {1.0, -1.0}) {
    Synthetic s;
    s.rows = 16;
    s.cols = 900;
    s.top = 15.0;
    s.step = 2.0;
    s.direction = direction;
    s.start = 0.5;
    const auto order = drop(row_major(s), [](int r, int c) {
      if (r == 0) return c >= 860;
      if (r == 1) return c >= 840;
      return (r * 7 + c * 3) % 11 != 0;
    });
    SCOPED_TRACE("direction " + std::to_string(direction));
    // The storage order alone merges the two top rings (no wrap between them); their shared
    // azimuth cells hand the rows to the elevation clusters.
    expect_grid_and_azimuth_times(make_cloud(s, order, false), s, order);
  }
}

TEST(Organize, BeamTableKeepsScanlinesWithoutReturns) {
  // Rows 0 and 5 saw nothing: the storage order cannot show them, the beam table can.
  Synthetic s;
  const auto order = drop(row_major(s), [](int r, int c) { return r != 0 && r != 5 && (r + c) % 9 != 0; });
  RawCloud cloud = make_cloud(s, order, false);
  for (int r = 0; r < s.rows; ++r) cloud.beam_elevation.push_back((s.top - s.step * r) * kPi / 180.0);
  cloud.cols = s.cols;
  expect_grid(form::io::organize(cloud, {}), s, order);
  form::io::OrganizeOptions options;
  options.rows = 32;
  EXPECT_THROW(form::io::organize(cloud, options), form::Error);
}

TEST(Organize, KnownRowCountMakesRoomForScanlinesWithoutReturns) {
  // No beam table, but the number of rows is given: an empty row inside shows as a double gap
  // in elevation, empty rows at the top (sky) as rows missing above.
  Synthetic s;
  s.rows = 32;
  s.cols = 256;
  s.step = 0.5;
  const auto order = drop(row_major(s), [](int r, int c) { return r > 1 && r != 9 && r != 20 && r != 21 && (r + c) % 7 != 0; });
  form::io::OrganizeOptions options;
  options.rows = s.rows;
  options.cols = s.cols;
  expect_grid(form::io::organize(make_cloud(s, order, false), options), s, order);
}

TEST(Organize, NoRingColumnMajorFallsBackToElevation) {
  Synthetic s;
  const auto order = column_major(s);
  const RawCloud cloud = make_cloud(s, order, false);
  form::io::OrganizeOptions options;
  options.cols = s.cols;
  expect_grid(form::io::organize(cloud, options), s, order);
  // With the number of rows given, the widest gaps split the rows.
  const std::vector<int> rings = form::io::rings_from_elevation(cloud.xyz, s.rows);
  for (size_t i = 0; i < order.size(); ++i) ASSERT_EQ(rings[i], order[i].r);
}

TEST(Organize, ShortSegmentsAreMerged) {
  Synthetic s;
  s.rows = 4;
  s.cols = 100;
  auto order = row_major(s);
  order.push_back({3, 0});  // a stray point after the last ring (wraps again)
  const RawCloud cloud = make_cloud(s, order, false);
  const std::vector<int> rings = form::io::rings_from_azimuth_wraps(cloud.xyz, 10);
  EXPECT_EQ(rings.back(), 3);
  EXPECT_EQ(*std::max_element(rings.begin(), rings.end()), 3);
}

TEST(Organize, OrganizedBufferKeepsGridAndInvalidCells) {
  Synthetic s;
  s.rows = 4;
  s.cols = 8;
  RawCloud cloud = make_cloud(s, row_major(s), false);
  cloud.rows = s.rows;
  cloud.cols = s.cols;
  cloud.xyz[5] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  cloud.xyz[9] = Eigen::Vector3f::Zero();
  const form::Scan scan = form::io::organize(cloud, {});
  EXPECT_EQ(scan.rows, 4);
  EXPECT_EQ(scan.cols, 8);
  EXPECT_FALSE(scan.is_valid(0, 5));
  EXPECT_FALSE(scan.is_valid(1, 1));
  EXPECT_EQ(form::count_valid(scan), 30);
  EXPECT_EQ(scan.at(2, 3), s.point(2, 3));
}

// A 2 x 100 sweep starting at azimuth 1 rad, ring given, organized at 10 Hz: column c is
// c/100 of the turn after the start, c/100 * 0.1 s.
struct TimedSweep {
  Synthetic s;
  RawCloud cloud;
  form::io::OrganizeOptions options;
  TimedSweep() {
    s.rows = 2;
    s.cols = 100;
    s.start = 1.0;
    cloud = make_cloud(s, row_major(s), true);
    options.rate_hz = 10.0;
  }
};

TEST(Organize, TimesFromFieldOrFromAzimuth) {
  TimedSweep sweep;
  RawCloud& cloud = sweep.cloud;
  const form::io::OrganizeOptions& options = sweep.options;
  form::Scan scan = form::io::organize(cloud, options);
  ASSERT_TRUE(scan.has_times());
  EXPECT_NEAR(scan.times[static_cast<size_t>(scan.index(0, 0))], 0.0, 1e-6);
  EXPECT_NEAR(scan.times[static_cast<size_t>(scan.index(1, 50))], 0.05, 1e-6);
  EXPECT_NEAR(scan.times[static_cast<size_t>(scan.index(0, 99))], 0.099, 1e-6);
  cloud.time.assign(cloud.xyz.size(), 0.0);
  for (size_t i = 0; i < cloud.time.size(); ++i) cloud.time[i] = 1e-4 * static_cast<double>(i);
  scan = form::io::organize(cloud, options);
  EXPECT_NEAR(scan.times[static_cast<size_t>(scan.index(1, 7))], 1e-4 * 107, 1e-7);
}

// A time field that never changes (a driver that leaves it at 0, or writes the message stamp
// into every point) says nothing about when the points were taken: the times come from the
// azimuth, as without the field. A simulated sweep without distortion keeps its zeros.
TEST(Organize, ConstantTimeFieldFallsBackToAzimuth) {
  TimedSweep sweep;
  RawCloud& cloud = sweep.cloud;
  const form::io::OrganizeOptions& options = sweep.options;
  const form::Scan from_azimuth = form::io::organize(cloud, options);
  for (const double value : {0.0, 0.25}) {
    cloud.time.assign(cloud.xyz.size(), value);
    const form::Scan scan = form::io::organize(cloud, options);
    ASSERT_EQ(scan.times.size(), from_azimuth.times.size());
    EXPECT_EQ(scan.times, from_azimuth.times) << "constant time " << value;
    EXPECT_NEAR(scan.times[static_cast<size_t>(scan.index(1, 50))], 0.05, 1e-6);
  }
  cloud.instantaneous = true;
  const form::Scan rigid = form::io::organize(cloud, options);
  EXPECT_TRUE(std::all_of(rigid.times.begin(), rigid.times.end(), [](float t) { return t == 0.0f; }));
}

TEST(Organize, CollisionKeepsClosestPoint) {
  RawCloud cloud;
  cloud.origin = "collide";
  cloud.xyz = {{10, 0, 0}, {4, 0, 0}, {7, 0, 0}, {0, 5, 0}};
  cloud.ring = {0, 0, 0, 0};
  cloud.column = {0, 0, 0, 1};
  const form::Scan scan = form::io::organize(cloud, {});
  EXPECT_EQ(scan.cols, 2);
  EXPECT_FLOAT_EQ(scan.at(0, 0).x(), 4.0f);
  EXPECT_FLOAT_EQ(scan.at(0, 1).y(), 5.0f);
}

TEST(Organize, RangeLimitsMakeInvalidCells) {
  RawCloud cloud;
  cloud.xyz = {{0.5, 0, 0}, {0, 5, 0}, {-200, 0, 0}};
  cloud.ring = {0, 0, 0};
  cloud.column = {0, 1, 2};
  form::io::OrganizeOptions options;
  options.min_range = 1.0;
  options.max_range = 100.0;
  const form::Scan scan = form::io::organize(cloud, options);
  EXPECT_EQ(form::count_valid(scan), 1);
  EXPECT_TRUE(scan.is_valid(0, 1));
}

TEST(Organize, NormalizeTimes) {
  RawCloud abs;
  abs.xyz.assign(3, {1, 0, 0});
  abs.stamp = 0.0;
  abs.time = {1.7e9 + 0.02, 1.7e9 + 0.01, 1.7e9 + 0.05};
  form::io::normalize_times(abs);
  EXPECT_NEAR(abs.stamp, 1.7e9 + 0.01, 1e-6);
  EXPECT_NEAR(abs.time[0], 0.01, 1e-6);
  EXPECT_NEAR(abs.time[1], 0.0, 1e-6);
  RawCloud end;  // stamped at the sweep end, times negative
  end.xyz.assign(2, {1, 0, 0});
  end.stamp = 100.0;
  end.time = {-0.1, -0.02};
  form::io::normalize_times(end);
  EXPECT_NEAR(end.stamp, 99.9, 1e-9);
  EXPECT_NEAR(end.time[0], 0.0, 1e-9);
  EXPECT_NEAR(end.time[1], 0.08, 1e-9);
}

TEST(Organize, NormalizeTimesFindsTheUnitOfAFloatTimeField) {
  // A float field read as seconds that holds ns, us or ms offsets of a 0.1 s sweep.
  for (const double unit : {1e-9, 1e-6, 1e-3}) {
    RawCloud c;
    c.xyz.assign(3, {1, 0, 0});
    c.stamp = 50.0;
    c.time = {0.0, 0.05 / unit, 0.1 / unit};
    form::io::normalize_times(c);
    EXPECT_NEAR(c.stamp, 50.0, 1e-9) << unit;
    EXPECT_NEAR(c.time[1], 0.05, 1e-9) << unit;
    EXPECT_NEAR(c.time[2], 0.1, 1e-9) << unit;
  }
  // Absolute ns since the epoch in a float64: absolute seconds once rescaled.
  RawCloud abs;
  abs.xyz.assign(2, {1, 0, 0});
  abs.time = {1.7e18 + 2e7, 1.7e18 + 9e7};
  form::io::normalize_times(abs);
  EXPECT_NEAR(abs.stamp, 1.7e9 + 0.02, 1e-6);
  EXPECT_NEAR(abs.time[1], 0.07, 1e-6);
  // A dropped return (zero point) with a stray time does not count in the span.
  RawCloud dropped;
  dropped.xyz = {{1, 0, 0}, {0, 0, 0}, {0, 1, 0}};
  dropped.time = {0.0, 5000.0, 0.09};
  form::io::normalize_times(dropped);
  EXPECT_NEAR(dropped.time[2], 0.09, 1e-12);
}

// The fallback when a sweep has too few returns to see its firing step (column_binning.hpp).
TEST(Organize, InferColumns) {
  EXPECT_EQ(form::io::infer_columns(1024), 1024);
  EXPECT_EQ(form::io::infer_columns(1900), 2048);
  EXPECT_EQ(form::io::infer_columns(911), 1024);
  EXPECT_EQ(form::io::infer_columns(2170), 2304);
}

TEST(Organize, ErrorsNameTheOrigin) {
  RawCloud cloud;
  cloud.origin = "bad/cloud.pcd";
  cloud.xyz = {{1, 0, 0}, {0, 1, 0}};
  cloud.ring = {0};
  try {
    form::io::organize(cloud, {});
    FAIL() << "no error";
  } catch (const form::Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad/cloud.pcd"), std::string::npos);
  }
  cloud.ring = {0, 5};
  form::io::OrganizeOptions options;
  options.rows = 4;
  EXPECT_THROW(form::io::organize(cloud, options), form::Error);
  cloud.ring.clear();
  cloud.xyz = {{0, 0, 0}};
  EXPECT_THROW(form::io::organize(cloud, {}), form::Error);
  EXPECT_THROW(form::io::organize(RawCloud{}, {}), form::Error);
}

}  // namespace
