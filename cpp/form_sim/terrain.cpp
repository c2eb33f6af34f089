#include "form_sim/terrain.hpp"

#include <cmath>
#include <numbers>

namespace form::sim {

Terrain::Terrain(std::vector<PlaneWave> waves) : waves_(std::move(waves)) { offset_ = -height(0.0, 0.0); }

double Terrain::height(double x, double y) const {
  double h = offset_;
  for (const PlaneWave& w : waves_) h += w.amplitude * std::sin(w.k.x() * x + w.k.y() * y + w.phase);
  return h;
}

Eigen::Vector2d Terrain::gradient(double x, double y) const {
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  for (const PlaneWave& w : waves_) g += w.amplitude * std::cos(w.k.x() * x + w.k.y() * y + w.phase) * w.k;
  return g;
}

Terrain make_terrain(const std::string& scene, Rng& rng) {
  struct Band {
    int count;
    double min_wavelength, max_wavelength, amplitude;
  };
  std::vector<Band> bands;
  if (scene == "urban") {
    bands = {{3, 200.0, 500.0, 1.5}, {2, 60.0, 120.0, 0.15}};  // slopes below ~3 %
  } else if (scene == "campus") {
    bands = {{3, 120.0, 300.0, 0.8}, {3, 30.0, 60.0, 0.15}};
  } else if (scene == "forest") {
    bands = {{3, 60.0, 150.0, 1.5}, {3, 20.0, 40.0, 0.4}, {3, 12.0, 18.0, 0.1}};
  }  // corridor: flat floor
  std::vector<PlaneWave> waves;
  for (const Band& b : bands) {
    for (int i = 0; i < b.count; ++i) {
      const double dir = rng.uniform(0.0, 2.0 * std::numbers::pi);
      const double k = 2.0 * std::numbers::pi / rng.uniform(b.min_wavelength, b.max_wavelength);
      waves.push_back({k * Eigen::Vector2d(std::cos(dir), std::sin(dir)), b.amplitude * rng.uniform(0.5, 1.0),
                       rng.uniform(0.0, 2.0 * std::numbers::pi)});
    }
  }
  return Terrain(std::move(waves));
}

}  // namespace form::sim
