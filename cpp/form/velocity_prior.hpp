#pragma once
// Beyond the paper: a soft constant-velocity prior between consecutive window poses. A sweep
// that moves leaves its velocity to be estimated from the same keypoints as its pose, so the
// poses of fast-moving sweeps are less determined than those of rigid ones; the prior adds
// what the motion itself says: the body velocity changes little from one sweep to the next.
//
// For three consecutive scans a, b, c the residual is the velocity change over one sweep,
// nu = (local(X_b, X_c) / dt_bc - local(X_a, X_b) / dt_ab) * dt_bc (a constant body velocity
// gives the same twist in successive body frames), weighted by 1 / sigma^2 per component.
#include <vector>

#include "form/distortion_covariance.hpp"
#include "form/lie.hpp"
#include "form/smoother.hpp"

namespace form {

// The velocity change of a, b, c over one sweep (the residual above).
Vector6d velocity_change(const DistortionScan& a, const DistortionScan& b, const DistortionScan& c);

// One linear term per run of three consecutive scans in `scans` (sorted by id), linearized at
// their poses; sigma is the standard deviation of nu per component ([rad; m], all > 0).
std::vector<LinearTerm> velocity_prior_terms(const std::vector<DistortionScan>& scans, const Vector6d& sigma);

// The terms for the window's poses with sigma = scale x their RMS velocity change per sweep
// (velocity_change_variance), floored at 1 mrad and 2 mm: a steady sensor's RMS change tends
// to zero, and a prior that tight would hold the poses against a real change of motion.
std::vector<LinearTerm> window_velocity_prior(const std::vector<DistortionScan>& window, double scale);

}  // namespace form
