// Object kits: buildings, trees, cars, lamp posts, benches, walls, built from primitives.
#include <cmath>
#include <numbers>

#include "form_sim/scene_builder.hpp"

namespace form::sim {
namespace {

Eigen::Vector2d rotate(const Eigen::Vector2d& v, double yaw) {
  return {std::cos(yaw) * v.x() - std::sin(yaw) * v.y(), std::sin(yaw) * v.x() + std::cos(yaw) * v.y()};
}

// Box standing on the ground from `bottom` to `top`.
Primitive standing_box(const Eigen::Vector2d& xy, double half_x, double half_y, double bottom, double top, double yaw) {
  return make_box({xy.x(), xy.y(), 0.5 * (bottom + top)}, {half_x, half_y, 0.5 * (top - bottom)}, yaw);
}

}  // namespace

std::vector<Primitive> make_building(const SceneBuilder& b, const Eigen::Vector2d& center, double yaw, double front,
                                     double depth, double height, Rng& rng, double facade) {
  const double base = b.lowest_ground(center, 0.5 * front, 0.5 * depth, yaw) - 1.0;
  const double top = b.ground(center) + height;
  std::vector<Primitive> parts = {standing_box(center, 0.5 * front, 0.5 * depth, base, top, yaw)};
  if (rng.bernoulli(0.35)) {  // a set-back upper storey or a tower on the roof
    const double f = front * rng.uniform(0.3, 0.7), d = depth * rng.uniform(0.3, 0.7);
    const Eigen::Vector2d off = rotate({rng.uniform(-0.5, 0.5) * (front - f), rng.uniform(-0.5, 0.5) * (depth - d)}, yaw);
    parts.push_back(standing_box(center + off, 0.5 * f, 0.5 * d, top - 0.5, top + rng.uniform(2.0, 8.0), yaw));
  }
  if (facade != 0.0 && rng.bernoulli(0.6)) {
    const double spacing = rng.uniform(3.0, 6.0), rib = rng.uniform(0.2, 0.4), out = rng.uniform(0.15, 0.35);
    const double rib_top = top - rng.uniform(0.0, 0.5 * height);
    for (double x = -0.5 * front + 0.5 * spacing; x < 0.5 * front - rib; x += spacing) {
      const Eigen::Vector2d at = center + rotate({x, facade * (0.5 * depth + 0.5 * out)}, yaw);
      parts.push_back(standing_box(at, rib, 0.5 * out + 0.05, base, rib_top, yaw));
    }
  }
  if (rng.bernoulli(0.3)) {  // a wing, so that the outline is not always a rectangle
    const double f = front * rng.uniform(0.3, 0.6), d = depth * rng.uniform(0.4, 0.8);
    const double side = rng.sign();
    const Eigen::Vector2d off = rotate({side * 0.5 * (front + f) - side * 0.5, -0.5 * (depth - d)}, yaw);
    parts.push_back(standing_box(center + off, 0.5 * f, 0.5 * d, base, b.ground(center) + height * rng.uniform(0.4, 0.9), yaw));
  }
  return parts;
}

std::vector<Primitive> make_tree(const SceneBuilder& b, const Eigen::Vector2d& xy, double trunk_radius,
                                 double trunk_height, double canopy_radius, Rng& rng) {
  const double g = b.ground(xy);
  std::vector<Primitive> parts = {make_cylinder(xy.x(), xy.y(), g - 0.5, g + trunk_height, trunk_radius)};
  // Irregular canopy: a few overlapping blobs around the trunk top.
  const int blobs = rng.uniform_int(2, 5);
  for (int i = 0; i < blobs; ++i) {
    const double r = canopy_radius * rng.uniform(0.5, 0.9);
    const double a = rng.uniform(0.0, 2.0 * std::numbers::pi);
    const double off = (canopy_radius - r) * rng.uniform(0.0, 1.0);
    const Eigen::Vector3d c(xy.x() + off * std::cos(a), xy.y() + off * std::sin(a),
                            g + trunk_height + r * rng.uniform(0.3, 1.0));
    parts.push_back(make_ellipsoid(c, {r * rng.uniform(0.8, 1.2), r * rng.uniform(0.8, 1.2), r * rng.uniform(0.6, 1.0)},
                                   rng.uniform(0.0, std::numbers::pi)));
  }
  return parts;
}

std::vector<Primitive> make_car(const SceneBuilder& b, const Eigen::Vector2d& xy, double yaw) {
  const double g = b.ground(xy);
  return {standing_box(xy, 2.25, 0.9, g - 0.3, g + 0.9, yaw),
          standing_box(xy + rotate({-0.3, 0.0}, yaw), 1.2, 0.8, g + 0.9, g + 1.45, yaw)};
}

std::vector<Primitive> make_lamp_post(const SceneBuilder& b, const Eigen::Vector2d& xy, double yaw, double height) {
  const double g = b.ground(xy);
  const Eigen::Vector2d arm = xy + rotate({0.7, 0.0}, yaw);
  return {make_cylinder(xy.x(), xy.y(), g - 0.5, g + height, 0.1),
          standing_box(arm, 0.75, 0.08, g + height - 0.15, g + height, yaw)};
}

std::vector<Primitive> make_bench(const SceneBuilder& b, const Eigen::Vector2d& xy, double yaw) {
  const double g = b.ground(xy);
  return {standing_box(xy, 0.9, 0.25, g + 0.4, g + 0.48, yaw),
          standing_box(xy + rotate({0.0, -0.25}, yaw), 0.9, 0.04, g + 0.55, g + 0.9, yaw),
          standing_box(xy + rotate({-0.8, 0.0}, yaw), 0.04, 0.25, g - 0.1, g + 0.4, yaw),
          standing_box(xy + rotate({0.8, 0.0}, yaw), 0.04, 0.25, g - 0.1, g + 0.4, yaw)};
}

std::vector<Primitive> make_wall(const SceneBuilder& b, const Eigen::Vector2d& xy, double yaw, double length,
                                 double height, double thickness) {
  const double base = b.lowest_ground(xy, 0.5 * length, 0.5 * thickness, yaw) - 0.3;
  return {standing_box(xy, 0.5 * length, 0.5 * thickness, base, b.ground(xy) + height, yaw)};
}

}  // namespace form::sim
