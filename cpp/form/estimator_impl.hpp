#pragma once
// Internal: the estimator's state, shared by estimator.cpp (the per-scan pipeline and the
// public API) and window_solve.cpp (the ICP loop and the full solve). Not installed.
#include "form/estimator.hpp"

#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <string>

#include "form/covariance.hpp"
#include "form/distortion_covariance.hpp"
#include "form/scan_motion.hpp"
#include "form/deskew.hpp"
#include "form/error.hpp"
#include "form/keyscans.hpp"
#include "form/marginalization.hpp"
#include "form/matching.hpp"
#include "form/motion_prior.hpp"
#include "form/smoother.hpp"
#include "form/time_budget.hpp"
#include "form/voxel_map.hpp"
#include "form/weak_direction.hpp"

namespace form {

using Clock = std::chrono::steady_clock;
inline double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// A scan in the window: its keypoints in its own frame, and which of them are map points.
struct WindowScan {
  int id = 0;
  double stamp = 0.0;
  Pose pose = Pose::Identity();
  Pose registered = Pose::Identity();  // as its ICP loop left it, before any full solve
  Features features;  // what matching and the factors use (deskewed when enabled)
  Features raw;       // keypoints as measured; kept only when deskewing
  FeatureTimes times;
  Vector6d velocity = Vector6d::Zero();  // body velocity over the sweep
  bool velocity_estimated = false;       // from the scan's own distortion (scan_motion.hpp)
  bool joint = false;                    // deskewed in the smoother (Config::joint_deskew)
  SweepCurve joint_curve;                // when joint: the curve `features` were deskewed along
  Vector6d midpoint = Vector6d::Zero();  // its midpoint's offset (Config::sweep_midpoint_scale)
  // ((estimate - chord to the next pose) * sweep time)^2 once the next pose is known, for
  // the covariance (estimated_distortion_covariance).
  std::optional<Vector6d> velocity_check;
  std::vector<int> planar_in_map;
  std::vector<int> point_in_map;
  Matrix6d covariance = Matrix6d::Zero();  // at the last full solve it was free in (compute_covariance)
  double path_distance = -1.0, path_turn = 0.0;  // along the run, for the drift (drift.hpp); -1: not yet
  Eigen::Vector3d path_weak = Eigen::Vector3d::Zero();  // its weak direction for the drift (PathPose::weak)
  bool deskewed() const { return !times.empty(); }
};

struct Estimator::Impl {
  Config config;
  tbb::task_arena arena;
  KeyscanManager keyscans;
  std::vector<WindowScan> scans;   // sorted by id
  // Storage of the scratch of the windows optimize() solves, kept from scan to scan so the
  // linked sweeps' deskewed keypoints and chunk systems are not allocated afresh each time.
  std::vector<Features> window_deskewed;
  std::vector<SweepPairLinearization> window_linked;
  std::vector<PairFactor> factors; // every match factor between window scans
  LinearTerm prior;                // marginal prior (and the first-pose prior)
  VoxelMap planar_map, point_map;
  std::vector<MapEntry> entries;   // scratch for map builds
  ScanMatches matches;
  std::vector<SmoothedPose> finished;
  StampedPose prev1, prev2;
  int next_id = 0;
  int rows = 0, cols = 0;
  Pose current = Pose::Identity();
  ScanStats stats;
  TimeBudgetParams budget_params;
  TimeBudgetState budget;
  BudgetCaps caps;                   // for the scan being registered
  Clock::time_point scan_start;
  double icp_end_ms = 0.0;           // elapsed time in the scan when the ICP loop ended
  double icp_floor_ms = 0.0;         // ... when it had run caps.min_icp_iterations (or ended)
  double solve_end_ms = 0.0;         // ... when the full solve ended
  // The last full solve's first iteration (it includes the first linearization) and the
  // matches it had: the budget predicts the next one from them.
  double lm_first_ms = 0.0;
  long lm_first_matches = 0;
  bool full_solve_skipped = false;   // the last scan's full solve did not run (budget)
  RobustLoss robust;                         // kernel and the scales of the last solve
  std::vector<double> robust_planar, robust_point;  // scratch for the automatic scale
  AnchoredCovariance cov;  // of the last full solve's window (compute_covariance)

  explicit Impl(const Config& c)
      : config(c),
        arena(c.num_threads > 0 ? c.num_threads : tbb::task_arena::automatic),
        keyscans(c),
        planar_map(c.max_dist_matching),
        point_map(c.max_dist_matching) {
    budget_params.budget_ms = c.time_budget_ms;
    budget_params.spread = c.time_budget_spread;
    robust.kernel = c.robust_kernel;
    robust.planar_scale = robust.point_scale = fixed_or_floor_scale();
  }

