#include "form_sim/primitives.hpp"

#include <algorithm>
#include <cmath>

namespace form::sim {
namespace {

// World -> primitive frame (translate, then undo the yaw).
Eigen::Vector3d to_local(const Primitive& p, const Eigen::Vector3d& x) {
  const Eigen::Vector3d v = x - p.center;
  return {p.cos_yaw * v.x() + p.sin_yaw * v.y(), -p.sin_yaw * v.x() + p.cos_yaw * v.y(), v.z()};
}
Eigen::Vector3d rotate_to_local(const Primitive& p, const Eigen::Vector3d& d) {
  return {p.cos_yaw * d.x() + p.sin_yaw * d.y(), -p.sin_yaw * d.x() + p.cos_yaw * d.y(), d.z()};
}

// Slab test on the box [-h, h] in its frame.
double intersect_box(const Primitive& p, const Ray& ray, double tmin, double tmax) {
  const Eigen::Vector3d o = to_local(p, ray.origin);
  const Eigen::Vector3d d = rotate_to_local(p, ray.dir);
  double t_near = -kNoHit, t_far = kNoHit;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-15) {
      if (std::abs(o[i]) > p.half[i]) return kNoHit;
      continue;
    }
    double t1 = (-p.half[i] - o[i]) / d[i];
    double t2 = (p.half[i] - o[i]) / d[i];
    if (t1 > t2) std::swap(t1, t2);
    t_near = std::max(t_near, t1);
    t_far = std::min(t_far, t2);
    if (t_near > t_far) return kNoHit;
  }
  if (t_near >= tmin && t_near <= tmax) return t_near;
  if (t_near < tmin && t_far >= tmin && t_far <= tmax) return t_far;  // ray starts inside
  return kNoHit;
}

double intersect_cylinder(const Primitive& p, const Ray& ray, double tmin, double tmax) {
  const Eigen::Vector3d o = ray.origin - p.center;
  const Eigen::Vector3d& d = ray.dir;
  const double r = p.half.x(), hz = p.half.z();
  double best = kNoHit;
  const auto consider = [&](double t) {
    if (t >= tmin && t <= tmax && t < best) best = t;
  };
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-18) {
    // Distance along the ray to the point closest to the axis, then the chord half-length.
    const double tc = -(o.x() * d.x() + o.y() * d.y()) / a;
    const double qx = o.x() + tc * d.x(), qy = o.y() + tc * d.y();
    const double disc = r * r - (qx * qx + qy * qy);
    if (disc >= 0.0) {
      const double half_chord = std::sqrt(disc / a);
      for (const double t : {tc - half_chord, tc + half_chord}) {
        if (std::abs(o.z() + t * d.z()) <= hz) consider(t);
      }
    }
  }
  if (std::abs(d.z()) > 1e-15) {
    for (const double zc : {-hz, hz}) {
      const double t = (zc - o.z()) / d.z();
      const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
      if (x * x + y * y <= r * r) consider(t);
    }
  }
  return best;
}

// Ellipsoid (and sphere): scale to the unit sphere; t is unchanged by the linear map.
double intersect_ellipsoid(const Primitive& p, const Ray& ray, double tmin, double tmax) {
  const Eigen::Vector3d o = to_local(p, ray.origin).cwiseQuotient(p.half);
  const Eigen::Vector3d d = rotate_to_local(p, ray.dir).cwiseQuotient(p.half);
  const double a = d.squaredNorm();
  const double tc = -o.dot(d) / a;
  // |o + t d|^2 = |q|^2 + a (t - tc)^2 with q the closest point: stable for far rays.
  const double disc = 1.0 - (o + tc * d).squaredNorm();
  if (disc < 0.0) return kNoHit;
  const double half_chord = std::sqrt(disc / a);
  if (tc - half_chord >= tmin && tc - half_chord <= tmax) return tc - half_chord;
  if (tc + half_chord >= tmin && tc + half_chord <= tmax) return tc + half_chord;
  return kNoHit;
}

