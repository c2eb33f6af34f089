#pragma once
// Smooth analytic ground height h(x, y): a sum of plane waves in random directions.
// Motions ride on it (height and tilt from its gradient); the scene triangulates it on the
// ray-casting grid so that ray casting against the ground stays exact.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "form_sim/rng.hpp"

namespace form::sim {

struct PlaneWave {
  Eigen::Vector2d k = Eigen::Vector2d::Zero();  // wave vector [rad/m]
  double amplitude = 0.0;                       // [m]
  double phase = 0.0;
};

class Terrain {
 public:
  Terrain() = default;
  explicit Terrain(std::vector<PlaneWave> waves);
  double height(double x, double y) const;          // h(0, 0) = 0
  Eigen::Vector2d gradient(double x, double y) const;

 private:
  std::vector<PlaneWave> waves_;
  double offset_ = 0.0;
};

// Terrain roughness fitting the scene: urban/campus gentle slopes, forest uneven, corridor flat.
Terrain make_terrain(const std::string& scene, Rng& rng);

}  // namespace form::sim