  bool budget_on() const { return budget_params.budget_ms > 0; }

  // With a budget, N_planar is scaled by the controller's fraction.
  Config extraction_config() const {
    Config c = config;
    c.planar_feats_per_sector = scaled_feature_cap(c.planar_feats_per_sector, caps.feature_fraction);
    return c;
  }

  // Budget: no ICP iteration starts that would end past the deadline (judged by the
  // last iteration's time; form/time_budget.hpp has the rule).
  bool icp_out_of_time(int done, double last_iteration_ms, double last_step, double step_before) const {
    return budget_on() && form::icp_out_of_time(caps, done, ms_since(scan_start) + last_iteration_ms, last_step, step_before);
  }

  // Budget: the full solve's LM loop likewise (it has run one iteration when first asked).
  bool lm_out_of_time(double last_iteration_ms) const {
    return budget_on() && ms_since(scan_start) + last_iteration_ms > caps.lm_deadline_ms;
  }

  // Robust matching: a fixed scale, or before any measurement the floor of the automatic one.
  double fixed_or_floor_scale() const {
    return config.robust_scale > 0 ? config.robust_scale : robust_tuning_constant(config.robust_kernel) * config.robust_scale_floor;
  }
  // The newest matches' statistics (robust_scale.cpp): their whitened residuals, weak
  // direction, the velocity hold along it and the automatic kernel scale.
  void collect_whitened_residuals(const Window& w, const std::vector<PairFactor>& fs);
  WeakDirection newest_weak_direction(const Window& w, const std::vector<PairFactor>& fs, bool motion) const;
  void hold_weak_velocity(const WeakDirection& d, const Pose& pose, ScanMotionPrior& prior) const;
  void update_robust_scale(const Window& w, const std::vector<PairFactor>& fs, double radius, double weak_ratio);

  double weight() const { return 1.0 / (config.feature_sigma * config.feature_sigma); }
  double point_weight() const { return 1.0 / (config.point_sigma * config.point_sigma); }
  Terms make_terms() const {
    Terms t;
    t.weight = weight();
    t.point_weight = point_weight();
    t.robust = robust;
    return t;
  }

  Window view() const {
    Window w;
    for (const WindowScan& s : scans) {
      w.ids.push_back(s.id);
      w.poses.push_back(s.pose);
      w.features.push_back(&s.features);
    }
    if (config.joint_deskew) {
      w.links.resize(scans.size());
      for (size_t i = 0; i < scans.size(); ++i) {
        if (!linked(i)) continue;
        SweepLink& l = w.links[i];
        // Then the scans at these offsets, the first sweep_curve_nodes - 1 of them, where
        // they are in the window and consecutive (ids are sorted and unique, stamps increase).
        constexpr std::array<int, kMaxCurveNodes - 1> kOffsets = {1, -1, 2, -2, 3};
        for (int j = 0; j + 1 < config.sweep_curve_nodes; ++j) {
          const int d = kOffsets[static_cast<size_t>(j)];
          const long at = static_cast<long>(i) + d;
          if (at < 0 || at >= static_cast<long>(scans.size()) || scans[static_cast<size_t>(at)].id != scans[i].id + d) continue;
          l.add_node(static_cast<int>(at), scans[static_cast<size_t>(at)].stamp - scans[i].stamp);
        }
        l.raw = &scans[i].raw;
        l.times = &scans[i].times;
        l.midpoint = config.sweep_midpoint_scale > 0;
        l.midpoint_offset = scans[i].midpoint;
        if (scans[i].joint) l.features_curve = &scans[i].joint_curve;
      }
    }
    return w;
  }
  // Config::joint_deskew: whether window scan i is deskewed in the smoother (its next scan
  // is in the window).
  bool linked(size_t i) const {
    if (!config.joint_deskew) return false;
    // Not before the newest pose is predicted with a velocity (from the third scan): a sweep
    // tied to a pose predicted from rest pulls it off (measured: 0.17-0.9 m on a car's first steps).
    if (next_id < 2) return false;
    const bool has_next =
        i + 1 < scans.size() && scans[i + 1].id == scans[i].id + 1 && scans[i + 1].stamp > scans[i].stamp;
    if (!has_next || !scans[i].deskewed()) return false;
    // Only sweeps whose velocity the gate estimated (fast-changing motion): where it stays
    // shut (cars) the chord repair below was as accurate, and cheaper (measured, docs/measurements.md).
    // The first sweep, whose velocity nothing can estimate, follows the second's decision.
    const bool first_follows = scans[i].id == 0 && scans[i + 1].velocity_estimated;
    if (!scans[i].velocity_estimated && !first_follows) return false;
    // Only the newest sweeps (Config::joint_deskew_sweeps): older ones keep their keypoints.
    return config.joint_deskew_sweeps <= 0 || scans.back().id - scans[i].id <= config.joint_deskew_sweeps;
  }
  // The solved poses; linked sweeps keep the keypoints deskewed at them (matching and the
  // map use those, and a sweep whose next scan leaves the window keeps the last ones).
  void store(const Window& w) {
    for (size_t i = 0; i < scans.size(); ++i) scans[i].pose = w.poses[i];
    for (size_t i = 0; i < scans.size(); ++i) {
      if (!linked(i) || w.links.empty()) continue;
      WindowScan& s = scans[i];
      s.midpoint = w.links[i].midpoint_offset;
      check_velocity(s, scans[i + 1]);
      s.velocity = velocity_between(s.pose, s.stamp, scans[i + 1].pose, scans[i + 1].stamp);
      // The solve's last evaluation was usually at these poses: its scratch holds them.
      const SweepCurve c = sweep_curve(w, w.poses, static_cast<int>(i));
      if (!(s.joint && same_curve(c, s.joint_curve))) {
        if (w.scratch_holds(i, c)) {
          s.features = w.deskewed[i];
        } else {
          deskew(s.raw, s.times, SweepMotion(c), s.features);
        }
      }
      s.joint = true;
      s.joint_curve = c;
    }
  }

