#pragma once
// A smooth planar path through the origin, parameterized by arc length s (negative s
// continues it backwards, so scenes have something behind the start).
//
// Heading: theta(s) = sum of turns (each a quintic smoothstep, so theta is C2) plus
// sinusoidal wiggles, with theta(0) = 0 (the path starts along +x). Position integrates
// (cos theta, sin theta) with 4-point Gauss-Legendre on 1 m steps from a table, which is
// exact to round-off for headings this smooth; x(s), y(s) are therefore C3.
#include <Eigen/Core>
#include <vector>

namespace form::sim {

struct Turn {
  double start = 0.0;   // arc length where the turn begins [m]
  double length = 1.0;  // arc length over which it happens [m]
  double angle = 0.0;   // heading change [rad], positive = left
};

struct Wiggle {
  double amplitude = 0.0;   // [rad]
  double wavenumber = 0.0;  // [rad/m]
  double phase = 0.0;
};

class Path {
 public:
  Path() = default;
  // Tabulated on [s_min, s_max]; outside it the position is integrated from the nearest end.
  Path(std::vector<Turn> turns, std::vector<Wiggle> wiggles, double s_min, double s_max);

  double heading(double s) const;
  Eigen::Vector2d position(double s) const;
  Eigen::Vector2d tangent(double s) const;
  Eigen::Vector2d normal(double s) const;  // left of the tangent

  double s_min() const { return s_min_; }
  double s_max() const { return s_max_; }
  // Points every `step` metres over [s0, s1].
  std::vector<Eigen::Vector2d> samples(double s0, double s1, double step) const;

 private:
  Eigen::Vector2d integrate(double s0, double s1) const;  // int_{s0}^{s1} tangent ds

  std::vector<Turn> turns_;
  std::vector<Wiggle> wiggles_;
  double heading_offset_ = 0.0;
  double s_min_ = 0.0;
  double s_max_ = 0.0;
  std::vector<Eigen::Vector2d> table_;  // position at s_min_ + k * 1 m
};

}  // namespace form::sim
