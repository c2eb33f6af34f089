#pragma once
// Beyond the paper: drift of the absolute pose (docs/measurements.md, "Covariances"). The per-scan
// information sees each scan's errors as independent, but part of them is systematic and
// repeats scan after scan (a weakly constrained corridor axis, the deskew error of a
// vibrating platform, a slight bias of the map): over a run the absolute error grows
// faster than the composition of the relative covariances says. Measured on simulated
// 10 s runs: absolute NEES mean 7-730 where 6 is expected, while the relative NEES was
// consistent (3-5).
//
// Model: a random walk driven by the motion. A step between two poses along which the
// sensor travels d metres and turns a radians (path length and summed rotation angle of
// the scans in between, not the chord: vibration turns back and forth) adds to the newer
// pose's error an independent increment w ~ N(0, Q), in its sensor axes,
//   Q = diag(s_r^2 d + t_r^2 a (rotation, 3x), s_p^2 d + t_p^2 a (position, 3x)),
// so that standing still adds nothing, the variance grows linearly with the motion (the
// sigma with its square root), and the error of an earlier pose is carried rigidly
// (carry_jacobian): a rotation error becomes a position error growing with the lever arm.
// s_p [m], s_r [rad]: the sigmas after one metre travelled; t_p [m], t_r [rad]: after
// one radian turned (Config::drift_sigma, drift_sigma_deg, drift_turn_sigma,
// drift_turn_sigma_deg). Measured (docs/measurements.md): driving the drift by the turning fitted four
// scenes more uniformly than by the distance, by the scan count or as a fixed fraction of
// the distance (KITTI-like %), until the sweeps that leave the joint deskew kept their
// deskew error in the covariance (2026-12-14); since then only the corridor drifts beyond
// its covariances, along its axis, and the defaults use the weak direction alone (README).
//
// A direction the matches leave weak (a corridor's axis, weak_direction.hpp) is held by
// little more than the motion prior, and its error grows with the distance travelled,
// whatever the turning: a step of d metres adds s_w^2 d w w^T to the position block, w the
// newer scan's weak axis (sensor axes) times sqrt(weakness) (Config::drift_weak_sigma, s_w
// [m] after 1 m). Measured: docs/measurements.md, "Covariances".
//
// Only absolute covariances get it: the window's joint covariance (relative_covariance)
// does not, as within a window the relative poses are measured (docs/measurements.md: consistent).
#include <vector>

#include "form/config.hpp"
#include "form/lie.hpp"

namespace form {

struct DriftRates {
  double position = 0.0;       // s_p: position sigma after 1 m travelled [m]
  double rotation = 0.0;       // s_r: rotation sigma after 1 m travelled [rad]
  double turn_position = 0.0;  // t_p: position sigma after 1 rad turned [m]
  double turn_rotation = 0.0;  // t_r: rotation sigma after 1 rad turned [rad]
  double weak_position = 0.0;  // s_w: position sigma after 1 m along a weak direction [m]
  bool zero() const {
    return position == 0 && rotation == 0 && turn_position == 0 && turn_rotation == 0 && weak_position == 0;
  }
};

// The rates of Config (drift_sigma, drift_sigma_deg, drift_turn_sigma, drift_turn_sigma_deg,
// drift_weak_sigma).
DriftRates drift_rates(const Config& c);

// Where a pose is along the run: its pose and the path length [m] and summed turning
// [rad] from the first scan to it, scan by scan.
struct PathPose {
  Pose pose = Pose::Identity();
  double distance = 0.0;
  double turn = 0.0;
  // The scan's weak direction in its sensor axes times sqrt(weakness), zero where none is weak.
  Eigen::Vector3d weak = Eigen::Vector3d::Zero();
};

// The next scan's PathPose: `pose` after `prev`, the step's chord and rotation angle added.
PathPose path_step(const PathPose& prev, const Pose& pose);

// Q of one step of `d` metres travelled and `a` radians turned, ending at a scan whose
// weak direction is `weak` (PathPose::weak).
Matrix6d drift_step(double d, double a, const DriftRates& r, const Eigen::Vector3d& weak = Eigen::Vector3d::Zero());

// The drift of the newer pose: the older one's drift Q carried by `rel` (the newer pose in
// the older one's frame), plus the step's Q.
Matrix6d accumulate_drift(const Matrix6d& Q, const Pose& rel, double d, double a, const DriftRates& r,
                          const Eigen::Vector3d& weak = Eigen::Vector3d::Zero());

// Drift of every pose of a chain relative to the first (zero there), stepping from each
// pose to the next: poses sorted along the run (a window, by scan id).
std::vector<Matrix6d> drift_along(const std::vector<PathPose>& poses, const DriftRates& r);

}  // namespace form
