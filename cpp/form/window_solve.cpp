// Sec. III-B: the ICP loop on the semi-linearized window and the full solve, with the
// newest pose's prediction prior and (estimate_scan_velocity) its velocity; the second
// scan's start is in second_scan.cpp, the covariances of the solution in window_covariance.cpp.
#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "form/distortion_covariance.hpp"
#include "form/estimator_impl.hpp"
#include "form/scan_motion.hpp"
#include "form/velocity_prior.hpp"

namespace form {
namespace {

// How many earlier ICP poses are checked for a cycle (cycles of up to this period). Pose and
// velocity together can cycle with a period of 6 (measured: a campus/vlp16 walk's scan at
// the 30 iterations' cap with 4).
constexpr int kCycleMemory = 8;
bool returns_to(const std::array<Pose, kCycleMemory>& seen, int num_seen, const Pose& pose, double threshold) {
  for (int i = 0; i < std::min(num_seen, kCycleMemory); ++i) {
    if (local(seen[static_cast<size_t>(i)], pose).norm() < threshold) return true;
  }
  return false;
}

// The information of the first n rows and columns with the others marginalized out.
Eigen::MatrixXd pose_information(const Eigen::MatrixXd& H, int n) {
  const int m = static_cast<int>(H.rows()) - n;
  if (m <= 0) return H;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(H.bottomRightCorner(m, m));
  return H.topLeftCorner(n, n) - H.topRightCorner(n, m) * ldlt.solve(H.bottomLeftCorner(m, n));
}
}  // namespace

// The newest pose's weak prior on its prediction (Config::prediction_sigma). Only while
// the scan is registered: it regularizes the ICP step, and later solves keep what the
// matches could not move.
LinearTerm Estimator::Impl::prediction_prior(int k, const Pose& predicted) const {
  LinearTerm t;
  if (config.prediction_sigma <= 0) return t;
  const double sr = config.prediction_sigma_deg * std::numbers::pi / 180.0, st = config.prediction_sigma;
  t.scans = {k};
  t.lin = {predicted};
  t.H = Eigen::MatrixXd::Zero(6, 6);
  t.H.diagonal() << Eigen::Vector3d::Constant(1.0 / (sr * sr)), Eigen::Vector3d::Constant(1.0 / (st * st));
  t.b = Eigen::VectorXd::Zero(6);
  return t;
}

// The newest scan's velocity prior: the previous sweeps' velocity (what it was deskewed
// with), uncertain by the window's RMS velocity change per sweep (distortion_covariance.hpp).
// Measured against twice that (the two sweeps between the chord and the newest sweep):
// as good on handheld and ATV motion, and it keeps the corridor's unobservable axis and
// sparse sensors from following noise (corridor RTE_1 0.25 -> 0.08 m, docs/measurements.md).
ScanMotionPrior Estimator::Impl::scan_motion_prior() const {
  ScanMotionPrior p;
  const WindowScan& s = scans.back();
  const WindowScan& prev = scans[scans.size() - 2];
  const double T = s.stamp - prev.stamp;
  p.velocity = s.velocity;
  p.velocity_sigma = velocity_change_sigma(scans.size() - 1, T);  // the scans before the newest
  const double sr = config.prediction_sigma_deg * std::numbers::pi / 180.0, st = config.prediction_sigma;
  if (sr > 0 && st > 0) p.pose_sigma << Eigen::Vector3d::Constant(sr), Eigen::Vector3d::Constant(st);
  return p;
}

// The earlier window poses the newest sweep's motion curve passes through
// (Config::scan_motion_history): the consecutive scans just before it, at the poses `w`
// holds during the ICP loop (the last full solve's).
ScanMotionCurve Estimator::Impl::scan_motion_curve(const Window& w) const {
  ScanMotionCurve c;
  const size_t n = scans.size();
  c.period = n >= 2 ? scans[n - 1].stamp - scans[n - 2].stamp : 0.0;
  for (int j = 0; j < config.scan_motion_history && static_cast<size_t>(j) + 1 < n; ++j) {
    const WindowScan& s = scans[n - 2 - static_cast<size_t>(j)];
    if (s.id != scans.back().id - 1 - j || !(s.stamp < scans.back().stamp)) break;
    c.t[static_cast<size_t>(j)] = s.stamp - scans.back().stamp;
    c.poses[static_cast<size_t>(j)] = w.poses[n - 2 - static_cast<size_t>(j)];
    ++c.previous;
  }
  return c;
}

// The RMS velocity change per sweep of the first n window scans, as the uncertainty of a
// velocity over a sweep of T seconds.
Vector6d Estimator::Impl::velocity_change_sigma(size_t n, double T) const {
  const std::vector<DistortionScan> window = motion_history(n);
  const Vector6d var = velocity_change_variance(window);
  // Before two earlier poses exist nothing predicts the velocity: leave it to the data.
  constexpr double kUnknown = 1e3;
  Vector6d sigma;
  for (int i = 0; i < 6; ++i) {
    sigma[i] = window.size() < 2 ? kUnknown : std::sqrt(std::max(var[i] / std::max(T * T, 1e-6), 1e-6));
  }
  return sigma;
}

// Whether the newest scan's velocity is worth estimating: only when the angular velocity
// changes quickly (the prior's RMS change per sweep over Config::scan_velocity_gate_deg).
// Where it does not (cars) the previous sweeps' velocity, repaired with the chord to the
// next pose, is better than the scan's own estimate (measured, docs/measurements.md: deskew).
bool Estimator::Impl::velocity_gate_open(const Vector6d& velocity_sigma) const {
  return velocity_sigma.head<3>().norm() > config.scan_velocity_gate_deg * std::numbers::pi / 180.0;
}

// Config::sweep_midpoint_scale: every linked sweep's midpoint offset is solved in the full
// solve, under its zero-mean prior with sigma the scale times the window's RMS velocity
// change per sweep (its curve's poses sample the motion once a sweep: what they miss
// within one grows with how fast the velocity changes), times (T / 0.1 s)^2 for a sweep of
// T seconds: the scale is the one at 10 Hz, and what the curve misses grows two powers of T
// faster than that change (measured against a fixed scale: 5 Hz, 8 walks and rides, RTE_1
// x0.863, RTE_30 x0.867; 20 Hz x0.964, RTE_30 x1.082; docs/measurements.md). Returns whether any is.
bool Estimator::Impl::free_midpoints(Window& w) const {
  if (config.sweep_midpoint_scale <= 0 || w.links.empty() || config.disable_smoothing) return false;
  const Vector6d var = velocity_change_variance(motion_history(w.poses));
  // Floors: a millidegree and a tenth of a millimetre (a window at constant velocity).
  constexpr double kFloorRad = 1.7e-5, kFloorM = 1e-4;
  Vector6d information;
  for (int i = 0; i < 6; ++i) {
    const double sigma = std::max(config.sweep_midpoint_scale * std::sqrt(var[i]), i < 3 ? kFloorRad : kFloorM);
    information[i] = 1.0 / (sigma * sigma);
  }
  constexpr double kReferenceSweep = 0.1;  // [s]
  int block = w.size();
  for (SweepLink& l : w.links) {
    if (l.next < 0 || !l.midpoint) continue;
    l.midpoint_block = block++;
    const double r = l.dt[0] / kReferenceSweep;
    l.midpoint_information = information / (r * r * r * r);
  }
  return block > w.size();
}

// Sec. III-B: ICP iterations on the semi-linearized window, then the full solve.
void Estimator::Impl::optimize(int k) {
  const int kslot = static_cast<int>(scans.size()) - 1;
  Window w = view();
  w.deskewed.swap(window_deskewed);  // the storage only: no slot is valid in a new window
  w.linked.swap(window_linked);
  std::vector<char> variable(scans.size(), config.disable_smoothing ? 0 : 1);
  // The gauge: match factors only fix the poses relative to each other, and the marginal
  // prior fixes the absolute frame ever more weakly as the run ages (its linearization
  // point falls behind), so a free window drifts as a whole between scans (measured: the
  // oldest pose moved 7.6 mm a scan after 300 scans, 0.04 mm after 50). Holding the
  // oldest pose, which has been smoothed longest, ties the window to the world frame.
  if (kslot > 0) variable[0] = 0;
  variable[static_cast<size_t>(kslot)] = 1;

  // Previous matches and the prior do not touch scan k: linearize them once per scan.
  Terms old_terms = make_terms();
  for (const PairFactor& f : factors) old_terms.factors.push_back(&f);
  if (!prior.empty()) old_terms.linear.push_back(&prior);
  LinearTerm cached;
  DenseSystem old_system;
  auto t_cache = Clock::now();
  if (!config.disable_smoothing) {
    old_system = linearize(w, old_terms);
    cached.scans = w.ids;
    cached.lin = w.poses;
    cached.H = old_system.H;
    cached.b = old_system.g;
  }
  // Unless a linked sweep's curve passes through the newest pose, the old terms do not depend
  // on it, and the full solve starts where they were linearized: its first system is theirs
  // plus the new terms'.
  const bool old_system_holds =
      !config.disable_smoothing && std::none_of(w.links.begin(), w.links.end(), [&](const SweepLink& l) {
        return l.passes_through(kslot);
      });
  stats.ms_semilinear += ms_since(t_cache);

  const std::vector<Pose> smoothed = w.poses;
  const LinearTerm prediction = prediction_prior(k, w.poses[static_cast<size_t>(kslot)]);
  // Poses the loop has already produced: matching can flip a few correspondences back
  // and forth, so the pose cycles between nearby values and never settles. Returning to
  // an earlier pose means the loop has converged as far as matching allows. Each is the
  // pose an iteration started from: with the scan's own motion estimated, its refinement
  // and the window's solve can take the pose back and forth between two values 5 mm apart
  // (remembering the refined pose instead left 24 of 100 forest ATV scans at the 30
  // iterations' cap).
  std::array<Pose, kCycleMemory> seen;
  int num_seen = 0;
  // From the third scan on behind the gate; the second once its loop has converged with
  // both sweeps rigid (start_second_scan_motion).
  bool motion = config.estimate_scan_velocity && scans.back().deskewed() && k >= 2 && kslot >= 2;
  ScanMotionPrior motion_prior = motion ? scan_motion_prior() : ScanMotionPrior{};
  motion = motion && velocity_gate_open(motion_prior.velocity_sigma);
  ScanMotionCurve motion_curve = motion ? scan_motion_curve(w) : ScanMotionCurve{};
  scans.back().velocity_estimated = stats.velocity_estimated = motion;
  bool second_scan_pending = config.estimate_scan_velocity && k == 1 && kslot == 1 && scans[0].id == 0 &&
                             scans[0].deskewed() && scans[1].deskewed();
  // The second scan's loop may run twice as long: it starts from rest, once a run (a 5 Hz
  // forest ATV's reached 30 iterations).
  const int max_iterations = k == 1 ? 2 * config.max_num_rematches : config.max_num_rematches;
  icp_floor_ms = -1.0;
  // Joint deskew: the loop's new matches see the linked sweeps as last deskewed (the
  // cached term carries the old factors' coupling to the newest pose), so the loop costs
  // what it costs without the option; the full solve below moves them.
  std::vector<SweepLink> links = std::move(w.links);
  w.links.clear();
  // The last iteration's pose step, infinite after a change of the matching radius (a
  // wider radius moves the pose further: steps compare at one radius).
  double step_before = std::numeric_limits<double>::infinity();
  double radius_before = 0.0;
  for (int it = 0; it < max_iterations; ++it) {
    auto t0 = Clock::now();
    const auto t_iteration = t0;
    const double radius = match_distance(k, it, radius_before, step_before);
    if (radius != radius_before) step_before = std::numeric_limits<double>::infinity();
    radius_before = radius;
    match_scan(scans.back().features, w.poses[static_cast<size_t>(kslot)], k, planar_map, point_map, radius,
               matches);
    stats.ms_match += ms_since(t0);
    t0 = Clock::now();
    const WeakDirection weak = newest_weak_direction(w, matches.factors, motion);
    update_robust_scale(w, matches.factors, radius, weak.ratio);
    const Pose start = w.poses[static_cast<size_t>(kslot)];
    double velocity_step = 0.0;
    if (motion) {
      WindowScan& s = scans.back();
      hold_weak_velocity(weak, w.poses[static_cast<size_t>(kslot)], motion_prior);
      velocity_step = refine_scan_motion(matches.factors, w, s.raw, s.times, motion_prior, motion_curve, weight(),
                                         point_weight(), robust, w.poses[static_cast<size_t>(kslot)], s.velocity, s.features);
    }
    Terms terms = make_terms();
    for (const PairFactor& f : matches.factors) terms.factors.push_back(&f);
    if (!cached.empty()) terms.linear.push_back(&cached);
    if (!prediction.empty()) terms.linear.push_back(&prediction);
    const Pose before = w.poses[static_cast<size_t>(kslot)];
    // Each iteration starts from the smoothed poses of the last full solve (paper: not
    // from the previous semi-linearized result), keeping only the new pose.
    w.poses = smoothed;
    w.poses[static_cast<size_t>(kslot)] = before;
    stats.semilinear_lm_iterations += solve(w, terms, variable, config.max_lm_iterations).iterations;
    const Pose after = w.poses[static_cast<size_t>(kslot)];
    w.poses = smoothed;
    w.poses[static_cast<size_t>(kslot)] = after;
    stats.ms_semilinear += ms_since(t0);
    stats.icp_iterations = it + 1;
    if (budget_on() && it + 1 == caps.min_icp_iterations) icp_floor_ms = ms_since(scan_start);
    const bool final_radius = radius <= config.max_dist_matching;
    const bool converged = final_radius && local(start, after).norm() + velocity_step < config.new_pose_threshold;
    const bool cycled = !converged && final_radius && returns_to(seen, num_seen, after, config.new_pose_threshold);
    if ((converged || cycled) && second_scan_pending) {
      second_scan_pending = false;
      start_second_scan_motion(w, motion_prior, motion_curve);
      motion = true;
      num_seen = 0;
      step_before = std::numeric_limits<double>::infinity();
      continue;
    }
    if (converged) break;
    if (cycled) {
      stats.icp_cycles = 1;
      break;
    }
    seen[static_cast<size_t>(num_seen % kCycleMemory)] = start;
    ++num_seen;
    const double step = local(before, after).norm();
    if (it + 1 < max_iterations && icp_out_of_time(it + 1, ms_since(t_iteration), step, step_before)) {
      stats.icp_budget_stop = true;
      break;
    }
    step_before = step;
  }
  scans.back().registered = w.poses[static_cast<size_t>(kslot)];
  icp_end_ms = ms_since(scan_start);
  if (icp_floor_ms < 0) icp_floor_ms = icp_end_ms;

  // Full nonlinear solve with every factor relinearized.
  w.links = std::move(links);
  const bool midpoints = free_midpoints(w);
  stats.linked_sweeps =
      static_cast<int>(std::count_if(w.links.begin(), w.links.end(), [](const SweepLink& l) { return l.next >= 0; }));
  const auto t0 = Clock::now();
  // The terms this scan adds: its matches, its prediction, the velocity prior.
  Terms added = make_terms();
  added.robust = robust;  // the scale from the newest matches, for every factor
  for (const PairFactor& f : matches.factors) added.factors.push_back(&f);
  if (!prediction.empty()) added.linear.push_back(&prediction);
  std::vector<LinearTerm> smoothness;
  if (config.velocity_prior_scale > 0 && !config.disable_smoothing) {
    smoothness = window_velocity_prior(motion_history(w.poses), config.velocity_prior_scale);
    for (const LinearTerm& t : smoothness) added.linear.push_back(&t);
  }
  // Filtering ablation: the other poses are fixed, so their factors are constant.
  Terms all = config.disable_smoothing ? make_terms() : old_terms;
  all.robust = robust;
  all.factors.insert(all.factors.end(), added.factors.begin(), added.factors.end());
  all.linear.insert(all.linear.end(), added.linear.begin(), added.linear.end());
  const int lm_cap = caps.max_full_lm_iterations > 0 ? std::min(caps.max_full_lm_iterations, config.max_lm_iterations)
                                                    : config.max_lm_iterations;
  stats.lm_budget_cap = lm_cap < config.max_lm_iterations;
  DenseSystem last;
  long num_matches = 0;
  if (budget_on())
    for (const PairFactor* f : all.factors) num_matches += f->size();
  // Budget: a first iteration predicted to end past the deadline is not started (the window
  // is solved with this scan's matches at the next scan), but never on two scans in a row,
  // so the poses are smoothed at least every other scan. While the window grows the first
  // iteration alone outgrew a VLP-16's budget (measured: 2.5-5.4 ms of 8.2, docs/measurements.md).
  const double predicted_ms = lm_first_matches > 0 ? lm_first_ms * static_cast<double>(num_matches) /
                                                         static_cast<double>(lm_first_matches)
                                                   : 0.0;
  const bool skip = budget_on() && !config.compute_covariance && !config.disable_smoothing &&
                    !full_solve_skipped && predicted_ms > 0.0 && lm_out_of_time(predicted_ms);
  full_solve_skipped = skip;
  auto t_lm = Clock::now();
  double first_ms = -1.0;
  const auto out_of_time = [&](int) {
    const double iteration_ms = ms_since(t_lm);
    t_lm = Clock::now();
    if (first_ms < 0) first_ms = iteration_ms;
    return lm_out_of_time(iteration_ms);
  };
  SolveReport full;
  if (!skip) {
    // The old terms' system is reused when their robust weights are the ones of this solve
    // (the ICP loop re-estimates the scale from the newest matches).
    const bool reuse = old_system_holds && old_terms.robust == robust && !midpoints;
    DenseSystem start;
    if (reuse) {
      start = linearize(w, added);
      start += old_system;
    }
    full = solve(w, all, variable, lm_cap, config.compute_covariance ? &last : nullptr,
                 budget_on() ? std::function<bool(int)>(out_of_time) : std::function<bool(int)>(),
                 reuse ? &start : nullptr);
    // A solve of one iteration asks no deadline: its time is the first iteration's.
    if (first_ms < 0 && full.iterations == 1) first_ms = ms_since(t_lm);
    if (first_ms >= 0) {
      lm_first_ms = first_ms;
      lm_first_matches = num_matches;
    }
  }
  // The covariances are the poses': the midpoints are marginalized out.
  if (midpoints && config.compute_covariance && !skip) last.H = pose_information(last.H, 6 * w.size());
  for (SweepLink& l : w.links) l.midpoint_block = -1;
  stats.full_lm_iterations = full.iterations;
  stats.lm_budget_stop = full.stopped || skip;
  store(w);
  stats.ms_full += ms_since(t0);
  solve_end_ms = ms_since(scan_start);
  if (config.compute_covariance) {
    // The velocity prior steers the estimate but its sigma is a rule of thumb, not a noise
    // model: the covariances keep the information of the matches and the other priors.
    const std::vector<const LinearTerm*> priors(all.linear.begin(), all.linear.end() - static_cast<long>(smoothness.size()));
    for (const LinearTerm& t : smoothness) remove_information(w, t, last.H);
    update_covariance(last, w, variable, priors);
  }
  w.deskewed.swap(window_deskewed);
  w.linked.swap(window_linked);
}

}  // namespace form
