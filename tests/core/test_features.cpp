// extract_features() (Sec. III-A) on small hand-built scans and on analytically
// ray-cast organized scans (ground, walls, a vertical cylinder).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "form/curvature.hpp"
#include "form/error.hpp"
#include "form/features.hpp"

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

// --- Analytic scene: sensor 2 m above the ground (z = -2), walls x = +-20 and
// y = +-15, a vertical cylinder of radius 1.5 m at (8, 3). ---
enum Surface { kGround = 0, kWall = 1, kCylinder = 2 };
struct Hit {
  Vector3d p;
  Vector3d n;  // towards the sensor
  int surface;
  int id;  // distinguishes walls
};
const Eigen::Vector2d kCylCentre(8.0, 3.0);
constexpr double kCylRadius = 1.5;

Hit cast(const Vector3d& d) {
  Hit best{Vector3d::Zero(), Vector3d::Zero(), -1, -1};
  double t_best = std::numeric_limits<double>::infinity();
  auto consider = [&](double t, const Vector3d& n, int surface, int id) {
    if (t > 0 && t < t_best) {
      t_best = t;
      best = {t * d, n, surface, id};
    }
  };
  if (d.z() < 0) consider(-2.0 / d.z(), Vector3d::UnitZ(), kGround, 0);
  if (d.x() > 0) consider(20.0 / d.x(), -Vector3d::UnitX(), kWall, 1);
  if (d.x() < 0) consider(-20.0 / d.x(), Vector3d::UnitX(), kWall, 2);
  if (d.y() > 0) consider(15.0 / d.y(), -Vector3d::UnitY(), kWall, 3);
  if (d.y() < 0) consider(-15.0 / d.y(), Vector3d::UnitY(), kWall, 4);
  // Cylinder: |o + t d_xy - c|^2 = R^2 with o = 0.
  const Eigen::Vector2d dxy = d.head<2>();
  const double a = dxy.squaredNorm();
  const double b = -2.0 * dxy.dot(kCylCentre);
  const double c = kCylCentre.squaredNorm() - kCylRadius * kCylRadius;
  const double disc = b * b - 4 * a * c;
  if (a > 0 && disc >= 0) {
    const double t = (-b - std::sqrt(disc)) / (2 * a);
    const Eigen::Vector2d radial = (t * dxy - kCylCentre).normalized();
    consider(t, Vector3d(radial.x(), radial.y(), 0.0), kCylinder, 5);
  }
  return best;
}

struct Scene {
  Scan scan;
  std::vector<Hit> hits;
};

Scene make_scene(int rows, int cols) {
  Scene scene;
  std::vector<Vector3f> pts;
  pts.reserve(static_cast<size_t>(rows) * cols);
  for (int r = 0; r < rows; ++r) {
    const double elev = (-22.5 + 45.0 * r / (rows - 1)) * std::numbers::pi / 180.0;
    for (int c = 0; c < cols; ++c) {
      const double az = -std::numbers::pi + 2.0 * std::numbers::pi * (c + 0.5) / cols;
      const Vector3d d(std::cos(elev) * std::cos(az), std::cos(elev) * std::sin(az), std::sin(elev));
      const Hit h = cast(d);
      scene.hits.push_back(h);
      pts.push_back(h.p.cast<float>());
    }
  }
  scene.scan = grid(rows, cols, pts);
  return scene;
}

double angle_deg(const Vector3d& a, const Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

// True when the cells a normal can draw on (own row +-N, adjacent rows within
// +-(search window + N)) all lie on the same surface as (r, c), and both adjacent rows exist. On the
// first and last rows the f-centred scatter of Eq. (2) is one-sided, which tilts
// cylinder normals by a few degrees (a property of the method, not tested here).
bool interior(const Scene& s, int r, int c, int n) {
  if (r == 0 || r == s.scan.rows - 1) return false;
  const int id = s.hits[static_cast<size_t>(s.scan.index(r, c))].id;
  for (int dr = -1; dr <= 1; ++dr) {
    const int rr = r + dr;
    if (rr < 0 || rr >= s.scan.rows) continue;
    const int w = dr == 0 ? n : Config{}.normal_search_columns + n;
    for (int cc = std::max(0, c - w); cc <= std::min(s.scan.cols - 1, c + w); ++cc) {
      if (s.hits[static_cast<size_t>(s.scan.index(rr, cc))].id != id) return false;
    }
  }
  return true;
}

}  // namespace

