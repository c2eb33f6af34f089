#include "form_sim/scene_builder.hpp"

#include <algorithm>
#include <cmath>

#include "form/error.hpp"

namespace form::sim {
namespace {

std::int64_t bucket_key(int bx, int by) {
  return (static_cast<std::int64_t>(bx) << 32) ^ static_cast<std::int64_t>(static_cast<std::uint32_t>(by));
}

}  // namespace

std::vector<std::string> scene_names() { return {"urban", "campus", "forest", "corridor"}; }

SceneBuilder::SceneBuilder(const Terrain& terrain, const Path& path, const SceneRegion& region)
    : terrain_(terrain), path_(path), region_(region) {
  lo_ = hi_ = path.position(region.s_begin);
  for (double s = region.s_begin; s <= region.s_end + 0.5; s += 0.5) {
    const Eigen::Vector2d p = path.position(std::min(s, region.s_end));
    lo_ = lo_.cwiseMin(p);
    hi_ = hi_.cwiseMax(p);
  }
  // Keep clear the whole populated stretch, not just the traveled part: the street goes on.
  for (double s = path.s_min(); s <= path.s_max(); s += 0.5) {
    const Eigen::Vector2d p = path.position(s);
    const int bx = static_cast<int>(std::floor(p.x() / bucket_)), by = static_cast<int>(std::floor(p.y() / bucket_));
    buckets_[bucket_key(bx, by)].push_back(p);
  }
}

double SceneBuilder::populate_begin() const { return std::max(path_.s_min(), region_.s_begin - region_.reach); }
double SceneBuilder::populate_end() const { return std::min(path_.s_max(), region_.s_end + region_.reach); }

bool SceneBuilder::clear(const Primitive& solid) const {
  const Bounds bb = bounds(solid);
  const double radius = 0.5 * (bb.hi - bb.lo).head<2>().norm() + region_.clearance + 0.5;
  const Eigen::Vector2d c = solid.center.head<2>();
  const int bx0 = static_cast<int>(std::floor((c.x() - radius) / bucket_));
  const int bx1 = static_cast<int>(std::floor((c.x() + radius) / bucket_));
  const int by0 = static_cast<int>(std::floor((c.y() - radius) / bucket_));
  const int by1 = static_cast<int>(std::floor((c.y() + radius) / bucket_));
  for (int bx = bx0; bx <= bx1; ++bx) {
    for (int by = by0; by <= by1; ++by) {
      const auto it = buckets_.find(bucket_key(bx, by));
      if (it == buckets_.end()) continue;
      for (const Eigen::Vector2d& q : it->second)
        if (footprint_distance(solid, q) < region_.clearance) return false;
    }
  }
  return true;
}

bool SceneBuilder::add(const std::vector<Primitive>& object) {
  for (const Primitive& p : object)
    if (!clear(p)) return false;
  solids_.insert(solids_.end(), object.begin(), object.end());
  return true;
}

double SceneBuilder::lowest_ground(const Eigen::Vector2d& center, double half_x, double half_y, double yaw) const {
  const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw)), ay(-std::sin(yaw), std::cos(yaw));
  double low = ground(center);
  for (const double sx : {-1.0, 1.0})
    for (const double sy : {-1.0, 1.0}) low = std::min(low, ground(center + sx * half_x * ax + sy * half_y * ay));
  return low;
}

Scene SceneBuilder::build(double cell) const {
  const double margin = region_.reach + 2.0 * cell;
  GroundGrid g;
  g.cell = cell;
  g.origin = lo_ - Eigen::Vector2d::Constant(margin);
  g.nx = static_cast<int>(std::ceil((hi_.x() - lo_.x() + 2.0 * margin) / cell));
  g.ny = static_cast<int>(std::ceil((hi_.y() - lo_.y() + 2.0 * margin) / cell));
  g.heights.resize(static_cast<size_t>(g.nx + 1) * static_cast<size_t>(g.ny + 1));
  for (int iy = 0; iy <= g.ny; ++iy)
    for (int ix = 0; ix <= g.nx; ++ix)
      g.heights[static_cast<size_t>(iy) * (g.nx + 1) + ix] =
          terrain_.height(g.origin.x() + ix * cell, g.origin.y() + iy * cell);
  return Scene(std::move(g), solids_);
}

Scene build_scene(const std::string& name, const Terrain& terrain, const Path& path, const SceneRegion& region,
                  std::uint64_t seed) {
  SceneBuilder builder(terrain, path, region);
  Rng rng(seed, 0x7363656e65ULL);  // "scene"
  if (name == "urban") {
    populate_urban(builder, rng);
  } else if (name == "campus") {
    populate_campus(builder, rng);
  } else if (name == "forest") {
    populate_forest(builder, rng);
  } else if (name == "corridor") {
    populate_corridor(builder, rng, std::max(2.6, 2.0 * region.clearance + 1.0));
  } else {
    std::string valid;
    for (const std::string& n : scene_names()) valid += (valid.empty() ? "" : ", ") + n;
    throw form::Error("sim: unknown scene '" + name + "' (valid: " + valid + ")");
  }
  return builder.build(2.0);
}

}  // namespace form::sim
