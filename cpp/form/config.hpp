#pragma once
// One flat configuration struct. Defaults are the paper's (Table "FORM System
// Parameters"); names follow the evalio FORM parameters so configs carry over.
#include "form/robust_kernel.hpp"

namespace form {

struct Config {
  // --- Feature extraction (Sec. III-A) ---
  int neighbor_points = 5;           // N_neighbor: curvature half-window and feature spacing
  int num_sectors = 6;               // N_sectors per scanline
  double planar_threshold = 1.0;     // delta_planar, on (N_neighbor * kappa)^2, in m^2 (upstream units)
  // Beyond the paper (0: a planar candidate needs every cell within N_neighbor usable).
  // Up to this many of its N_neighbor pairs of row neighbours (p_{i-j}, p_{i+j}) may be
  // broken by a cell without a usable return, the nearest pair never; Eq. (1) is then
  // taken over the intact pairs. A lone dropout no longer removes 11 cells from planar
  // use: +3-10 % planar features on real scans, RTE_1 x0.96 on simulation (docs/measurements.md, Choices).
  int max_invalid_neighbor_pairs = 1;
  int planar_feats_per_sector = 50;  // N_planar
  int point_feats_per_sector = 3;    // N_point (0 = planar-only ablation)
  double radius = 1.0;               // delta_radius for the normal neighbourhood [m]
  int min_points = 5;                // minimum neighbourhood size for a normal
  // Take point features the way the authors' code does (several passes per sector,
  // so more than N_point are taken). Off by default: on the simulated sequences the
  // extra point features add drift (see docs/measurements.md, "Choices made by measurement").
  bool upstream_point_selection = false;
  // Half-width, in columns, of the window searched on the adjacent scanlines for a
  // normal's nearest point; <= 0 searches the whole scanline (the authors' choice).
  int normal_search_columns = 32;
  // A normal's nearest point on an adjacent scanline may lie up to this many `radius`
  // from the feature (the paper sets no bound; 1 until 2026-12-13). A sparse sensor's
  // rows are farther apart than `radius` on far walls and on the ground a few metres
  // out (a VLP-16's 2 deg: 1 m at 29 m), so those features had no normal (docs/measurements.md, Choices).
  double normal_adjacent_reach = 2.0;

  // --- Motion compensation (beyond the paper) ---
  // Deskew keypoints with the window's own velocity (needs per-point times), repaired
  // once the next scan's pose is known. On by default: it removes most of the error of
  // fast motion on every simulated scene but the bumpiest (docs/measurements.md).
  bool deskew = true;
  // Estimate the newest scan's velocity from its own distortion, jointly with its pose
  // (scan_motion.hpp), instead of taking the previous sweeps' velocity. On by default with
  // the gate below: measured, smoothed RTE_1 2.6-12x lower on handheld and ATV motion, and
  // car drives unchanged (the gate keeps their prediction; docs/measurements.md, deskew).
  bool estimate_scan_velocity = true;
  // ... only for scans whose angular velocity changes quickly: the window's RMS change per
  // sweep (the velocity prior's sigma) over this [deg/s] (0 = every scan). Measured, it
  // splits car drives (1.1-3.3 deg/s) from walks and ATV rides (5-43 deg/s), and the
  // estimate only helps the latter (docs/measurements.md, deskew).
  double scan_velocity_gate_deg = 4.0;
  // ... with the motion within that sweep the curve through this many earlier window poses
  // (0-2), its start and the next start: 0 = constant velocity, 1 quadratic, 2 cubic
  // (scan_motion.hpp). Measured on 41 simulated walks and ATV rides, 2 against 1: smoothed
  // RTE_1 x0.95, RTE_30 x0.77, causal RTE_1 x0.90; cars unchanged (docs/measurements.md, deskew).
  int scan_motion_history = 2;
  // ... holding that velocity's translation at its prediction (the chord between the last
  // poses) along a direction the newest matches leave weak: one whose share of the matched
  // normals' information is under this fraction of the middle direction's (fully under a
  // third of it; 0 = off; weak_direction.hpp). A sweep's distortion cannot tell the velocity
  // along it from the pose (a corridor's axis rests on a door frame or the far end, all
  // seen at about one time in the sweep). Measured: 5 Hz corridor / os0-128 walk seed 2,
  // RTE_1 1.85 -> 0.015 m (docs/measurements.md, deskew).
  double scan_velocity_weak_ratio = 0.1;
  // ... and deskew those scans inside the smoother once the next scan is in the window:
  // along the curve through the window poses around the sweep (sweep_curve_nodes), so their
  // keypoints move with the poses being solved (sweep_curve.hpp, sweep_factor.hpp).
  // Measured on 14 simulated walks and ATV rides: smoothed RTE_1 1.5x lower (geometric
  // mean; 1.6-4x on campus), 0.4-0.7x the Hz there (0.6-0.8x since joint_deskew_sweeps);
  // cars unchanged (docs/measurements.md, deskew).
  bool joint_deskew = true;
  // ... along the polynomial through this many window poses (2-6): its own start and the
  // next, then alternately the one before and after (4 = cubic through the previous, own,
  // next and after-next starts; 5 adds the one before the previous). Measured on 17
  // simulated walks and ATV rides against 4: smoothed RTE_1 x0.93 (lower on 14), RTE_30
  // x0.98, 0.91x the Hz; 6 (the third after) drifted, RTE_30 x1.36 (docs/measurements.md, deskew).
  int sweep_curve_nodes = 5;
  // ... for the newest this many sweeps (0 = every sweep whose next scan is in the window,
  // up to max_num_recent_scans); older ones keep the keypoints of their last solve. Their
  // poses have settled, and re-deskewing them cost most of the full solve: measured on 28
  // simulated walks and ATV rides against 0, smoothed RTE_1 x0.97, RTE_30 x0.91, causal
  // x0.99, 0.69-0.74x the time a scan (docs/measurements.md, deskew).
  int joint_deskew_sweeps = 4;
  // ... with a free midpoint per linked sweep (sweep_curve.hpp): the curve's offset half way
  // through the sweep, solved with the poses, under a zero-mean prior of this many times
  // the window's RMS velocity change per sweep (0 = off: the polynomial alone). Measured on
  // 28 simulated walks and ATV rides against 0: smoothed RTE_1 x0.93, RTE_30 x0.85 (ATV
  // rides, forest/hdl64 up to 0.7x), causal x0.98, 1.02-1.07x the time (docs/measurements.md, deskew).
  double sweep_midpoint_scale = 0.1;