TEST(Features, PlanarThresholdOnUnnormalisedSquaredCurvature) {
  // Rows of a parabola y = a c^2 (score at any column = (2 a sum j^2)^2 = (110 a)^2
  // for N = 5) next to a flat row 0.1 m above: with a = 0.01 the score is 1.21, above
  // delta_planar = 1 (no planar feature); with a = 0.005 it is 0.3025 (planar).
  for (const double a : {0.01, 0.005}) {
    std::vector<Vector3f> pts;
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 40; ++c) {
        const double x = 0.05 * (c - 20);
        pts.emplace_back(5.0f, float(x), float(0.1 * r + a * (c - 20) * (c - 20)));
      }
    }
    Config cfg;
    cfg.num_sectors = 1;
    cfg.radius = 10.0;
    const Scan s = grid(2, 40, pts);
    EXPECT_NEAR(form::planar_score(s, 0, 20, 5), 110.0 * a * 110.0 * a, 1e-6);  // float input
    const form::Features f = form::extract_features(s, cfg);
    if (a > 0.009) {
      EXPECT_TRUE(f.planar_points.empty());
    } else {
      EXPECT_FALSE(f.planar_points.empty());
    }
  }
}

TEST(Features, LineLikeScanNeighbourhoodRejected) {
  // Three identical rows along a straight line: curvature 0 everywhere, but every
  // neighbourhood is collinear, so no planar feature survives. The blocked
  // candidates leave room only for point features between them.
  std::vector<Vector3f> pts;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 60; ++c) pts.emplace_back(5.0f, -1.5f + 0.05f * c, 0.0f);
  }
  const Scan s = grid(3, 60, pts);
  Config cfg;
  cfg.num_sectors = 1;
  const form::Features f = form::extract_features(s, cfg);
  EXPECT_TRUE(f.planar_points.empty());
  cfg.point_feats_per_sector = 0;
  EXPECT_EQ(form::extract_features(s, cfg).size(), 0u);
}

TEST(Features, AdjacentRowBeyondRadiusGivesNoNormal) {
  // Row 1 is the same plane patch 5 m further away: no adjacent point within radius.
  std::vector<Vector3f> pts;
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 40; ++c) pts.emplace_back(5.0f + 5.0f * r, -1.0f + 0.05f * c, 0.0f);
  }
  Config cfg;
  cfg.num_sectors = 1;
  EXPECT_TRUE(form::extract_features(grid(2, 40, pts), cfg).planar_points.empty());
  // Same geometry with rows 0.1 m apart in z: normals exist and point along -x.
  pts.clear();
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 40; ++c) pts.emplace_back(5.0f, -1.0f + 0.05f * c, 0.1f * r);
  }
  const form::Features f = form::extract_features(grid(2, 40, pts), cfg);
  ASSERT_FALSE(f.planar_points.empty());
  for (const auto& n : f.planar_normals) EXPECT_LT(angle_deg(n, -Vector3d::UnitX()), 1e-3);
}

TEST(Features, NormalsOnPlanesAndCylinder) {
  const Scene scene = make_scene(64, 2048);
  const Config cfg;
  const form::Features f = form::extract_features(scene.scan, cfg);
  ASSERT_GT(f.planar_points.size(), 1000u);
  ASSERT_EQ(f.planar_normals.size(), f.planar_points.size());
  int checked[3] = {0, 0, 0};
  int num_interior = 0;
  for (size_t i = 0; i < f.planar_points.size(); ++i) {
    const int idx = f.planar_index[i];
    EXPECT_NEAR(f.planar_normals[i].norm(), 1.0, 1e-9);
    EXPECT_LT(f.planar_normals[i].dot(f.planar_points[i]), 0.0);  // faces the sensor
    if (!interior(scene, idx / 2048, idx % 2048, cfg.neighbor_points)) continue;
    ++num_interior;
    const Hit& h = scene.hits[static_cast<size_t>(idx)];
    EXPECT_LT(angle_deg(f.planar_normals[i], h.n), 2.0) << "surface " << h.surface << " index " << idx;
    ++checked[h.surface];
  }
  EXPECT_GT(num_interior, static_cast<int>(0.8 * static_cast<double>(f.planar_points.size())));
  EXPECT_GT(checked[kGround], 100);
  EXPECT_GT(checked[kWall], 1000);
  EXPECT_GT(checked[kCylinder], 20);
}

