#pragma once
// Moving clutter for the simulator: "cars" (boxes) and "pedestrians" (vertical cylinders)
// that travel along the sensor's path, beside it, each with its own speed (same direction
// or oncoming). They are not part of the static scene: the simulator places them at the
// firing time of each column and ray-casts them together with the scene, so they move
// within a sweep too. Everything is in the scene (terrain) frame, drawn from the seed.
#include <cstdint>
#include <span>
#include <vector>

#include "form_sim/motion.hpp"
#include "form_sim/primitives.hpp"
#include "form_sim/terrain.hpp"

namespace form::sim {

struct MovingObject {
  Shape shape = Shape::Box;                          // Box (car) or Cylinder (pedestrian)
  Eigen::Vector3d half = Eigen::Vector3d::Ones();    // box half extents, or (r, r, half height)
  double s0 = 0.0;       // arc length along the path at t = 0 [m]
  double speed = 0.0;    // along the path [m/s], negative = oncoming
  double lateral = 0.0;  // offset left of the path [m], never within the path's clearance
};

// `count` objects that pass near the sensor during [0, duration]: each is within 30 m of
// the sensor at some random time of the sequence.
std::vector<MovingObject> make_moving_objects(int count, const Motion& motion, double duration, std::uint64_t seed);

// The objects' solids at time t, written into `out` (resized to objects.size()).
void place_moving_objects(std::span<const MovingObject> objects, const Path& path, const Terrain& terrain, double t,
                          std::vector<Primitive>& out);

// Nearest hit in [0, tmax] with any of the solids, or kNoHit.
double raycast_solids(std::span<const Primitive> solids, const Ray& ray, double tmax);

}  // namespace form::sim
