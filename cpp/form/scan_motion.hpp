#pragma once
// Beyond the paper: the newest scan's velocity estimated from its own distortion. A sweep
// is measured while the sensor moves, and the velocity of the earlier sweeps predicts that
// motion poorly when it changes quickly: on the simulator's ground truth, for handheld
// motion the angular velocity two sweeps back is off by 0.22 rad/s RMS, worse than
// assuming no rotation at all (0.15); ATV 0.55 against 0.36 (README, "Choices made by
// measurement"). The points tell the velocity apart from the pose, because a point
// measured tau after the sweep start moves with d(pose) + tau d(velocity). So the newest
// pose and its velocity are refined together against the map (the other poses held),
// with a prior on the velocity from the window's own motion.
#include <span>

#include "form/deskew.hpp"
#include "form/factors.hpp"
#include "form/smoother.hpp"

namespace form {

struct ScanMotionPrior {
  Vector6d velocity = Vector6d::Zero();            // predicted body velocity [rad/s; m/s]
  Vector6d velocity_sigma = Vector6d::Ones();      // its standard deviation
  Vector6d pose_sigma = Vector6d::Constant(0.1);   // damping of the pose step [rad; m]
};

// One Gauss-Newton step on (pose, velocity) of the newest scan over its
// match factors `factors` (query = that scan; map scans at their window poses): residuals
// of the keypoints `raw` deskewed with `velocity` (times `times`), robust weights as the
// solver's. Updates pose and velocity and writes the keypoints deskewed with the new
// velocity to `deskewed`. Returns the norm of the velocity increment times the sweep's time
// span (comparable with a pose step), 0 when the step failed.
double refine_scan_motion(std::span<const PairFactor> factors, const Window& w, const Features& raw,
                          const FeatureTimes& times, const ScanMotionPrior& prior, double planar_weight,
                          double point_weight, const RobustLoss& loss, Pose& pose, Vector6d& velocity,
                          Features& deskewed);

}  // namespace form
