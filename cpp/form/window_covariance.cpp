// The covariances of the window after the full solve (beyond the paper; docs/measurements.md,
// "Covariances"): calibrated information, the distortion consider term, the held pose.
#include <cmath>

#include "form/distortion_covariance.hpp"
#include "form/drift.hpp"
#include "form/estimator_impl.hpp"

namespace form {

namespace {
// The ratio (weak_direction.hpp) below which a direction counts as weak for the covariance:
// the robust floor's default; fully weak at a third of it (a corridor's axis: 0.015-0.04).
constexpr double kWeakRatio = 0.1;

// The weak direction of the newest matches' normals at the solved poses; none (ratio 1)
// without planar matches, where no direction stands out.
WeakDirection matched_weak_direction(const Window& w, const std::vector<PairFactor>& fs) {
  const Eigen::Matrix3d scatter = window_normal_scatter(w, fs);
  if (scatter.trace() <= 0.0) return {};
  return weak_direction(scatter);
}

// The robust spread of the whitened point-to-plane residuals of the matches in `fs` whose
// map normal (world) lies within 45 deg of `axis`; 0 with fewer than 10 of them.
double axis_spread(const Window& w, const std::vector<PairFactor>& fs, const Eigen::Vector3d& axis, double sigma) {
  std::vector<double> r;
  for (const PairFactor& f : fs) {
    const int q = w.slot(f.query_scan), m = w.slot(f.map_scan);
    if (q < 0 || m < 0) continue;
    const Features &query = *w.features[static_cast<size_t>(q)], &map = *w.features[static_cast<size_t>(m)];
    const Pose &Xq = w.poses[static_cast<size_t>(q)], &Xm = w.poses[static_cast<size_t>(m)];
    for (const Match& x : f.planar) {
      const double c = axis.dot(Xm.linear() * map.planar_normals[x.map]);
      if (c * c < 0.5) continue;
      r.push_back(std::abs(planar_residual(Xq, Xm, query.planar_points[x.query], map.planar_points[x.map],
                                           map.planar_normals[x.map])) /
                  sigma);
    }
  }
  return r.size() >= 10 ? robust_spread(r, 1) : 0.0;
}

// PathPose::weak of the newest scan (pose `newest`): the weak axis in its sensor axes times
// sqrt(weakness); zero where no direction is weak.
Eigen::Vector3d drift_weak(const WeakDirection& d, const Pose& newest) {
  const double a = weakness(d.ratio, kWeakRatio);
  if (a <= 0.0) return Eigen::Vector3d::Zero();
  return std::sqrt(a) * (newest.linear().transpose() * d.axis);
}

// F <- T F T with T = I + (c - 1) u u^T on each pose's position block, u = `axis` in that
// pose's sensor axes: the information along the axis times c^2, its cross terms times c.
void scale_along(Eigen::MatrixXd& F, const Window& w, const Eigen::Vector3d& axis, double c) {
  for (size_t s = 0; s < w.poses.size(); ++s) {
    const Eigen::Vector3d u = w.poses[s].linear().transpose() * axis;
    const Eigen::Matrix3d M = Eigen::Matrix3d::Identity() + (c - 1.0) * u * u.transpose();
    const Eigen::Index at = 6 * static_cast<Eigen::Index>(s) + 3;
    F.middleCols<3>(at) = (F.middleCols<3>(at) * M).eval();
    F.middleRows<3>(at) = (M * F.middleRows<3>(at)).eval();
  }
}
}  // namespace

// Covariances of the full solve's solution from its last linearization H (every factor
// and prior; at most one converged step, < 1e-6 relative cost decrease, from the solution:
// re-linearizing cost 35% of the full solve, measured). The solver holds the oldest pose
// (the gauge), so the others get their covariance given it, from H without its block, and
// the held pose's own covariance (from its earlier steps) is carried to them rigidly
// (AnchoredCovariance). With disable_smoothing: only the newest pose, given the fixed
// others. calibrated_covariance rescales F, the information of the match factors alone (H
// minus the constant marginal, first-pose and prediction priors), by the measured spread
// of the residuals and adds the consider term of each scan's deskew error
// (distortion_covariance.hpp).
void Estimator::Impl::update_covariance(const DenseSystem& sys, const Window& w, const std::vector<char>& variable,
                                        const std::vector<const LinearTerm*>& priors) {
  const auto t0 = Clock::now();
  const bool held = !config.disable_smoothing && w.size() > 1 && variable[0] == 0;
  std::vector<int> slots, ids;
  for (int s = held ? 1 : 0; s < w.size(); ++s) {
    if (config.disable_smoothing && variable[static_cast<size_t>(s)] == 0) continue;
    slots.push_back(s);
    ids.push_back(w.ids[static_cast<size_t>(s)]);
  }
  const auto select = [&](const Eigen::MatrixXd& full) {
    Eigen::MatrixXd out(6 * slots.size(), 6 * slots.size());
    for (size_t i = 0; i < slots.size(); ++i)
      for (size_t j = 0; j < slots.size(); ++j)
        out.block<6, 6>(6 * static_cast<int>(i), 6 * static_cast<int>(j)) = full.block<6, 6>(6 * slots[i], 6 * slots[j]);
    return out;
  };
  const Eigen::MatrixXd H = select(sys.H);
  // Used by the calibration and the drift only.
  const WeakDirection weak = config.calibrated_covariance ? matched_weak_direction(w, matches.factors) : WeakDirection{};
  WindowCovariance conditional;
  if (!config.calibrated_covariance) {
    conditional = WindowCovariance(H, ids, config.covariance_scale);
  } else {
    // F = H minus the priors' (constant) information.
    Eigen::MatrixXd F = sys.H;
    for (const LinearTerm* t : priors) remove_information(w, *t, F);
    // Variance of unit weight: the match information assumes feature_sigma; the robust
    // spread (1.4826 MAD) of the newest scan's whitened planar residuals says how large
    // they are (measured: without it a car drive's NEES is 1.0-1.7, with it 4-6; docs/measurements.md).
    collect_whitened_residuals(w, matches.factors);
    const double spread = robust_planar.size() >= 10 ? robust_spread(robust_planar, 1) : 0.0;
    const double k = spread > 0 ? 1.0 / (spread * spread) : 1.0;
    // Along a weak direction the information rests on the few matches facing it, whose
    // residuals are larger than the rest (os0-128 corridor: median 0.29 against 0.057 sigma):
    // their own spread is the variance of unit weight there (only ever widening it; weighted
    // by how weak the direction is). Measured: README, "Covariances".
    Eigen::MatrixXd Fs = k * F;
    const double a = weakness(weak.ratio, kWeakRatio);
    if (a > 0.0 && spread > 0.0) {
      const double s_axis = axis_spread(w, matches.factors, weak.axis, config.feature_sigma);
      if (s_axis > spread) scale_along(Fs, w, weak.axis, std::pow(spread / s_axis, a));
    }
    const Eigen::MatrixXd Hs = sys.H - F + Fs;  // the priors, plus F rescaled
    F = std::move(Fs);
    // Scans deskewed with the previous sweeps' velocity: the lagged model; scans whose
    // velocity was estimated (estimate_scan_velocity): its error as checked against the
    // chords (measured, docs/measurements.md: the lagged model there was conservative, rel1 NEES 1.0-3.6;
    // the estimate's own posterior treats the residuals as independent, like the
    // information, and was overconfident 10x-500x).
    // The velocity changes read from the smoothed poses and from the poses the ICP loops
    // registered, the larger per component: the smoothed ones are smoother than the sweeps
    // were deskewed with on car drives (more so with the velocity prior), the registered
    // ones read less on some ATV scans. Measured, docs/measurements.md.
    const Matrix6d lagged = distortion_covariance(motion_history(scans.size()))
                                .cwiseMax(distortion_covariance(registered_history(scans.size())));
    std::vector<Vector6d> checks;
    for (const WindowScan& s : scans)
      if (s.velocity_estimated && s.velocity_check) checks.push_back(*s.velocity_check);
    const Matrix6d estimated = checks.empty() ? isotropic_blocks(lagged) : estimated_distortion_covariance(checks);
    std::vector<Matrix6d> D;
    // A sweep deskewed in the smoother (joint_deskew) has its deskew as a function of the
    // poses, so the information holds its error: no offset (measured, rel5 NEES handheld
    // 1.6, ATV 11.8 with none; 1.0 / 9.0 with the estimate's D: conservative 6x on handheld).
    for (int s : slots) {
      const WindowScan& x = scans[static_cast<size_t>(s)];
      // Only while it is linked: a sweep past the newest joint_deskew_sweeps keeps the
      // keypoints of its last solve, whose deskew error is then as fixed as any other's.
      // Measured (README, "Covariances"): with D = 0 there the smoothed poses' absolute NEES
      // without drift was 14-12400, with the estimate's D 0.3-890; a quarter of the
      // relative covariance to the next pose at its last linked solve (its motion's error)
      // left them at 6-1460.
      const bool solved_with_poses = x.joint && linked(static_cast<size_t>(s));
      D.push_back(solved_with_poses ? Matrix6d::Zero() : x.velocity_estimated ? estimated : lagged);
    }
    conditional = WindowCovariance(select(Hs), select(F), std::move(D), ids, config.covariance_scale);
  }
  if (held) {
    cov = AnchoredCovariance(std::move(conditional), w.ids[0], w.poses[0], scans[0].covariance, w.ids, w.poses);
  } else {
    cov = AnchoredCovariance(std::move(conditional));
  }
  // Each covariance at this step; the oldest keeps its own for when it is held. The
  // absolute ones also get the drift from the held pose along the window (drift.hpp), which
  // the held pose's own covariance already holds up to it: the joint covariance, and so
  // relative_covariance, stays without it.
  const Eigen::MatrixXd all = cov.joint(ids);
  std::vector<PathPose> path(scans.size());
  for (size_t s = 0; s < scans.size(); ++s) {
    WindowScan& x = scans[s];
    if (x.path_distance < 0) {  // the newest: its step from the previous window scan
      const PathPose p = s == 0 ? PathPose{w.poses[s]} : path_step(path[s - 1], w.poses[s]);
      x.path_distance = p.distance;
      x.path_turn = p.turn;
      x.path_weak = drift_weak(weak, w.poses[s]);
    }
    path[s] = {w.poses[s], x.path_distance, x.path_turn, x.path_weak};
  }
  // No drift without a held pose (the first scan; disable_smoothing, whose covariance is
  // conditional on the fixed poses) or with the information alone.
  const DriftRates rates = drift_rates(config);
  const bool drifts = held && config.calibrated_covariance && !rates.zero();
  const std::vector<Matrix6d> drift = drifts ? drift_along(path, rates) : std::vector<Matrix6d>(scans.size(), Matrix6d::Zero());
  for (size_t i = 0; i < slots.size(); ++i) {
    const size_t s = static_cast<size_t>(slots[i]);
    scans[s].covariance = all.block<6, 6>(6 * static_cast<int>(i), 6 * static_cast<int>(i)) + drift[s];
  }
  stats.ms_covariance = ms_since(t0);
}

}  // namespace form
