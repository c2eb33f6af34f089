// Feature extraction steps (Sec. III-A) on hand-computed cases: curvature (Eq. (1)),
// validity masks, sectors, planar and point selection, the normal of Eq. (2).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "form/curvature.hpp"
#include "form/feature_selection.hpp"
#include "form/normal_estimation.hpp"

namespace {

using form::Config;
using form::Scan;
using Eigen::Vector3d;
using Eigen::Vector3f;

Scan grid(int rows, int cols, const std::vector<Vector3f>& points) {
  Scan s;
  s.rows = rows;
  s.cols = cols;
  s.points = points;
  s.valid.assign(points.size(), 1);
  return s;
}

}  // namespace

TEST(Features, CurvatureMatchesEq1) {
  // p_c = (c, c^2, 0): p_{i+j} - 2 p_i + p_{i-j} = (0, 2 j^2, 0). With N = 2 the sum is
  // (0, 10, 0), so kappa = 10 / 2 = 5 and the planar score (N kappa)^2 = 100.
  std::vector<Vector3f> pts;
  for (int c = 0; c < 7; ++c) pts.emplace_back(float(c), float(c * c), 0.0f);
  const Scan s = grid(1, 7, pts);
  EXPECT_DOUBLE_EQ(form::curvature(s, 0, 3, 2), 5.0);
  EXPECT_DOUBLE_EQ(form::planar_score(s, 0, 3, 2), 100.0);
  // Straight line: zero.
  std::vector<Vector3f> line;
  for (int c = 0; c < 7; ++c) line.emplace_back(float(c), 2.0f, 1.0f);
  EXPECT_DOUBLE_EQ(form::curvature(grid(1, 7, line), 0, 3, 2), 0.0);
}

TEST(Features, PlanarScoreOverIntactPairs) {
  // The parabola above with column 5 lost: at column 3 only the pair (2, 4) is intact,
  // (0, 2, 0), scaled by N / pairs = 2 to (0, 4, 0): score 16. All intact: Eq. (1)'s 100.
  std::vector<Vector3f> pts;
  for (int c = 0; c < 7; ++c) pts.emplace_back(float(c), float(c * c), 0.0f);
  const Scan s = grid(1, 7, pts);
  const std::vector<std::uint8_t> all(7, 1), hole{1, 1, 1, 1, 1, 0, 1};
  EXPECT_EQ(form::planar_score(s, 0, 3, 2, all), form::planar_score(s, 0, 3, 2));
  EXPECT_DOUBLE_EQ(form::planar_score(s, 0, 3, 2, hole), 16.0);
  const std::vector<std::uint8_t> none{1, 0, 0, 1, 0, 0, 1};  // no intact pair: never planar
  EXPECT_EQ(form::planar_score(s, 0, 3, 2, none), std::numeric_limits<double>::infinity());
}