  // --- Sensor ---
  double min_range = 1.0;    // [m], returns closer than this are invalid
  double max_range = 100.0;  // [m]

  // --- Matching and ICP (Sec. III-B) ---
  double max_dist_matching = 0.8;    // delta_match [m], also the voxel size of the map
  double new_pose_threshold = 1e-4;  // delta_icp on the current pose change
  int max_num_rematches = 30;        // N_icp

  // --- Smoothing ---
  bool disable_smoothing = false;  // ablation: filter, only the current pose is estimated
  double feature_sigma = 0.1;      // point-to-plane residual standard deviation [m]
  // Point-to-point residual standard deviation [m]. Point features match other scans'
  // samples, not the same surface point, so their residual holds the sampling spacing;
  // 1.0 (not the authors' 0.1) measured best on every simulated scene (docs/measurements.md).
  double point_sigma = 1.0;
  double first_pose_sigma = 1e-3;  // prior on the first pose
  // A weak prior of the newest pose towards its constant-velocity prediction while it is
  // registered (beyond the paper). Matches outweigh it wherever the scene constrains the
  // pose; where it does not (a corridor's axis) it keeps the prediction instead of letting
  // the pose slide (measured, docs/measurements.md). 0 turns it off.
  double prediction_sigma = 0.1;      // translation [m]
  double prediction_sigma_deg = 0.5;  // rotation [deg]
  int max_lm_iterations = 20;      // Levenberg-Marquardt iterations per solve
  // A soft constant-velocity prior between consecutive window poses in the full solve
  // (velocity_prior.hpp, beyond the paper): the velocity change per sweep has sigma = this x
  // the window's RMS change (0 = off). Measured on 16 simulated sequences: smoothed RTE_1
  // x0.87 (cars x0.49-0.90) at the same speed (docs/measurements.md, "Choices").
  double velocity_prior_scale = 2.0;
  // Marginal covariance of the newest pose and of each pose leaving the window, from the
  // information matrix at the solution (docs/measurements.md, "Covariances"). Off by default: it costs
  // a factorization and solves per scan (about 1% of the time per scan, measured).
  bool compute_covariance = false;
  // Covariances calibrated from the run itself: the match information rescaled by the
  // measured spread of the residuals (variance of unit weight), plus the uncertainty of
  // motion distortion, which all residuals of a scan share (distortion_covariance.hpp).
  // false: the information alone at feature_sigma, overconfident by 1.4x (car) to 540x
  // (ATV) on distorted sweeps (measured; docs/measurements.md, "Covariances").
  bool calibrated_covariance = true;
  // Multiplies every covariance (a user-side correction; 1 = as modelled).
  double covariance_scale = 1.0;
  // Drift added to the absolute covariances with calibrated_covariance (not to the relative
  // ones; drift.hpp): a random walk whose sigma after 1 m travelled is drift_sigma [m]
  // (position) and drift_sigma_deg [deg] (rotation), and after 1 rad turned
  // drift_turn_sigma [m] and drift_turn_sigma_deg [deg], and along a direction the newest
  // matches leave weak (a corridor's axis) drift_weak_sigma [m] after 1 m travelled; the
  // variances add up along the run. Defaults fitted on four simulated scenes x 3 seeds: the
  // weak direction alone (README, "Covariances"; the turning's 0.056 m / 0.18 deg until
  // 2026-12-14); all 0 = no drift.
  double drift_sigma = 0.0;
  double drift_sigma_deg = 0.0;
  double drift_turn_sigma = 0.0;
  double drift_turn_sigma_deg = 0.0;
  double drift_weak_sigma = 0.1;

