#pragma once
// A static scene: triangulated ground plus analytic solids, indexed by a uniform 2D grid.
//
// Acceleration structure: the xy plane is cut into square cells. Each cell lists the solids
// whose bounds overlap it and knows the highest point inside it (ground or solid). A ray
// walks the cells it crosses in order (Amanatides-Woo), skips cells it passes above, tests
// the two ground triangles and the solids of each cell, and stops as soon as the nearest
// hit lies within the current cell. All tests are exact, so the result is the exact first
// intersection, only faster than testing everything.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "form_sim/primitives.hpp"

namespace form::sim {

struct GroundGrid {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // xy of vertex (0, 0)
  double cell = 2.0;                                 // cell size [m]
  int nx = 0;                                        // cells along x
  int ny = 0;                                        // cells along y
  // (nx + 1) * (ny + 1) vertex heights, index iy * (nx + 1) + ix. Each cell is split into
  // the triangles (00, 10, 11) and (00, 11, 01) along its diagonal.
  std::vector<double> heights;
};

class Scene {
 public:
  Scene() = default;
  // Solids entirely outside the grid are dropped (no ray inside the grid can need them).
  Scene(GroundGrid ground, std::vector<Primitive> solids);

  // Nearest hit distance t in [tmin, tmax] along the ray, or kNoHit (sky, out of the grid).
  double raycast(const Ray& ray, double tmin, double tmax) const;

  // Height of the triangulated ground at (x, y) (clamped to the grid).
  double ground_height(double x, double y) const;
  // Unsigned distance from x to the nearest surface; for the ground the vertical distance.
  double surface_distance(const Eigen::Vector3d& x) const;
  // True when x is above the ground and outside every solid.
  bool is_free(const Eigen::Vector3d& x) const;

  const std::vector<Primitive>& solids() const { return solids_; }
  const GroundGrid& ground() const { return ground_; }

 private:
  int cell_of(double x, double y) const;
  double ground_hit(int ix, int iy, const Ray& ray, double tmin, double tmax) const;

  GroundGrid ground_;
  std::vector<Primitive> solids_;
  std::vector<std::uint32_t> cell_start_;  // CSR: solids of cell c are cell_items_[start[c], start[c+1])
  std::vector<std::uint32_t> cell_items_;
  std::vector<float> cell_top_;            // highest point in each cell
  std::vector<Eigen::Vector2f> solid_z_;   // (lowest, highest) z of each solid, for a cheap reject
  double top_ = 0.0;                       // highest point of the scene
};

}  // namespace form::sim