TEST(Features, NothingOnOrNearInvalidPoints) {
  Scene scene = make_scene(32, 1024);
  Scan& s = scene.scan;
  // Every 37th cell: cycle through flagged-invalid, NaN, too close, too far.
  for (int i = 0; i < s.size(); i += 37) {
    switch ((i / 37) % 4) {
      case 0: s.valid[static_cast<size_t>(i)] = 0; break;
      case 1: s.points[static_cast<size_t>(i)] = Vector3f::Constant(std::nanf("")); break;
      case 2: s.points[static_cast<size_t>(i)] = Vector3f(0.3f, 0.0f, 0.0f); break;
      default: s.points[static_cast<size_t>(i)] = Vector3f(200.0f, 0.0f, 0.0f); break;
    }
  }
  // Two fully invalid rows must not crash anything.
  for (int c = 0; c < s.cols; ++c) {
    s.valid[static_cast<size_t>(s.index(5, c))] = 0;
    s.points[static_cast<size_t>(s.index(6, c))] = Vector3f::Constant(std::nanf(""));
  }
  auto bad = [&](int idx) { return idx % 37 == 0 || idx / s.cols == 5 || idx / s.cols == 6; };
  // The paper's rule (no unusable cell within +-N) and the default (one broken pair of
  // neighbours, never the nearest), which has to take planar features beside dropouts.
  for (const int max_broken : {0, 1}) {
    Config cfg;
    cfg.max_invalid_neighbor_pairs = max_broken;
    const int n = cfg.neighbor_points;
    const form::Features f = form::extract_features(s, cfg);
    ASSERT_GT(f.planar_points.size(), 100u);
    ASSERT_GT(f.point_points.size(), 100u);
    int beside_dropout = 0;
    for (const int idx : f.planar_index) {
      const int c = idx % s.cols;
      ASSERT_GE(c, n);
      ASSERT_LT(c, s.cols - n);
      for (int d = -1; d <= 1; ++d) ASSERT_FALSE(bad(idx + d)) << "planar " << idx << " beside bad " << idx + d;
      int broken = 0;
      for (int j = 2; j <= n; ++j) broken += (bad(idx - j) || bad(idx + j)) ? 1 : 0;
      ASSERT_LE(broken, max_broken) << "planar " << idx;
      beside_dropout += broken > 0 ? 1 : 0;
    }
    if (max_broken > 0) {
      EXPECT_GT(beside_dropout, 20);
    }
    for (const int idx : f.point_index) {
      const int c = idx % s.cols;
      ASSERT_GE(c, n);
      ASSERT_LT(c, s.cols - n);
      ASSERT_FALSE(bad(idx)) << "point feature on bad cell " << idx;
    }
    for (const auto& p : f.point_points) ASSERT_TRUE(p.allFinite());
    for (const auto& p : f.planar_normals) ASSERT_TRUE(p.allFinite());
  }
}

TEST(Features, SectorCapSpacingAndOrder) {
  const Scene scene = make_scene(16, 2048);
  Config cfg;
  cfg.planar_feats_per_sector = 20;  // small enough to bind on 341-column sectors
  const form::Features f = form::extract_features(scene.scan, cfg);
  const int cols = scene.scan.cols;
  std::vector<int> per_sector(static_cast<size_t>(16 * cfg.num_sectors), 0);
  bool cap_reached = false;
  for (const int idx : f.planar_index) {
    const int c = idx % cols;
    const int sector = std::min(c / (cols / cfg.num_sectors), cfg.num_sectors - 1);
    int& k = per_sector[static_cast<size_t>((idx / cols) * cfg.num_sectors + sector)];
    ++k;
    cap_reached = cap_reached || k == cfg.planar_feats_per_sector;
  }
  for (const int k : per_sector) EXPECT_LE(k, cfg.planar_feats_per_sector);
  EXPECT_TRUE(cap_reached);
  // Indices strictly increasing (row then column order) and matching the points.
  for (size_t i = 1; i < f.planar_index.size(); ++i) ASSERT_LT(f.planar_index[i - 1], f.planar_index[i]);
  for (size_t i = 1; i < f.point_index.size(); ++i) ASSERT_LT(f.point_index[i - 1], f.point_index[i]);
  for (size_t i = 0; i < f.point_index.size(); ++i) {
    ASSERT_EQ(f.point_points[i], scene.scan.points[static_cast<size_t>(f.point_index[i])].cast<double>());
  }
  // Any two features (of either type) on a row are at least N columns apart.
  std::vector<int> all(f.planar_index);
  all.insert(all.end(), f.point_index.begin(), f.point_index.end());
  std::sort(all.begin(), all.end());
  for (size_t i = 1; i < all.size(); ++i) {
    if (all[i] / cols == all[i - 1] / cols) {
      ASSERT_GE(all[i] - all[i - 1], cfg.neighbor_points);
    }
  }
}

