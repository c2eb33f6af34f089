#pragma once
// A small analytic scene ray-cast in the tests: a street with ground, building faces
// with setbacks, boxes and poles, seen by a 32-beam spinning sensor.
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "form/lie.hpp"
#include "form/scan.hpp"

namespace form::test {

struct Box {
  Eigen::Vector3d lo, hi;
};
struct Pole {
  Eigen::Vector2d c;
  double r, h;
};

struct StreetScene {
  std::vector<Box> boxes;
  std::vector<Pole> poles;

  explicit StreetScene(unsigned seed = 1) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    // Buildings on both sides with irregular depth and gaps.
    for (double x = -30; x < 150; x += 8 + 6 * u(rng)) {
      const double len = 5 + 5 * u(rng);
      boxes.push_back({{x, 7 + 2 * u(rng), 0}, {x + len, 20, 6 + 10 * u(rng)}});
      boxes.push_back({{x + 3 * u(rng), -20, 0}, {x + len, -7 - 2 * u(rng), 5 + 10 * u(rng)}});
    }
    // Parked cars (boxes) and poles.
    for (double x = -20; x < 150; x += 10 + 10 * u(rng)) {
      const double side = u(rng) < 0.5 ? -1 : 1;
      boxes.push_back({{x, side * 5 - 1, 0}, {x + 4.5, side * 5 + 1, 1.5}});
      poles.push_back({{x + 7, -side * 5.5}, 0.15 + 0.1 * u(rng), 5});
    }
  }

  // Distance along the ray to the first surface, or +inf.
  double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    double best = std::numeric_limits<double>::infinity();
    if (d.z() < -1e-9) best = -o.z() / d.z();  // ground z = 0
    for (const Box& b : boxes) {
      double t0 = 0, t1 = best;
      bool hit = true;
      for (int a = 0; a < 3 && hit; ++a) {
        if (std::abs(d[a]) < 1e-12) {
          hit = o[a] >= b.lo[a] && o[a] <= b.hi[a];
          continue;
        }
        double ta = (b.lo[a] - o[a]) / d[a], tb = (b.hi[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        hit = t0 <= t1;
      }
      if (hit && t0 > 1e-6) best = std::min(best, t0);
    }
    for (const Pole& p : poles) {
      const Eigen::Vector2d oc = o.head<2>() - p.c, dd = d.head<2>();
      const double a = dd.squaredNorm(), bq = 2 * oc.dot(dd), c = oc.squaredNorm() - p.r * p.r;
      const double disc = bq * bq - 4 * a * c;
      if (a < 1e-12 || disc < 0) continue;
      const double t = (-bq - std::sqrt(disc)) / (2 * a);
      if (t > 1e-6 && t < best && o.z() + t * d.z() < p.h) best = t;
    }
    return best;
  }
};

struct Sensor {
  int rows = 32, cols = 1024;
  double min_elev = -22, max_elev = 12;  // degrees
  double max_range = 80;
};

// Organized scan taken at `pose` (no motion within the sweep), with Gaussian range noise.
inline Scan render(const StreetScene& scene, const Sensor& s, const Pose& pose, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, noise > 0 ? noise : 1);
  std::vector<Eigen::Vector3f> pts(static_cast<size_t>(s.rows * s.cols), Eigen::Vector3f::Zero());
  for (int r = 0; r < s.rows; ++r) {
    const double el = (s.max_elev - (s.max_elev - s.min_elev) * r / (s.rows - 1)) * M_PI / 180;
    for (int c = 0; c < s.cols; ++c) {
      const double az = 2 * M_PI * c / s.cols;
      const Eigen::Vector3d dl(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const double t = scene.cast(pose.translation(), pose.linear() * dl);
      if (!(t < s.max_range)) continue;
      const double range = t + (noise > 0 ? noise * n(rng) : 0.0);
      pts[static_cast<size_t>(r * s.cols + c)] = (range * dl).cast<float>();
    }
  }
  return make_scan(s.rows, s.cols, std::move(pts));
}

// Smooth ground-truth motion along the street at ~6 m/s, sensor 1.8 m above ground.
inline Pose street_pose(double t) {
  Pose p = Pose::Identity();
  const double yaw = 0.08 * std::sin(0.5 * t);
  p.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(0.01 * std::sin(1.3 * t), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  p.translation() = Eigen::Vector3d(6.0 * t, 1.0 * std::sin(0.4 * t), 1.8 + 0.03 * std::sin(2.0 * t));
  return p;
}

}  // namespace form::test