  // The covariance's check of an estimated velocity against the chord to the next pose,
  // once (distortion_covariance.hpp).
  static void check_velocity(WindowScan& s, const WindowScan& next) {
    if (!s.velocity_estimated || s.velocity_check) return;
    const Vector6d chord = velocity_between(s.pose, s.stamp, next.pose, next.stamp);
    s.velocity_check = ((s.velocity - chord) * (next.stamp - s.stamp)).cwiseAbs2();
  }

  // Repairs the deskew of the two newest window scans (unless their velocity was
  // estimated with their pose, estimate_scan_velocity) with the velocity from their
  // smoothed poses: through the previous and the next scan's poses when both are in the
  // window (velocity_through: half the noise of the chord to the next pose; measured on
  // cars RTE_1 16-36 % lower, docs/measurements.md), else towards the next one, else from the previous
  // one. Older scans keep theirs: re-deskewing the whole window every scan lets poses and
  // points chase each other and drift (measured; see the docs/measurements.md).
  void redeskew_window() {
    constexpr size_t kRepaired = 2;
    for (size_t i = scans.size() > kRepaired ? scans.size() - kRepaired : 0; i < scans.size(); ++i) {
      WindowScan& s = scans[i];
      if (!s.deskewed()) continue;
      const bool forward = i + 1 < scans.size() && scans[i + 1].id == s.id + 1;
      if (s.velocity_estimated) {
        // An estimated velocity is the scan's own; the chords of the poses only average it
        // (measured: repairing it with the chord to the next pose lost accuracy on handheld).
        // The chord still checks it, for the covariance.
        if (forward) check_velocity(s, scans[i + 1]);
        continue;
      }
      const bool backward = i > 0 && scans[i - 1].id == s.id - 1;
      if (forward && backward) {
        s.velocity = velocity_through(scans[i - 1].pose, scans[i - 1].stamp, s.pose, s.stamp, scans[i + 1].pose,
                                      scans[i + 1].stamp);
      } else if (forward) {
        s.velocity = velocity_between(s.pose, s.stamp, scans[i + 1].pose, scans[i + 1].stamp);
      } else if (backward) {
        s.velocity = velocity_between(scans[i - 1].pose, scans[i - 1].stamp, s.pose, s.stamp);
      }
      deskew(s.raw, s.times, s.velocity, s.features);
    }
  }

  // The newest scan moves at the velocity of the previous two poses (the constant
  // velocity model). It is not updated inside the ICP loop: tying it to the pose being
  // estimated feeds pose errors back into the points. Later scans repair it.
  void deskew_newest() {
    WindowScan& s = scans.back();
    if (!s.deskewed()) return;
    if (next_id >= 2) s.velocity = velocity_between(prev2.pose, prev2.stamp, prev1.pose, prev1.stamp);
    deskew(s.raw, s.times, s.velocity, s.features);
  }