TEST(Features, PointModesOnRoughRows) {
  // Zig-zag rows: curvature far above threshold everywhere, so no planar feature and
  // every column from N to cols-N is eligible for points. 1020 columns = 6 x 170.
  std::vector<Vector3f> pts;
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 1020; ++c) pts.emplace_back(10.0f + ((c % 2) ? 2.0f : 0.0f), 0.01f * c, 0.2f * r);
  }
  const Scan s = grid(2, 1020, pts);
  Config cfg;
  cfg.upstream_point_selection = true;
  const form::Features up = form::extract_features(s, cfg);
  EXPECT_TRUE(up.planar_points.empty());
  // Sectors 1..4 have 170 contiguous eligible columns: 13 each (notes' table).
  for (int r = 0; r < 2; ++r) {
    for (int sector = 1; sector <= 4; ++sector) {
      int k = 0;
      for (const int idx : up.point_index) k += (idx / 1020 == r && (idx % 1020) / 170 == sector) ? 1 : 0;
      EXPECT_EQ(k, 13) << "row " << r << " sector " << sector;
    }
  }
  cfg.upstream_point_selection = false;
  const form::Features even = form::extract_features(s, cfg);
  EXPECT_EQ(even.point_points.size(), 2u * 6u * 3u);
  cfg.point_feats_per_sector = 0;
  EXPECT_EQ(form::extract_features(s, cfg).size(), 0u);
}

TEST(Features, PlanarOnlyAblation) {
  const Scene scene = make_scene(16, 1024);
  Config cfg;
  const form::Features base = form::extract_features(scene.scan, cfg);
  cfg.point_feats_per_sector = 0;
  const form::Features planar_only = form::extract_features(scene.scan, cfg);
  EXPECT_GT(base.point_points.size(), 0u);
  EXPECT_TRUE(planar_only.point_points.empty());
  EXPECT_TRUE(planar_only.point_index.empty());
  EXPECT_EQ(planar_only.planar_index, base.planar_index);  // points never affect planar
}

TEST(Features, DeterministicAcrossRuns) {
  const Scene scene = make_scene(32, 1024);
  const Config cfg;
  const form::Features a = form::extract_features(scene.scan, cfg);
  const form::Features b = form::extract_features(scene.scan, cfg);
  EXPECT_EQ(a.planar_index, b.planar_index);
  EXPECT_EQ(a.point_index, b.point_index);
  EXPECT_EQ(a.planar_normals, b.planar_normals);
}

TEST(Features, SingleRowGivesPointFeaturesOnly) {
  const Scene scene = make_scene(2, 1024);
  Scan one = scene.scan;
  one.rows = 1;
  one.points.resize(1024);
  one.valid.resize(1024);
  Config cfg;
  cfg.upstream_point_selection = true;
  const form::Features f = form::extract_features(one, cfg);
  EXPECT_TRUE(f.planar_points.empty());
  // Planar selection is skipped, so every sector gets the same as a rough row:
  // sectors 1..4 (170 contiguous columns each) give 13 points as in the notes' table.
  int k = 0;
  for (const int idx : f.point_index) k += (idx / 170 == 2) ? 1 : 0;
  EXPECT_EQ(k, 13);
}

TEST(Features, BadInputThrows) {
  const Scene scene = make_scene(4, 64);
  Config cfg;
  cfg.neighbor_points = 0;
  EXPECT_THROW(form::extract_features(scene.scan, cfg), form::Error);
  cfg = Config{};
  cfg.radius = -1.0;
  EXPECT_THROW(form::extract_features(scene.scan, cfg), form::Error);
  cfg = Config{};
  cfg.neighbor_points = 40;  // needs 81 columns, the scan has 64
  EXPECT_THROW(form::extract_features(scene.scan, cfg), form::Error);
  Scan broken = scene.scan;
  broken.valid.pop_back();
  EXPECT_THROW(form::extract_features(broken, Config{}), form::Error);
  Scan empty;
  EXPECT_THROW(form::extract_features(empty, Config{}), form::Error);
}
