// The newest matches' statistics, taken each ICP iteration: their whitened residuals, the
// automatic robust kernel scale (robust_kernel.hpp) and the weak direction of their normals
// (weak_direction.hpp), which widens that scale's floor and holds the estimated velocity.
#include <algorithm>
#include <cmath>

#include "form/estimator_impl.hpp"

namespace form {

// The whitened residual magnitudes of `fs` at the window's poses, into robust_planar and
// robust_point (scratch: for the robust scale and the covariance's variance of unit weight).
void Estimator::Impl::collect_whitened_residuals(const Window& w, const std::vector<PairFactor>& fs) {
  robust_planar.clear();
  robust_point.clear();
  for (const PairFactor& f : fs) {
    const int q = w.slot(f.query_scan), m = w.slot(f.map_scan);
    if (q < 0 || m < 0) continue;
    append_whitened_residuals(f, *w.features[static_cast<size_t>(q)], *w.features[static_cast<size_t>(m)],
                              w.poses[static_cast<size_t>(q)], w.poses[static_cast<size_t>(m)], config.feature_sigma,
                              config.point_sigma, robust_planar, robust_point);
  }
}

// The weak direction of the matched normals of `fs` (weak_direction.hpp), for the rules
// that use it; ratio 1 when none does.
WeakDirection Estimator::Impl::newest_weak_direction(const Window& w, const std::vector<PairFactor>& fs,
                                                   bool motion) const {
  const bool floor_rule = config.robust_weak_ratio > 0.0 && config.robust_scale_floor < 1.0 && robust.active() &&
                          config.robust_scale <= 0;
  const bool hold_rule = motion && config.scan_velocity_weak_ratio > 0.0;
  if (!floor_rule && !hold_rule) return {};
  return weak_direction(window_normal_scatter(w, fs));
}

// Config::scan_velocity_weak_ratio: ScanMotionPrior::translation_hold, the velocity
// prior's information along the weak direction `d` of the newest matches times up to
// 10^4 (weakness, weak_direction.hpp: smoothly from none at the ratio to all at a third of
// it). `pose`: the newest scan's, whose frame the velocity is in.
void Estimator::Impl::hold_weak_velocity(const WeakDirection& d, const Pose& pose, ScanMotionPrior& prior) const {
  prior.translation_hold.setZero();
  const double a = weakness(d.ratio, config.scan_velocity_weak_ratio);
  if (a <= 0.0) return;
  const Eigen::Vector3d axis = pose.linear().transpose() * d.axis;  // scan frame
  const Eigen::Vector3d s2 = prior.velocity_sigma.tail<3>().cwiseAbs2();
  const double info = 1.0 / axis.cwiseAbs2().dot(s2);
  prior.translation_hold = (std::pow(1e4, a) - 1.0) * info * axis * axis.transpose();
}

// The automatic scale from the whitened residuals of `fs` at the window's poses, matched
// within `radius`. Wider than delta_match (the second scan, predicted from rest) the
// scale is at least that radius: residuals up to it are expected there, and a tighter
// kernel kept whatever agreed with rest, traffic moving along with the sensor (measured:
// urban / hdl64 car among 30 moving objects, the first step 1.26 m off; 2.8 cm with this).
// The floor widens where one direction of the translation is weak (weak_direction.hpp),
// and the scale where more than robust_outlier_fraction of the matches would be turned
// down: a prediction far off (a spin that stops) leaves the true matches there.
// `weak_ratio`: the newest matches' (newest_weak_direction).
void Estimator::Impl::update_robust_scale(const Window& w, const std::vector<PairFactor>& fs, double radius,
                                          double weak_ratio) {
  if (!robust.active() || config.robust_scale > 0) return;
  collect_whitened_residuals(w, fs);
  const double floor = floor_for_weak_direction(config.robust_scale_floor, weak_ratio, config.robust_weak_ratio);
  robust.planar_scale =
      automatic_robust_scale(robust.kernel, robust_planar, 1, floor, config.robust_outlier_fraction);
  robust.point_scale =
      automatic_robust_scale(robust.kernel, robust_point, 3, floor, config.robust_outlier_fraction);
  if (radius > config.max_dist_matching) {
    robust.planar_scale = std::max(robust.planar_scale, radius / config.feature_sigma);
    robust.point_scale = std::max(robust.point_scale, radius / config.point_sigma);
  }
}

}  // namespace form