double box_sdf(const Eigen::Vector3d& q, const Eigen::Vector3d& h) {
  const Eigen::Vector3d e = q.cwiseAbs() - h;
  return e.cwiseMax(0.0).norm() + std::min(e.maxCoeff(), 0.0);
}

}  // namespace

Primitive make_box(const Eigen::Vector3d& center, const Eigen::Vector3d& half, double yaw) {
  return {Shape::Box, center, half, std::cos(yaw), std::sin(yaw)};
}

Primitive make_cylinder(double x, double y, double z0, double z1, double radius) {
  return {Shape::Cylinder, {x, y, 0.5 * (z0 + z1)}, {radius, radius, 0.5 * std::abs(z1 - z0)}, 1.0, 0.0};
}

Primitive make_sphere(const Eigen::Vector3d& center, double radius) {
  return {Shape::Sphere, center, Eigen::Vector3d::Constant(radius), 1.0, 0.0};
}

Primitive make_ellipsoid(const Eigen::Vector3d& center, const Eigen::Vector3d& radii, double yaw) {
  return {Shape::Ellipsoid, center, radii, std::cos(yaw), std::sin(yaw)};
}

double intersect(const Primitive& p, const Ray& ray, double tmin, double tmax) {
  switch (p.shape) {
    case Shape::Box: return intersect_box(p, ray, tmin, tmax);
    case Shape::Cylinder: return intersect_cylinder(p, ray, tmin, tmax);
    case Shape::Sphere:
    case Shape::Ellipsoid: return intersect_ellipsoid(p, ray, tmin, tmax);
  }
  return kNoHit;
}

double intersect_plane(const Ray& ray, const Eigen::Vector3d& n, double offset, double tmin, double tmax) {
  const double denom = n.dot(ray.dir);
  if (std::abs(denom) < 1e-15) return kNoHit;
  const double t = (offset - n.dot(ray.origin)) / denom;
  return (t >= tmin && t <= tmax) ? t : kNoHit;
}

double signed_distance(const Primitive& p, const Eigen::Vector3d& x) {
  const Eigen::Vector3d q = to_local(p, x);
  switch (p.shape) {
    case Shape::Box: return box_sdf(q, p.half);
    case Shape::Cylinder: {
      const double dr = std::hypot(q.x(), q.y()) - p.half.x();
      const double dz = std::abs(q.z()) - p.half.z();
      return std::min(std::max(dr, dz), 0.0) + std::hypot(std::max(dr, 0.0), std::max(dz, 0.0));
    }
    case Shape::Sphere: return q.norm() - p.half.x();
    case Shape::Ellipsoid: {
      // f = |q/r| - 1 divided by the gradient magnitude of |q/r|.
      const double k0 = q.cwiseQuotient(p.half).norm();
      const double k1 = q.cwiseQuotient(p.half.cwiseProduct(p.half)).norm();
      if (k1 == 0.0) return -p.half.minCoeff();
      return k0 * (k0 - 1.0) / k1;
    }
  }
  return kNoHit;
}

double footprint_distance(const Primitive& p, const Eigen::Vector2d& q) {
  const Eigen::Vector3d l = to_local(p, {q.x(), q.y(), p.center.z()});
  if (p.shape == Shape::Box) {
    const Eigen::Vector2d e = l.head<2>().cwiseAbs() - p.half.head<2>();
    return e.cwiseMax(0.0).norm() + std::min(e.maxCoeff(), 0.0);
  }
  // Circles; an ellipse is covered by the circle of its larger radius.
  return l.head<2>().norm() - std::max(p.half.x(), p.half.y());
}

Bounds bounds(const Primitive& p) {
  Eigen::Vector3d e = p.half;
  if (p.shape == Shape::Box || p.shape == Shape::Ellipsoid) {
    const double c = std::abs(p.cos_yaw), s = std::abs(p.sin_yaw);
    e.x() = c * p.half.x() + s * p.half.y();
    e.y() = s * p.half.x() + c * p.half.y();
  }
  return {p.center - e, p.center + e};
}

}  // namespace form::sim
