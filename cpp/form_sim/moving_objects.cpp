#include "form_sim/moving_objects.hpp"

#include <algorithm>

#include "form_sim/rng.hpp"

namespace form::sim {

std::vector<MovingObject> make_moving_objects(int count, const Motion& motion, double duration, std::uint64_t seed) {
  Rng rng(seed, 0x6d6f76696e67ULL);  // "moving": a stream of its own, the scene is unchanged
  std::vector<MovingObject> out;
  out.reserve(static_cast<size_t>(std::max(count, 0)));
  for (int i = 0; i < count; ++i) {
    MovingObject o;
    const bool car = rng.uniform() < 0.6;
    double margin;  // gap between the object's side and the path's clearance
    if (car) {
      o.shape = Shape::Box;
      o.half = {rng.uniform(1.9, 2.6), rng.uniform(0.85, 1.0), rng.uniform(0.7, 0.9)};
      // Half follow the traffic (near the sensor's own speed), half are oncoming.
      o.speed = rng.bernoulli(0.5) ? motion.speed(0.0) + rng.uniform(-3.0, 3.0) : -rng.uniform(5.0, 12.0);
      margin = o.half.y() + rng.uniform(0.5, 4.0);
    } else {
      o.shape = Shape::Cylinder;
      o.half = {0.3, 0.3, rng.uniform(0.8, 0.95)};
      o.speed = rng.sign() * rng.uniform(0.8, 1.8);
      margin = o.half.x() + rng.uniform(0.5, 3.0);
    }
    o.lateral = rng.sign() * (motion.clearance() + margin);
    // Within 30 m of the sensor at a random time of the sequence.
    const double tau = rng.uniform(0.0, duration);
    o.s0 = motion.arc_length(tau) + rng.uniform(-30.0, 30.0) - o.speed * tau;
    out.push_back(o);
  }
  return out;
}

void place_moving_objects(std::span<const MovingObject> objects, const Path& path, const Terrain& terrain, double t,
                          std::vector<Primitive>& out) {
  out.resize(objects.size());
  for (size_t i = 0; i < objects.size(); ++i) {
    const MovingObject& o = objects[i];
    const double s = o.s0 + o.speed * t;
    const Eigen::Vector2d xy = path.position(s) + o.lateral * path.normal(s);
    const double z0 = terrain.height(xy.x(), xy.y());
    if (o.shape == Shape::Cylinder) {
      out[i] = make_cylinder(xy.x(), xy.y(), z0, z0 + 2.0 * o.half.z(), o.half.x());
    } else {
      out[i] = make_box({xy.x(), xy.y(), z0 + o.half.z() + 0.2}, o.half, path.heading(s));  // 0.2 m ground gap
    }
  }
}

double raycast_solids(std::span<const Primitive> solids, const Ray& ray, double tmax) {
  double best = kNoHit;
  for (const Primitive& p : solids) {
    const double t = intersect(p, ray, 0.0, std::min(tmax, best));
    if (t < best) best = t;
  }
  return best;
}

}  // namespace form::sim
