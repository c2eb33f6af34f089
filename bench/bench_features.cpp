// Feature extraction on a synthetic organized scan: sensor 2 m above a ground
// plane inside a 40 x 30 m box of walls, with a vertical cylinder, optional range noise.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "form/features.hpp"

namespace {

Eigen::Vector3f cast_ray(const Eigen::Vector3d& d) {
  double t = std::numeric_limits<double>::infinity();
  if (d.z() < 0) t = std::min(t, -2.0 / d.z());
  if (d.x() != 0) t = std::min(t, 20.0 / std::abs(d.x()));
  if (d.y() != 0) t = std::min(t, 15.0 / std::abs(d.y()));
  const Eigen::Vector2d c(8.0, 3.0);
  const Eigen::Vector2d dxy = d.head<2>();
  const double a = dxy.squaredNorm();
  const double b = -2.0 * dxy.dot(c);
  const double disc = b * b - 4 * a * (c.squaredNorm() - 1.5 * 1.5);
  if (a > 0 && disc >= 0) {
    const double tc = (-b - std::sqrt(disc)) / (2 * a);
    if (tc > 0) t = std::min(t, tc);
  }
  return (t * d).cast<float>();
}

form::Scan synthetic_scan(int rows, int cols, double noise_sigma) {
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, noise_sigma);
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(static_cast<size_t>(rows) * cols);
  for (int r = 0; r < rows; ++r) {
    const double elev = (-22.5 + 45.0 * r / (rows - 1)) * std::numbers::pi / 180.0;
    for (int c = 0; c < cols; ++c) {
      const double az = -std::numbers::pi + 2.0 * std::numbers::pi * (c + 0.5) / cols;
      const Eigen::Vector3d d(std::cos(elev) * std::cos(az), std::cos(elev) * std::sin(az), std::sin(elev));
      const Eigen::Vector3f p = cast_ray(d);
      const double range = p.norm() + (noise_sigma > 0 ? noise(rng) : 0.0);
      pts.push_back((range * d).cast<float>());
    }
  }
  return form::make_scan(rows, cols, std::move(pts));
}

void BM_ExtractFeatures(benchmark::State& state) {
  const int rows = static_cast<int>(state.range(0));
  const int cols = static_cast<int>(state.range(1));
  const double sigma = static_cast<double>(state.range(2)) * 1e-3;  // mm -> m
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                    static_cast<size_t>(state.range(3)));
  const form::Scan scan = synthetic_scan(rows, cols, sigma);
  const form::Config config;
  size_t planar = 0;
  size_t point = 0;
  for (auto _ : state) {
    const form::Features f = form::extract_features(scan, config);
    planar = f.planar_points.size();
    point = f.point_points.size();
    benchmark::DoNotOptimize(f.planar_normals.data());
  }
  state.counters["planar"] = static_cast<double>(planar);
  state.counters["point"] = static_cast<double>(point);
}

}  // namespace

// Args: rows, cols, range noise sigma [mm], threads.
BENCHMARK(BM_ExtractFeatures)
    ->ArgNames({"rows", "cols", "noise_mm", "threads"})
    ->Args({64, 1024, 0, 2})
    ->Args({64, 2048, 0, 1})
    ->Args({64, 2048, 0, 2})
    ->Args({64, 2048, 10, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