  // --- Robust matching (beyond the paper) ---
  // Kernel on every match residual, in the ICP solves and the full solve (robust_kernel.hpp).
  // Geman-McClure by default: it never hurt on clean simulated sequences and was best or
  // tied on most with moving clutter, where least squares diverged (docs/measurements.md, "Robust matching").
  RobustKernel robust_kernel = RobustKernel::GemanMcClure;
  // Kernel scale c in units of each residual's sigma; 0 = automatic: c = tuning constant *
  // max(robust spread of the newest scan's whitened residuals, floor) (docs/measurements.md, "Robust matching").
  double robust_scale = 0.0;
  // ... whose spread is floored at this many sigma: the automatic scale is never below
  // tuning constant x this (Geman-McClure: 3.8 x 0.25 x feature_sigma = 0.095 m). Measured
  // with the two rules below, 0.5 against 1 on 12 simulated sequences among moving traffic:
  // smoothed RTE_1 x0.57, RTE_30 x0.49; then 0.25 against 0.5 on 17 others: RTE_1 x0.66,
  // RTE_30 x0.58; on 42 clean walks, rides, cars and corridors at 10 and 20 Hz x0.96 /
  // x0.93, on 32 at 5 Hz x0.95 / x0.76 (docs/measurements.md, "Robust matching").
  double robust_scale_floor = 0.25;
  // ... and at least the scale at which no more than this fraction of the newest scan's
  // matches gets under half weight (0 = off). A prediction far off leaves the true matches
  // beyond a tight kernel: without it a 180 deg/s spin that stops was lost at floor 0.5
  // (107 deg off; 7.2 deg with it, as at floor 1).
  double robust_outlier_fraction = 0.1;
  // ... and the floor widens back to 1 where the matched normals' weakest direction has less
  // than this fraction of the middle one's information (full at a third of it; 0 = off;
  // weak_direction.hpp): a corridor's axis rests on a few matches a tight kernel drops
  // (12 corridor walks against floor 1: RTE_1 x1.04 with it; 7 were x1.34 without).
  double robust_weak_ratio = 0.1;

  // --- Keyscans and map (Sec. III-C) ---
  int max_num_keyscans = 50;         // N_key
  int max_num_recent_scans = 10;     // N_recent
  int max_steps_unused_keyscan = 10; // N_marg
  double keyscan_match_ratio = 0.1;  // delta_key
  double min_dist_map = 0.1;         // delta_map [m]

  // --- Execution ---
  int num_threads = 0;  // 0 = all cores
  // Real-time budget per scan [ms] (beyond the paper; 0 = off). Scans over it make the
  // next ones use fewer planar features; ICP and the full solve stop at deadlines within
  // the scan (form/time_budget.hpp).
  // Results then depend on the machine's speed and load: not deterministic.
  double time_budget_ms = 0.0;
  // The budget steers a high quantile of the scan time, mean + this many running standard
  // deviations, and the ICP deadline keeps the same margin for the time after ICP, so few
  // scans end over the budget; 0 steers the mean (about half the scans at the deadline late).
  double time_budget_spread = 1.5;
};

// Throws form::Error naming the first invalid parameter.
void validate(const Config& config);

}  // namespace form
