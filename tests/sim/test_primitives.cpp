// Ray casting against primitives and the scene grid, checked against hand-computed hits.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "form/error.hpp"

#include "form_sim/primitives.hpp"
#include "form_sim/scene.hpp"

namespace fs = form::sim;
using Eigen::Vector3d;

namespace {

constexpr double kPi = std::numbers::pi;

fs::Ray ray(const Vector3d& o, const Vector3d& d) { return {o, d.normalized()}; }

// Flat ground at height z over [-100, 100]^2 with 2 m cells.
fs::GroundGrid flat_ground(double z) {
  fs::GroundGrid g;
  g.origin = {-100.0, -100.0};
  g.cell = 2.0;
  g.nx = g.ny = 100;
  g.heights.assign(101 * 101, z);
  return g;
}

}  // namespace

TEST(Primitives, Plane) {
  // z = 2 plane, ray from origin at 45 deg up: hits at range 2 sqrt(2).
  EXPECT_NEAR(fs::intersect_plane(ray({0, 0, 0}, {1, 0, 1}), {0, 0, 1}, 2.0, 0.0, 100.0), 2.0 * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(fs::intersect_plane(ray({0, 0, 0}, {1, 0, 0}), {0, 0, 1}, 2.0, 0.0, 100.0), fs::kNoHit);  // parallel
  EXPECT_EQ(fs::intersect_plane(ray({0, 0, 0}, {0, 0, -1}), {0, 0, 1}, 2.0, 0.0, 100.0), fs::kNoHit);  // behind
}

TEST(Primitives, AxisAlignedBox) {
  const fs::Primitive box = fs::make_box({10, 0, 0}, {1, 2, 3});
  EXPECT_NEAR(fs::intersect(box, ray({0, 0, 0}, {1, 0, 0}), 0.0, 100.0), 9.0, 1e-12);
  // Direction (9, 1, 0) reaches the face x = 9 at y = 1 (inside it): range sqrt(82).
  // Direction (3, 1, 0) reaches x = 9 at y = 3 > 2: it passes beside the box.
  EXPECT_NEAR(fs::intersect(box, ray({0, 0, 0}, {9, 1, 0}), 0.0, 100.0), std::sqrt(81.0 + 1.0), 1e-12);
  EXPECT_EQ(fs::intersect(box, ray({0, 0, 0}, {3, 1, 0}), 0.0, 100.0), fs::kNoHit);
  EXPECT_EQ(fs::intersect(box, ray({0, 0, 0}, {1, 0, 0}), 0.0, 8.5), fs::kNoHit);  // beyond tmax
  // From inside, the exit face.
  EXPECT_NEAR(fs::intersect(box, ray({10, 0, 0}, {0, 0, 1}), 0.0, 100.0), 3.0, 1e-12);
}

TEST(Primitives, YawedBox) {
  // A 2 x 2 x 2 cube at (5, 0, 0) turned 45 deg: its corner points at the origin, at x = 5 - sqrt(2).
  const fs::Primitive box = fs::make_box({5, 0, 0}, {1, 1, 1}, kPi / 4);
  EXPECT_NEAR(fs::intersect(box, ray({0, 0, 0}, {1, 0, 0}), 0.0, 100.0), 5.0 - std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(fs::signed_distance(box, {5.0 - std::sqrt(2.0), 0, 0}), 0.0, 1e-12);
  EXPECT_NEAR(fs::signed_distance(box, {5, 0, 3}), 2.0, 1e-12);
  EXPECT_NEAR(fs::signed_distance(box, {5, 0, 0}), -1.0, 1e-12);
}

TEST(Primitives, Cylinder) {
  // Vertical cylinder radius 1 at (5, 0), z in [0, 4].
  const fs::Primitive cyl = fs::make_cylinder(5, 0, 0, 4, 1.0);
  EXPECT_NEAR(fs::intersect(cyl, ray({0, 0, 1}, {1, 0, 0}), 0.0, 100.0), 4.0, 1e-12);
  // Offset chord: y = 0.6 -> hits at x = 5 - 0.8.
  EXPECT_NEAR(fs::intersect(cyl, ray({0, 0.6, 1}, {1, 0, 0}), 0.0, 100.0), 4.2, 1e-12);
  // Over the top misses; from above onto the cap hits at the cap.
  EXPECT_EQ(fs::intersect(cyl, ray({0, 0, 5}, {1, 0, 0}), 0.0, 100.0), fs::kNoHit);
  EXPECT_NEAR(fs::intersect(cyl, ray({5, 0.5, 10}, {0, 0, -1}), 0.0, 100.0), 6.0, 1e-12);
  // Slanted ray from (0, 0, 5) reaching the side x = 4 at z = 3.5.
  const fs::Ray slanted = ray({0, 0, 5}, {4, 0, -1.5});
  EXPECT_NEAR(fs::intersect(cyl, slanted, 0.0, 100.0), std::sqrt(18.25), 1e-12);
  EXPECT_NEAR(fs::signed_distance(cyl, {5, 3, 2}), 2.0, 1e-12);
  EXPECT_NEAR(fs::signed_distance(cyl, {5, 0, 6}), 2.0, 1e-12);
}

TEST(Primitives, SphereAndEllipsoid) {
  const fs::Primitive sphere = fs::make_sphere({0, 10, 0}, 2.0);
  EXPECT_NEAR(fs::intersect(sphere, ray({0, 0, 0}, {0, 1, 0}), 0.0, 100.0), 8.0, 1e-12);
  // Chord at lateral offset 1.2: enters at 10 - sqrt(4 - 1.44) = 10 - 1.6.
  EXPECT_NEAR(fs::intersect(sphere, ray({1.2, 0, 0}, {0, 1, 0}), 0.0, 100.0), 8.4, 1e-12);
  EXPECT_EQ(fs::intersect(sphere, ray({2.1, 0, 0}, {0, 1, 0}), 0.0, 100.0), fs::kNoHit);
  // Far away: still exact (stable formula).
  const fs::Primitive far = fs::make_sphere({1000, 0, 0}, 0.5);
  EXPECT_NEAR(fs::intersect(far, ray({0, 0, 0}, {1, 0, 0}), 0.0, 2000.0), 999.5, 1e-9);
  // Ellipsoid radii (4, 1, 2) at (10, 0, 0): along x the near surface is at 6, along z from below at -2.
  const fs::Primitive ell = fs::make_ellipsoid({10, 0, 0}, {4, 1, 2});
  EXPECT_NEAR(fs::intersect(ell, ray({0, 0, 0}, {1, 0, 0}), 0.0, 100.0), 6.0, 1e-12);
  EXPECT_NEAR(fs::intersect(ell, ray({10, 0, -5}, {0, 0, 1}), 0.0, 100.0), 3.0, 1e-12);
  // Yawed 90 deg: the long axis is along y now.
  const fs::Primitive turned = fs::make_ellipsoid({10, 0, 0}, {4, 1, 2}, kPi / 2);
  EXPECT_NEAR(fs::intersect(turned, ray({0, 0, 0}, {1, 0, 0}), 0.0, 100.0), 9.0, 1e-12);
  EXPECT_NEAR(fs::signed_distance(turned, {9, 0, 0}), 0.0, 1e-12);
  EXPECT_LT(fs::signed_distance(turned, {10, 3, 0}), 0.0);
}

TEST(Primitives, FootprintAndBounds) {
  const fs::Primitive box = fs::make_box({0, 0, 0}, {2, 1, 5}, kPi / 2);
  EXPECT_NEAR(fs::footprint_distance(box, {0, 5}), 3.0, 1e-12);  // long side now along y
  EXPECT_NEAR(fs::footprint_distance(box, {4, 0}), 3.0, 1e-12);
  const fs::Bounds b = fs::bounds(box);
  EXPECT_NEAR(b.hi.x(), 1.0, 1e-12);
  EXPECT_NEAR(b.hi.y(), 2.0, 1e-12);
  EXPECT_NEAR(b.hi.z(), 5.0, 1e-12);
}

TEST(Scene, GridRaycastMatchesBruteForce) {
  // Ground at z = -1.5 plus a few solids; the grid walk must return exactly the nearest hit.
  std::vector<fs::Primitive> solids = {fs::make_box({10, 0, 0}, {1, 3, 4}), fs::make_cylinder(-6, 4, -2, 6, 0.5),
                                       fs::make_sphere({0, -12, 1}, 2), fs::make_ellipsoid({-20, -20, 2}, {5, 2, 3}, 0.4),
                                       fs::make_box({30, 30, 0}, {10, 0.2, 8}, 0.3)};
  const fs::Scene scene(flat_ground(-1.5), solids);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const double az = 2.0 * kPi * i / 2000.0, el = (i % 37 - 25) * kPi / 180.0;
    const fs::Ray r{{0.1, 0.2, 0.0}, {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)}};
    double brute = fs::intersect_plane(r, {0, 0, 1}, -1.5, 0.0, 60.0);
    for (const fs::Primitive& p : solids) brute = std::min(brute, fs::intersect(p, r, 0.0, 60.0));
    const double grid = scene.raycast(r, 0.0, 60.0);
    if (brute == fs::kNoHit) {
      EXPECT_EQ(grid, fs::kNoHit) << i;
    } else {
      ++hits;
      EXPECT_NEAR(grid, brute, 1e-9) << i;
    }
  }
  EXPECT_GT(hits, 1000);
  // Straight down onto the ground; horizontal into the box face; up into the sky.
  EXPECT_NEAR(scene.raycast({{3, 3, 0}, {0, 0, -1}}, 0.0, 60.0), 1.5, 1e-12);
  EXPECT_NEAR(scene.raycast({{0, 0, 0}, {1, 0, 0}}, 0.0, 60.0), 9.0, 1e-12);
  EXPECT_EQ(scene.raycast({{0, 0, 0}, {0, 0, 1}}, 0.0, 60.0), fs::kNoHit);
  EXPECT_NEAR(scene.surface_distance({9, 0, 0}), 0.0, 1e-12);
  EXPECT_NEAR(scene.surface_distance({5, 5, -1.5}), 0.0, 1e-12);
  EXPECT_FALSE(scene.is_free({10, 0, 0}));
  EXPECT_FALSE(scene.is_free({3, 3, -2}));
  EXPECT_TRUE(scene.is_free({3, 3, 0}));
}

TEST(Scene, SlopedGroundIsExact) {
  // Ground plane z = 0.1 x - 2 sampled on the grid: the triangles reproduce it exactly.
  fs::GroundGrid g = flat_ground(0.0);
  for (int iy = 0; iy <= g.ny; ++iy)
    for (int ix = 0; ix <= g.nx; ++ix) g.heights[static_cast<size_t>(iy * 101 + ix)] = 0.1 * (g.origin.x() + 2.0 * ix) - 2.0;
  const fs::Scene scene(g, {});
  for (int i = 0; i < 360; ++i) {
    const double az = i * kPi / 180.0, el = -0.2;
    const fs::Ray r{{0, 0, 0}, {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)}};
    // Plane 0.1 x - z = 2.
    const double expected = fs::intersect_plane(r, {0.1, 0, -1}, 2.0, 0.0, 45.0);
    const double got = scene.raycast(r, 0.0, 45.0);
    if (expected == fs::kNoHit) {
      EXPECT_EQ(got, fs::kNoHit);
    } else {
      EXPECT_NEAR(got, expected, 1e-9);
    }
  }
  EXPECT_THROW(fs::Scene(fs::GroundGrid{}, {}), form::Error);
}
