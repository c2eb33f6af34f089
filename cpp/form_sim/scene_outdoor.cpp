// Outdoor scenes, populated along the motion's path (see scene_builder.hpp).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "form_sim/scene_builder.hpp"

namespace form::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// Random point within `band` metres of the path (either side), beyond `min_lateral`.
Eigen::Vector2d near_path(const SceneBuilder& b, Rng& rng, double min_lateral, double band, double* s_out = nullptr) {
  const double s = rng.uniform(b.populate_begin(), b.populate_end());
  if (s_out) *s_out = s;
  return b.at(s, rng.sign() * rng.uniform(min_lateral, band));
}

// Expected count of things at `per_km2` density in the band around the populated path.
int count_for(const SceneBuilder& b, double band, double per_1000m2) {
  return static_cast<int>((b.populate_end() - b.populate_begin()) * 2.0 * band / 1000.0 * per_1000m2);
}

}  // namespace

void populate_urban(SceneBuilder& b, Rng& rng) {
  const double s0 = b.populate_begin(), s1 = b.populate_end();
  for (const double side : {1.0, -1.0}) {
    // Street-front buildings, irregular gaps and setbacks.
    for (double s = s0 + rng.uniform(0.0, 10.0); s < s1;) {
      const double front = rng.uniform(8.0, 30.0), depth = rng.uniform(8.0, 20.0);
      const double setback = rng.uniform(8.0, 13.0);
      const double sc = s + 0.5 * front;
      b.add(make_building(b, b.at(sc, side * (setback + 0.5 * depth)), b.heading(sc) + rng.uniform(-0.05, 0.05),
                          front, depth, rng.uniform(5.0, 25.0), rng, -side));
      s += front + rng.uniform(1.0, 12.0);
    }
    // Parked cars along the kerb.
    for (double s = s0 + rng.uniform(0.0, 10.0); s < s1; s += rng.uniform(5.5, 25.0)) {
      if (rng.bernoulli(0.65)) b.add(make_car(b, b.at(s, side * rng.uniform(3.6, 4.2)), b.heading(s) + rng.uniform(-0.06, 0.06)));
    }
    // Lamp posts leaning over the street, trees on the sidewalk.
    for (double s = s0 + rng.uniform(0.0, 20.0); s < s1; s += rng.uniform(15.0, 35.0)) {
      b.add(make_lamp_post(b, b.at(s, side * rng.uniform(5.3, 5.8)), b.heading(s) - side * 0.5 * kPi, rng.uniform(5.0, 8.0)));
    }
    for (double s = s0 + rng.uniform(0.0, 15.0); s < s1; s += rng.uniform(6.0, 25.0)) {
      b.add(make_tree(b, b.at(s, side * rng.uniform(6.3, 7.3)), rng.uniform(0.15, 0.3), rng.uniform(2.5, 4.0),
                      rng.uniform(1.3, 2.3), rng));
    }
  }
  // Blocks behind the street front, seen through the gaps.
  const double band = std::min(90.0, b.region().reach);
  for (int i = 0, n = count_for(b, band, 0.6); i < n; ++i) {
    double s = 0.0;
    const Eigen::Vector2d c = near_path(b, rng, 30.0, band, &s);
    const double yaw = b.heading(s) + (rng.bernoulli(0.7) ? 0.0 : rng.uniform(-0.5, 0.5));
    b.add(make_building(b, c, yaw, rng.uniform(10.0, 40.0), rng.uniform(10.0, 30.0), rng.uniform(5.0, 30.0), rng));
  }
}

