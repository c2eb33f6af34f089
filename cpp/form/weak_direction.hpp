#pragma once
// Beyond the paper: how evenly the newest matches pin the translation, for two rules. The
// robust kernel's floor: in a corridor the axis rests on a few matches (door frames, the far end)
// whose residuals are larger than the walls' (os0-128 corridor: median 0.29 against 0.057
// sigma), so a kernel made tight for traffic turns exactly those down and the pose slides
// along the axis (corridor seed 1: RTE_1 0.076 -> 0.195 m at floor 0.5). Where one direction
// is weak the floor widens back to one sigma (docs/measurements.md, "Robust matching"). The estimated
// scan velocity (Config::scan_velocity_weak_ratio): the same few matches, seen at about one
// time in the sweep, cannot tell the velocity along that direction from the pose, so it is
// held at its prediction there (docs/measurements.md, deskew).
#include <Eigen/Core>
#include <span>

#include "form/factors.hpp"
#include "form/features.hpp"
#include "form/lie.hpp"
#include "form/smoother.hpp"

namespace form {

// scatter += sum of n n^T over the planar matches of `f`, n the matched map normal in the
// world frame (map scan at pose Xm): per direction, the translation information of the
// point-to-plane matches in units of sigma^-2.
void add_normal_scatter(const PairFactor& f, const Features& map, const Pose& Xm, Eigen::Matrix3d& scatter);

// The same summed over the factors of `fs` between scans of window `w`, at its poses.
Eigen::Matrix3d window_normal_scatter(const Window& w, std::span<const PairFactor> fs);

// The scatter's weak direction: `axis` the unit eigenvector of its smallest eigenvalue
// (world frame); `ratio` smallest over middle eigenvalue, near 0 when a single direction
// rests on few matches (a corridor's axis: 0.015-0.04 measured), 0.08-0.8 in streets,
// campus and forest; 0 for an empty scatter.
struct WeakDirection {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  double ratio = 1.0;
};
WeakDirection weak_direction(const Eigen::Matrix3d& scatter);

// How weak that is, in [0, 1]: 0 at or above `weak_ratio`, 1 at or below weak_ratio / 3,
// log-linear between (the ramp of floor_for_weak_direction). weak_ratio 0: 0.
double weakness(double ratio, double weak_ratio);

// The kernel's floor for that ratio: `floor` at or above `weak_ratio`, max(floor, 1) at or
// below weak_ratio / 3, log-linear between (no jump from scan to scan). weak_ratio 0: `floor`.
double floor_for_weak_direction(double floor, double ratio, double weak_ratio);

}  // namespace form
