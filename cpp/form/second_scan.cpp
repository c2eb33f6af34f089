// The start of a run: the second scan, whose pose is predicted from rest and whose
// velocity nothing earlier predicts (its ICP schedule and its velocity's two stages; the
// loop itself is in window_solve.cpp).
#include <algorithm>

#include "form/estimator_impl.hpp"
#include "form/scan_motion.hpp"

namespace form {

// estimate_scan_velocity on the second scan. Its pose is predicted from rest, and nothing
// is known of the first sweep's motion, so its ICP loop first converges with both sweeps
// rigid: a sensor moving at constant velocity distorts both alike, and the relative pose
// comes out right (measured: 0.4 cm off on a car at 10 m/s). Then both are deskewed with
// the chord between the two poses (the velocity they share at constant velocity), the map
// is rebuilt, and the loop goes on estimating the second scan's velocity from there
// against the first sweep as deskewed. Estimating it from the start instead, against the
// rigid first sweep, is biased towards that sweep's zero velocity (on a car 0.0 against
// 9.8 m/s, the relative pose 10 cm off).
void Estimator::Impl::start_second_scan_motion(const Window& w, ScanMotionPrior& prior, ScanMotionCurve& curve) {
  WindowScan &first = scans[0], &second = scans[1];
  const Vector6d chord = velocity_between(w.poses[0], first.stamp, w.poses[1], second.stamp);
  first.velocity = second.velocity = chord;
  deskew(first.raw, first.times, chord, first.features);
  deskew(second.raw, second.times, chord, second.features);
  rebuild_map(config.max_dist_matching);
  prior = scan_motion_prior();
  curve = scan_motion_curve(w);
  second.velocity_estimated = stats.velocity_estimated = true;
}

// The third scan's gate decides for the second one too (it has been estimated before
// any gate could): where it is shut, the second sweep loses its estimate and is
// repaired with the chords like the first (redeskew_window), so cars keep the deskew
// the gate chose for them. Before the map for the third scan is built, at `stamp`.
void Estimator::Impl::settle_second_scan(double stamp) {
  if (next_id != 2 || scans.size() != 2 || scans[1].id != 1 || !scans[1].velocity_estimated) return;
  if (!velocity_gate_open(velocity_change_sigma(2, stamp - scans[1].stamp))) scans[1].velocity_estimated = false;
}

// Sec. III-B matches within delta_match (max_dist_matching) throughout. The second scan's
// pose is predicted from rest, and a sensor that is already moving can be a metre or more
// from that guess (10 m/s at 10 Hz): matching only within delta_match, its ICP settled on a
// wrong alignment (measured: urban / pandarxt32 car without distortion, scan 1 at -0.52 m
// for +1.06 m, RTE_1 of the run 0.159 m against 0.003 with a 1.2 m radius). So that scan's
// loop starts at kStartMatchFactor x delta_match (3.2 m by default: 32 m/s at 10 Hz, 16 m/s
// at 5 Hz) and halves the distance once the pose has settled at the current one (its step
// under kLevelSettled x the radius), down to delta_match; it only stops once there, and the
// last iteration the loop may run is at delta_match whatever the schedule. Halving every
// iteration instead left a 5 Hz car (2 m a sweep) 1.2 m off: urban/hdl64 without distortion,
// RTE_1 0.172 m against 0.002. `radius_before` and `step_before` are the last iteration's.
double Estimator::Impl::match_distance(int k, int iteration, double radius_before, double step_before) const {
  constexpr double kStartMatchFactor = 4.0, kLevelSettled = 0.05;
  const double d = config.max_dist_matching;
  if (k != 1 || iteration + 1 >= config.max_num_rematches) return d;
  if (iteration == 0) return kStartMatchFactor * d;
  return step_before < kLevelSettled * radius_before ? std::max(d, 0.5 * radius_before) : radius_before;
}

}  // namespace form
