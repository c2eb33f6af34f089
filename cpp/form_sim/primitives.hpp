#pragma once
// Analytic solids the scenes are made of, and exact ray intersections with them.
// Rays are o + t d with |d| = 1, so t is the range. Every intersection returns the
// nearest t in [tmin, tmax], or kNoHit. Boxes and ellipsoids may be yawed about +z;
// cylinders are vertical (trunks, poles), which covers what street and forest scenes need.
#include <Eigen/Core>
#include <cstdint>
#include <limits>

namespace form::sim {

inline constexpr double kNoHit = std::numeric_limits<double>::infinity();

struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d dir = Eigen::Vector3d::UnitX();  // unit length
};

enum class Shape : std::uint8_t { Box, Cylinder, Sphere, Ellipsoid };

struct Primitive {
  Shape shape = Shape::Box;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  // Box: half extents. Ellipsoid: radii. Sphere: (r, r, r). Cylinder: (r, r, half height).
  Eigen::Vector3d half = Eigen::Vector3d::Ones();
  double cos_yaw = 1.0;
  double sin_yaw = 0.0;
};

struct Bounds {
  Eigen::Vector3d lo;
  Eigen::Vector3d hi;
};

Primitive make_box(const Eigen::Vector3d& center, const Eigen::Vector3d& half, double yaw = 0.0);
// Vertical cylinder with axis through (x, y), from z0 to z1.
Primitive make_cylinder(double x, double y, double z0, double z1, double radius);
Primitive make_sphere(const Eigen::Vector3d& center, double radius);
Primitive make_ellipsoid(const Eigen::Vector3d& center, const Eigen::Vector3d& radii, double yaw = 0.0);

double intersect(const Primitive& p, const Ray& ray, double tmin, double tmax);

// Plane {x : n.x = offset} (n need not be unit).
double intersect_plane(const Ray& ray, const Eigen::Vector3d& n, double offset, double tmin, double tmax);

// Signed distance to the surface (< 0 inside). Exact for box, cylinder and sphere; for an
// ellipsoid a first-order estimate that is exactly 0 on the surface and has the right sign.
double signed_distance(const Primitive& p, const Eigen::Vector3d& x);

// Signed 2D distance from q to the primitive's footprint on the ground plane (<= 0 inside);
// never larger than the true distance, so it is safe for keeping a path clear.
double footprint_distance(const Primitive& p, const Eigen::Vector2d& q);

// Axis-aligned bounds (conservative for yawed ellipsoids).
Bounds bounds(const Primitive& p);

}  // namespace form::sim