  // Sec. III-C: the map regenerated from the current (smoothed) poses of the window scans,
  // searchable within `radius` (the largest matching distance of the scan to come).
  void rebuild_map(double radius) {
    if (planar_map.max_distance() != radius) {
      planar_map = VoxelMap(radius);
      point_map = VoxelMap(radius);
    }
    auto fill = [&](bool planar, VoxelMap& map) {
      entries.clear();
      for (const WindowScan& s : scans) {
        const auto& idx = planar ? s.planar_in_map : s.point_in_map;
        const auto& pts = planar ? s.features.planar_points : s.features.point_points;
        for (int i : idx) entries.push_back({(s.pose * pts[static_cast<size_t>(i)]).cast<float>(), s.id, i});
      }
      map.build(entries);
    };
    fill(true, planar_map);
    fill(false, point_map);
  }

  void check_input(const Scan& scan, double stamp) const {
    if (!std::isfinite(stamp)) throw Error("scan stamp is not finite");
    if (scan.size() <= 0 || scan.points.size() != static_cast<size_t>(scan.size()) ||
        scan.valid.size() != scan.points.size()) {
      throw Error("scan grid is inconsistent: " + std::to_string(scan.rows) + " x " + std::to_string(scan.cols) +
                  " with " + std::to_string(scan.points.size()) + " points (build scans with form::make_scan)");
    }
    if (next_id > 0 && (scan.rows != rows || scan.cols != cols)) {
      throw Error("scan is " + std::to_string(scan.rows) + " x " + std::to_string(scan.cols) +
                  " but earlier scans were " + std::to_string(rows) + " x " + std::to_string(cols));
    }
    if (next_id > 0 && !(stamp > prev1.stamp)) {
      throw Error("scan stamp " + std::to_string(stamp) + " is not after the previous one (" +
                  std::to_string(prev1.stamp) + ")");
    }
  }

  Pose predict(double stamp) const {
    if (next_id == 0) return Pose::Identity();
    if (next_id == 1) return prev1.pose;
    return predict_constant_velocity(prev2, prev1, stamp);
  }

  // The first n window scans' ids, stamps and poses, for the velocity statistics.
  std::vector<DistortionScan> motion_history(size_t n) const {
    std::vector<DistortionScan> out;
    for (size_t i = 0; i < n && i < scans.size(); ++i) out.push_back({scans[i].id, scans[i].stamp, scans[i].pose});
    return out;
  }
  // The same at the poses the ICP loops left (WindowScan::registered): the velocity prior
  // smooths the window's poses, not these.
  std::vector<DistortionScan> registered_history(size_t n) const {
    std::vector<DistortionScan> out = motion_history(n);
    for (size_t i = 0; i < out.size(); ++i) out[i].pose = scans[i].registered;
    return out;
  }
  // The same for every window scan, at the poses being solved (slot i = scans[i]).
  std::vector<DistortionScan> motion_history(const std::vector<Pose>& poses) const {
    std::vector<DistortionScan> out = motion_history(poses.size());
    for (size_t i = 0; i < out.size(); ++i) out[i].pose = poses[i];
    return out;
  }
  LinearTerm prediction_prior(int k, const Pose& predicted) const;
  ScanMotionPrior scan_motion_prior() const;
  ScanMotionCurve scan_motion_curve(const Window& w) const;
  Vector6d velocity_change_sigma(size_t n, double T) const;
  bool velocity_gate_open(const Vector6d& velocity_sigma) const;
  void start_second_scan_motion(const Window& w, ScanMotionPrior& prior, ScanMotionCurve& curve);
  void settle_second_scan(double stamp);
  void optimize(int k);  // Sec. III-B, window_solve.cpp
  bool free_midpoints(Window& w) const;
  double match_distance(int k, int iteration, double radius_before, double step_before) const;
  void update_covariance(const DenseSystem& sys, const Window& w, const std::vector<char>& variable,
                         const std::vector<const LinearTerm*>& priors);

  Matrix6d covariance_of(const WindowScan& s) const {
    if (!config.compute_covariance) return Matrix6d::Zero();
    return s.covariance;  // set by every full solve while the scan is free
  }

  void insert_into_map(WindowScan& s) const;
  void manage_window(int k);
  Pose register_scan(const Scan& scan, double stamp);
};

}  // namespace form
