#pragma once
// Beyond the paper: the newest scan's velocity estimated from its own distortion. A sweep
// is measured while the sensor moves, and the velocity of the earlier sweeps predicts that
// motion poorly when it changes quickly: on the simulator's ground truth, for handheld
// motion the angular velocity two sweeps back is off by 0.22 rad/s RMS, worse than
// assuming no rotation at all (0.15); ATV 0.55 against 0.36 (docs/measurements.md, "Choices made by
// measurement"). The points tell the velocity apart from the pose, because a point
// measured tau after the sweep start moves with d(pose) + tau d(velocity). So the newest
// pose and its velocity are refined together against the map (the other poses held),
// with a prior on the velocity from the window's own motion.
#include <array>
#include <span>

#include "form/deskew.hpp"
#include "form/factors.hpp"
#include "form/smoother.hpp"
#include "form/sweep_curve.hpp"

namespace form {

struct ScanMotionPrior {
  Vector6d velocity = Vector6d::Zero();            // predicted body velocity [rad/s; m/s]
  Vector6d velocity_sigma = Vector6d::Ones();      // its standard deviation
  Vector6d pose_sigma = Vector6d::Constant(0.1);   // damping of the pose step [rad; m]
  // Extra information on the velocity's translation (scan frame) towards the prediction:
  // along a direction the matches leave weak the sweep's distortion cannot tell the
  // velocity from the pose, and the chord between the poses is the better estimate there.
  Eigen::Matrix3d translation_hold = Eigen::Matrix3d::Zero();
};

// The motion within the newest sweep. With no earlier poses, constant velocity; with one or
// two (Config::scan_motion_history), the polynomial (sweep_curve.hpp) through them, the sweep
// start and the next sweep's start, placed at pose (+) velocity * period: a sensor whose
// velocity changes within the sweep (a bump, a step) follows a curve, and the window's
// smoothed poses say how it bends.
struct ScanMotionCurve {
  double period = 0.1;                     // the sweep's time, to the next start [s]
  int previous = 0;                        // earlier poses used (0-2)
  std::array<double, 2> t{};               // their times relative to the sweep start (< 0)
  std::array<Pose, 2> poses{Pose::Identity(), Pose::Identity()};  // their world poses (held)
};

// The curve for the sweep at `pose` moving at `velocity` (the chord to the next start).
SweepCurve scan_motion_curve(const ScanMotionCurve& c, const Pose& pose, const Vector6d& velocity);

// One Gauss-Newton step on (pose, velocity) of the newest scan over its
// match factors `factors` (query = that scan; map scans at their window poses): residuals
// of the keypoints `raw` deskewed along the curve at (pose, velocity) (times `times`),
// robust weights as the solver's. Updates pose and velocity and writes the keypoints
// deskewed at the new ones to `deskewed`. Returns the norm of the velocity increment times
// the sweep's time span (comparable with a pose step), 0 when the step failed.
double refine_scan_motion(std::span<const PairFactor> factors, const Window& w, const Features& raw,
                          const FeatureTimes& times, const ScanMotionPrior& prior, const ScanMotionCurve& curve,
                          double planar_weight, double point_weight, const RobustLoss& loss, Pose& pose,
                          Vector6d& velocity, Features& deskewed);

}  // namespace form
