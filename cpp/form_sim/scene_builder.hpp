#pragma once
// Procedural scenes. A SceneBuilder collects solids while keeping the motion's path clear
// (every solid's footprint stays `clearance` away from the path, so the motion is in free
// space by construction); the generators place objects relative to the path.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "form_sim/path.hpp"
#include "form_sim/primitives.hpp"
#include "form_sim/rng.hpp"
#include "form_sim/scene.hpp"
#include "form_sim/terrain.hpp"

namespace form::sim {

std::vector<std::string> scene_names();

struct SceneRegion {
  double s_begin = 0.0;    // traveled part of the path [m]
  double s_end = 0.0;
  double reach = 100.0;    // how far from the traveled part rays can go [m]
  double clearance = 2.5;  // free radius around the path [m]
};

class SceneBuilder {
 public:
  SceneBuilder(const Terrain& terrain, const Path& path, const SceneRegion& region);

  // Adds all solids of one object, or none if any would come within the clearance of the path.
  bool add(const std::vector<Primitive>& object);
  void add_unchecked(const Primitive& solid) { solids_.push_back(solid); }

  // Point at arc length s, `lateral` metres to the left of the path.
  Eigen::Vector2d at(double s, double lateral) const { return path_.position(s) + lateral * path_.normal(s); }
  double heading(double s) const { return path_.heading(s); }
  double ground(const Eigen::Vector2d& xy) const { return terrain_.height(xy.x(), xy.y()); }
  // Lowest ground under a yawed rectangle (corners and centre), to sink a building into a slope.
  double lowest_ground(const Eigen::Vector2d& center, double half_x, double half_y, double yaw) const;
  const SceneRegion& region() const { return region_; }
  // Arc-length range to populate: the traveled part plus the reach on both ends.
  double populate_begin() const;
  double populate_end() const;

  Scene build(double cell) const;

 private:
  bool clear(const Primitive& solid) const;

  const Terrain& terrain_;
  const Path& path_;
  SceneRegion region_;
  double bucket_ = 8.0;
  std::unordered_map<std::int64_t, std::vector<Eigen::Vector2d>> buckets_;  // path samples
  std::vector<Primitive> solids_;
  Eigen::Vector2d lo_, hi_;  // bounds of the traveled part
};

// Object kits shared by the generators (all stand on the terrain).
// `facade` = +1 / -1: the face at local +y / -y looks onto a street and may get pilasters
// (vertical ribs, as real facades have; they give a LiDAR edges along the street); 0 = none.
std::vector<Primitive> make_building(const SceneBuilder& b, const Eigen::Vector2d& center, double yaw, double front,
                                     double depth, double height, Rng& rng, double facade = 0.0);
std::vector<Primitive> make_tree(const SceneBuilder& b, const Eigen::Vector2d& xy, double trunk_radius,
                                 double trunk_height, double canopy_radius, Rng& rng);
std::vector<Primitive> make_car(const SceneBuilder& b, const Eigen::Vector2d& xy, double yaw);
std::vector<Primitive> make_lamp_post(const SceneBuilder& b, const Eigen::Vector2d& xy, double yaw, double height);
std::vector<Primitive> make_bench(const SceneBuilder& b, const Eigen::Vector2d& xy, double yaw);
std::vector<Primitive> make_wall(const SceneBuilder& b, const Eigen::Vector2d& xy, double yaw, double length,
                                 double height, double thickness);

void populate_urban(SceneBuilder& b, Rng& rng);
void populate_campus(SceneBuilder& b, Rng& rng);
void populate_forest(SceneBuilder& b, Rng& rng);
// The corridor is straight along +x; `width` is wall-to-wall.
void populate_corridor(SceneBuilder& b, Rng& rng, double width);

// Terrain, path and region -> the scene `name`; throws form::Error on an unknown name.
Scene build_scene(const std::string& name, const Terrain& terrain, const Path& path, const SceneRegion& region,
                  std::uint64_t seed);

}  // namespace form::sim
