#pragma once
// Beyond the paper: motion compensation within a sweep. Each keypoint was measured at
// its own time tau after the sweep start; with the sensor moving at a constant body
// velocity over the sweep, the point in the sweep-start frame is Exp(tau * v) p. The
// velocity comes from the window's own (smoothed) poses, so when the smoother moves
// them the stored keypoints are deskewed again, repaired like the map.
#include <vector>

#include "form/features.hpp"
#include "form/lie.hpp"
#include "form/sweep_curve.hpp"

namespace form {

// Body-frame velocity [rad/s; m/s] that carries pose a (at ta) to pose b (at tb).
Vector6d velocity_between(const Pose& a, double ta, const Pose& b, double tb);

// Body-frame velocity of `own` from the poses before and after it: the least-squares slope
// of the three poses in the tangent space of `own` (for evenly spaced stamps the central
// difference). Exact at constant velocity, and for evenly spaced stamps the velocity at
// `own`'s time at constant acceleration; over twice the baseline of the chord to `next`, its
// noise from the poses' errors is half the chord's.
Vector6d velocity_through(const Pose& prev, double t_prev, const Pose& own, double t_own, const Pose& next,
                          double t_next);

// Sensor motion from the sweep start to tau seconds later, at constant velocity.
inline Pose motion_at(const Vector6d& velocity, double tau) { return retract(Pose::Identity(), tau * velocity); }

// Per-keypoint measurement times, offsets from the sweep start [s].
struct FeatureTimes {
  std::vector<float> planar;
  std::vector<float> point;
  bool empty() const { return planar.empty() && point.empty(); }
};

// Times of the features of `scan` (from scan.times at each feature's grid cell); empty
// when the scan carries no per-point times or all its features share one time.
FeatureTimes feature_times(const Scan& scan, const Features& features);

// out = raw with every point (and normal) moved to the sweep-start frame.
void deskew(const Features& raw, const FeatureTimes& times, const Vector6d& velocity, Features& out);
// The same along a curve (sweep_curve.hpp): the point measured at tau moves by motion.at(tau).
void deskew(const Features& raw, const FeatureTimes& times, const SweepMotion& motion, Features& out);

}  // namespace form