TEST(Features, ValidityMasks) {
  Config cfg;
  cfg.neighbor_points = 2;
  cfg.min_range = 1.0;
  cfg.max_range = 50.0;
  std::vector<Vector3f> pts;
  for (int c = 0; c < 20; ++c) pts.emplace_back(10.0f, float(c) * 0.1f, 0.0f);
  pts[3] = Vector3f(std::nanf(""), 0.0f, 0.0f);  // NaN but flagged valid
  pts[15] = Vector3f(0.5f, 0.0f, 0.0f);           // too close
  pts[17] = Vector3f(60.0f, 0.0f, 0.0f);          // too far
  Scan s = grid(1, 20, pts);
  s.valid[10] = 0;
  std::vector<std::uint8_t> usable(20), planar(20), point(20);
  cfg.max_invalid_neighbor_pairs = 0;  // the paper's rule
  form::compute_row_validity(s, 0, cfg, usable, planar, point);
  const std::vector<std::uint8_t> want_usable{1, 1, 1, 0, 1, 1, 1, 1, 1, 1, 0, 1, 1, 1, 1, 0, 1, 0, 1, 1};
  // Planar: columns 2..17 only, and nothing within +-2 of columns 3, 10, 15, 17.
  const std::vector<std::uint8_t> want_planar{0, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  const std::vector<std::uint8_t> want_point{0, 0, 1, 0, 1, 1, 1, 1, 1, 1, 0, 1, 1, 1, 1, 0, 1, 0, 0, 0};
  EXPECT_EQ(usable, want_usable);
  EXPECT_EQ(planar, want_planar);
  EXPECT_EQ(point, want_point);
  // One broken pair allowed: both row neighbours usable, the pair (c-2, c+2) may not be.
  // Column 5 (pair 3, 7), 8 (6, 10), 12 (10, 14) and 13 (11, 15) join; 4, 9, 11, 14 and 16
  // stay out (a neighbour unusable), as do the end columns.
  cfg.max_invalid_neighbor_pairs = 1;
  form::compute_row_validity(s, 0, cfg, usable, planar, point);
  const std::vector<std::uint8_t> want_one{0, 0, 0, 0, 0, 1, 1, 1, 1, 0, 0, 0, 1, 1, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(planar, want_one);
  EXPECT_EQ(point, want_point);
}

TEST(Features, SectorColumns) {
  EXPECT_EQ(form::sector_columns(1024, 6, 0).begin, 0);
  EXPECT_EQ(form::sector_columns(1024, 6, 0).end, 170);
  EXPECT_EQ(form::sector_columns(1024, 6, 4).begin, 680);
  EXPECT_EQ(form::sector_columns(1024, 6, 5).begin, 850);
  EXPECT_EQ(form::sector_columns(1024, 6, 5).end, 1024);  // remainder goes to the last
}

TEST(Features, PlanarSelectionSortsCapsAndSpaces) {
  // N = 3 blocks +-2. Scores: col 10 best, then 11 (blocked by 10), 13, 20; 14 ties
  // with 13 and loses on column, then is blocked by 13.
  auto keys = [] {
    return std::vector<std::uint64_t>{form::planar_key(0.5, 20), form::planar_key(0.1, 11),
                                      form::planar_key(0.0, 10), form::planar_key(0.3, 14),
                                      form::planar_key(0.3, 13)};
  };
  EXPECT_EQ(form::key_column(form::planar_key(0.25, 1234)), 1234);
  EXPECT_LT(form::planar_key(0.25, 1234), form::planar_key(0.5, 0));
  std::vector<std::uint64_t> k = keys();
  std::vector<std::uint8_t> blocked(40, 0);
  std::vector<int> out(5, -1);
  int n = form::select_planar_in_sector(k, 10, 3, blocked, out);
  ASSERT_EQ(n, 3);
  EXPECT_EQ(out[0], 10);
  EXPECT_EQ(out[1], 13);
  EXPECT_EQ(out[2], 20);
  EXPECT_EQ(blocked[8], 1);
  EXPECT_EQ(blocked[12], 1);
  EXPECT_EQ(blocked[7], 0);
  EXPECT_EQ(blocked[22], 1);
  EXPECT_EQ(blocked[23], 0);
  // Cap of 2.
  k = keys();
  std::fill(blocked.begin(), blocked.end(), 0);
  n = form::select_planar_in_sector(k, 2, 3, blocked, out);
  ASSERT_EQ(n, 2);
  EXPECT_EQ(out[0], 10);
  EXPECT_EQ(out[1], 13);
}

TEST(Features, UpstreamPointCountsMatchNotesTable) {
  // Upstream notes 2.13.1: N = 5, N_point = 3, 170-column sector.
  auto run = [](const std::vector<int>& eligible) {
    std::vector<std::uint8_t> blocked(200, 0);
    std::vector<int> out(eligible.size());
    const int n = form::select_points_upstream(eligible, 3, 5, blocked, out);
    out.resize(static_cast<size_t>(n));
    return out;
  };
  auto contiguous = [](int k) {
    std::vector<int> v(static_cast<size_t>(k));
    for (int i = 0; i < k; ++i) v[static_cast<size_t>(i)] = i;
    return v;
  };
  // 170 eligible: factor 57, pass 0 takes 0, 57, 114; then every pass whose first
  // column is unblocked adds it: 5, 10, ..., 50 (55 is blocked by 57).
  EXPECT_EQ(run(contiguous(170)), (std::vector<int>{0, 57, 114, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50}));
  EXPECT_EQ(run(contiguous(60)).size(), 6u);  // 0, 21, 42, 5, 10, 15
  EXPECT_EQ(run(contiguous(60)), (std::vector<int>{0, 21, 42, 5, 10, 15}));
  EXPECT_EQ(run(contiguous(30)), (std::vector<int>{0, 11, 22, 5}));
  EXPECT_EQ(run(contiguous(10)), (std::vector<int>{0, 8}));
  // 40 scattered columns 5 apart never block each other: factor 14, pass 0 takes 3,
  // passes 1..13 one each = 16 (the notes' "40 scattered" layout is unspecified).
  std::vector<int> spaced;
  for (int i = 0; i < 40; ++i) spaced.push_back(5 * i);
  std::vector<std::uint8_t> blocked(200, 0);
  std::vector<int> out(40);
  EXPECT_EQ(form::select_points_upstream(spaced, 3, 5, blocked, out), 16);
}

TEST(Features, EvenPointSelectionAtMostNPoint) {
  std::vector<int> eligible;
  for (int i = 0; i < 170; ++i) eligible.push_back(i);
  std::vector<std::uint8_t> blocked(170, 0);
  std::vector<int> out(3);
  ASSERT_EQ(form::select_points_even(eligible, 3, 5, blocked, out), 3);
  EXPECT_EQ(out, (std::vector<int>{0, 56, 113}));
  // Chunks whose columns are all blocked give nothing; spacing is respected.
  std::vector<int> tight{0, 1, 2, 3, 4, 5};
  std::fill(blocked.begin(), blocked.end(), 0);
  std::vector<int> out2(3);
  ASSERT_EQ(form::select_points_even(tight, 3, 5, blocked, out2), 2);  // 0, then 5
  EXPECT_EQ(out2[0], 0);
  EXPECT_EQ(out2[1], 5);
}

TEST(Features, NormalFromScatterPlaneAndLine) {
  const Vector3d f(0, 0, -2);
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  int count = 0;
  for (int i = -2; i <= 2; ++i) {
    for (int j = -1; j <= 1; ++j) {
      if (i == 0 && j == 0) continue;
      const Vector3d d(0.1 * i, 0.2 * j, 0.0);
      sigma += d * d.transpose();
      ++count;
    }
  }
  const auto n = form::normal_from_scatter(sigma, count, 5, f);
  ASSERT_TRUE(n.has_value());
  EXPECT_NEAR((*n - Vector3d::UnitZ()).norm(), 0.0, 1e-12);  // faces the sensor above
  EXPECT_FALSE(form::normal_from_scatter(sigma, 4, 5, f).has_value());  // too few
  // Collinear neighbourhood (with 1 mm wobble): no normal.
  Eigen::Matrix3d line = Eigen::Matrix3d::Zero();
  for (int i = 1; i <= 10; ++i) {
    const Vector3d d(0.1 * i, 1e-3 * ((i % 2) ? 1 : -1), 0.0);
    line += d * d.transpose();
  }
  EXPECT_FALSE(form::normal_from_scatter(line, 10, 5, f).has_value());
  // Isotropic blob (points on the three axes): l0 = l1 = l2, no dominant normal axis.
  Eigen::Matrix3d blob = Eigen::Matrix3d::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    for (const double s : {-0.2, 0.2}) {
      const Vector3d d = s * Vector3d::Unit(axis);
      blob += d * d.transpose();
    }
  }
  EXPECT_FALSE(form::normal_from_scatter(blob, 6, 5, f).has_value());
  // A flattened blob (z spread half of x and y): l1 = 4 l0 exactly is still rejected,
  // z spread 0.45 (l1 / l0 = 4.94) passes and gives the z axis.
  Eigen::Matrix3d flat = Eigen::Matrix3d::Zero();
  flat.diagonal() << 1.0, 1.0, 0.25;
  EXPECT_FALSE(form::normal_from_scatter(flat, 6, 5, f).has_value());
  flat(2, 2) = 0.45 * 0.45;
  const auto nz = form::normal_from_scatter(flat, 6, 5, f);
  ASSERT_TRUE(nz.has_value());
  EXPECT_NEAR(std::abs(nz->z()), 1.0, 1e-12);
}

namespace {
// Three scanlines 2 deg apart (a VLP-16's spacing) of 21 columns 0.2 deg apart, each point
// on the wall x = range(row) ahead of the sensor.
Scan three_rows(const std::array<double, 3>& range) {
  std::vector<Vector3f> pts;
  for (int r = 0; r < 3; ++r) {
    const double el = (r - 1) * 2.0 * std::numbers::pi / 180.0;
    for (int c = 0; c < 21; ++c) {
      const double az = (c - 10) * 0.2 * std::numbers::pi / 180.0;
      const double x = range[static_cast<size_t>(r)];
      pts.emplace_back(float(x), float(x * std::tan(az)), float(x * std::tan(el) / std::cos(az)));
    }
  }
  return grid(3, 21, pts);
}
}  // namespace

TEST(Features, NormalReachesTheAdjacentRowsOfASparseSensor) {
  // A wall 30 m away: its rows are 1.05 m apart, more than `radius` (1 m). Only the
  // default reach of 2 radius finds a normal.
  const Scan far = three_rows({30.0, 30.0, 30.0});
  const std::vector<std::uint8_t> usable(static_cast<size_t>(far.size()), 1);
  Config c;
  EXPECT_EQ(c.normal_adjacent_reach, 2.0);
  const auto n = form::estimate_normal(far, usable, 1, 10, c);
  ASSERT_TRUE(n.has_value());
  EXPECT_NEAR((*n - Vector3d(-1, 0, 0)).norm(), 0.0, 1e-3);  // faces the sensor
  c.normal_adjacent_reach = 1.0;  // within radius, as before
  EXPECT_FALSE(form::estimate_normal(far, usable, 1, 10, c).has_value());
  // 5 m away, with the other rows on a wall 3 m behind: beyond the reach, so they never join.
  const Scan step = three_rows({8.0, 5.0, 8.0});
  c.normal_adjacent_reach = 2.0;
  EXPECT_FALSE(form::estimate_normal(step, usable, 1, 10, c).has_value());
  // The near wall alone, its rows 0.17 m apart: a normal with either reach.
  const Scan near = three_rows({5.0, 5.0, 5.0});
  EXPECT_TRUE(form::estimate_normal(near, usable, 1, 10, c).has_value());
  c.normal_adjacent_reach = 1.0;
  EXPECT_TRUE(form::estimate_normal(near, usable, 1, 10, c).has_value());
}