void populate_campus(SceneBuilder& b, Rng& rng) {
  const double band = std::min(80.0, b.region().reach);
  // A few large buildings at a distance, open lawns in between.
  for (int i = 0, n = count_for(b, band, 0.15); i < n; ++i) {
    double s = 0.0;
    const Eigen::Vector2d c = near_path(b, rng, 20.0, band, &s);
    b.add(make_building(b, c, b.heading(s) + rng.uniform(-0.3, 0.3), rng.uniform(20.0, 60.0), rng.uniform(15.0, 30.0),
                        rng.uniform(8.0, 20.0), rng));
  }
  // Low walls and hedges along and across the paths.
  for (int i = 0, n = count_for(b, 40.0, 1.0); i < n; ++i) {
    double s = 0.0;
    const Eigen::Vector2d c = near_path(b, rng, 3.0, 40.0, &s);
    const double yaw = b.heading(s) + (rng.bernoulli(0.5) ? 0.0 : 0.5 * kPi) + rng.uniform(-0.2, 0.2);
    b.add(make_wall(b, c, yaw, rng.uniform(5.0, 30.0), rng.uniform(0.8, 2.5), rng.uniform(0.25, 0.6)));
  }
  // Groups of trees.
  for (int i = 0, n = count_for(b, band, 0.5); i < n; ++i) {
    const Eigen::Vector2d c = near_path(b, rng, 3.0, band);
    for (int k = 0, m = rng.uniform_int(2, 8); k < m; ++k) {
      const Eigen::Vector2d xy = c + Eigen::Vector2d(rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0));
      b.add(make_tree(b, xy, rng.uniform(0.15, 0.4), rng.uniform(2.0, 5.0), rng.uniform(1.5, 3.5), rng));
    }
  }
  // Benches and lamp posts beside the path.
  for (double s = b.populate_begin(); s < b.populate_end(); s += rng.uniform(10.0, 40.0)) {
    const double side = rng.sign();
    if (rng.bernoulli(0.6)) {
      b.add(make_bench(b, b.at(s, side * rng.uniform(1.8, 3.0)), b.heading(s) + (side > 0 ? kPi : 0.0)));
    } else {
      b.add(make_lamp_post(b, b.at(s, side * rng.uniform(1.5, 3.0)), b.heading(s) - side * 0.5 * kPi, rng.uniform(3.5, 5.0)));
    }
  }
}

void populate_forest(SceneBuilder& b, Rng& rng) {
  const double band = std::min(70.0, b.region().reach);
  // Trees of all sizes (trunks dominate what a LiDAR sees below the canopy).
  for (int i = 0, n = count_for(b, band, 30.0); i < n; ++i) {
    const Eigen::Vector2d xy = near_path(b, rng, 0.0, band);
    const double h = rng.uniform(4.0, 14.0);
    b.add(make_tree(b, xy, rng.uniform(0.08, 0.4), h, rng.uniform(1.5, 3.5), rng));
  }
  // Undergrowth, rocks and fallen logs.
  for (int i = 0, n = count_for(b, band, 15.0); i < n; ++i) {
    const Eigen::Vector2d xy = near_path(b, rng, 0.0, band);
    const double r = rng.uniform(0.3, 1.2);
    const double g = b.ground(xy);
    b.add({make_ellipsoid({xy.x(), xy.y(), g + 0.3 * r}, {r * rng.uniform(0.8, 1.5), r, r * rng.uniform(0.5, 0.9)},
                          rng.uniform(0.0, kPi))});
  }
  for (int i = 0, n = count_for(b, band, 4.0); i < n; ++i) {
    const Eigen::Vector2d xy = near_path(b, rng, 0.0, band);
    const double r = rng.uniform(0.3, 1.0);
    b.add({make_sphere({xy.x(), xy.y(), b.ground(xy) - 0.3 * r}, r)});
  }
  for (int i = 0, n = count_for(b, band, 3.0); i < n; ++i) {
    const Eigen::Vector2d xy = near_path(b, rng, 0.0, band);
    const double r = rng.uniform(0.15, 0.3);
    const double g = b.lowest_ground(xy, 3.0, r, 0.0);
    b.add({make_box({xy.x(), xy.y(), g + 0.6 * r}, {rng.uniform(2.0, 5.0), r, r}, rng.uniform(0.0, kPi))});
  }
}

}  // namespace form::sim
