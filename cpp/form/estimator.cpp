#include "form/estimator.hpp"

#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <string>

#include "form/covariance.hpp"
#include "form/deskew.hpp"
#include "form/error.hpp"
#include "form/keyscans.hpp"
#include "form/marginalization.hpp"
#include "form/matching.hpp"
#include "form/motion_prior.hpp"
#include "form/smoother.hpp"
#include "form/time_budget.hpp"
#include "form/voxel_map.hpp"

namespace form {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// How many earlier ICP poses are checked for a cycle (cycles of up to this period).
constexpr int kCycleMemory = 4;
bool returns_to(const std::array<Pose, kCycleMemory>& seen, int num_seen, const Pose& pose, double threshold) {
  for (int i = 0; i < std::min(num_seen, kCycleMemory); ++i) {
    if (local(seen[static_cast<size_t>(i)], pose).norm() < threshold) return true;
  }
  return false;
}
// Floor of the automatic robust scale's spread, in units of sigma (README, "Robust matching").
// 1 (one sigma) measured best among 0.3, 1 and 3.
constexpr double kRobustFloor = 1.0;

// A scan in the window: its keypoints in its own frame, and which of them are map points.
struct WindowScan {
  int id = 0;
  double stamp = 0.0;
  Pose pose = Pose::Identity();
  Features features;  // what matching and the factors use (deskewed when enabled)
  Features raw;       // keypoints as measured; kept only when deskewing
  FeatureTimes times;
  Vector6d velocity = Vector6d::Zero();  // body velocity over the sweep
  std::vector<int> planar_in_map;
  std::vector<int> point_in_map;
  Matrix6d covariance = Matrix6d::Zero();  // at its own step (compute_covariance)
  bool deskewed() const { return !times.empty(); }
};

}  // namespace

struct Estimator::Impl {
  Config config;
  tbb::task_arena arena;
  KeyscanManager keyscans;
  std::vector<WindowScan> scans;   // sorted by id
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
  RobustLoss robust;                         // kernel and the scales of the last solve
  std::vector<double> robust_planar, robust_point;  // scratch for the automatic scale
  WindowCovariance cov;  // information of the last full solve (compute_covariance)

  explicit Impl(const Config& c)
      : config(c),
        arena(c.num_threads > 0 ? c.num_threads : tbb::task_arena::automatic),
        keyscans(c),
        planar_map(c.max_dist_matching),
        point_map(c.max_dist_matching) {
    budget_params.budget_ms = c.time_budget_ms;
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
  // last iteration's time), once the minimum number has run.
  bool icp_out_of_time(int done, double last_iteration_ms) const {
    if (!budget_on() || done < caps.min_icp_iterations) return false;
    return ms_since(scan_start) + last_iteration_ms > caps.icp_deadline_ms;
  }

  // Robust matching: a fixed scale, or before any measurement the floor of the automatic one.
  double fixed_or_floor_scale() const {
    return config.robust_scale > 0 ? config.robust_scale : robust_tuning_constant(config.robust_kernel) * kRobustFloor;
  }
  // The automatic scale from the whitened residuals of `fs` at the window's poses.
  void update_robust_scale(const Window& w, const std::vector<PairFactor>& fs) {
    if (!robust.active() || config.robust_scale > 0) return;
    robust_planar.clear();
    robust_point.clear();
    for (const PairFactor& f : fs) {
      const int q = w.slot(f.query_scan), m = w.slot(f.map_scan);
      if (q < 0 || m < 0) continue;
      append_whitened_residuals(f, *w.features[static_cast<size_t>(q)], *w.features[static_cast<size_t>(m)],
                                w.poses[static_cast<size_t>(q)], w.poses[static_cast<size_t>(m)], config.feature_sigma,
                                config.point_sigma, robust_planar, robust_point);
    }
    robust.planar_scale = automatic_robust_scale(robust.kernel, robust_planar, 1, kRobustFloor);
    robust.point_scale = automatic_robust_scale(robust.kernel, robust_point, 3, kRobustFloor);
  }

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
    return w;
  }
  void store(const Window& w) {
    for (size_t i = 0; i < scans.size(); ++i) scans[i].pose = w.poses[i];
  }

  // Repairs the deskew of the two newest window scans with the velocity from their
  // smoothed poses: towards the next scan's pose when it is in the window, else from the
  // previous one's. Older scans keep theirs: re-deskewing the whole window every scan
  // lets poses and points chase each other and drift (measured; see the README).
  void redeskew_window() {
    constexpr size_t kRepaired = 2;
    for (size_t i = scans.size() > kRepaired ? scans.size() - kRepaired : 0; i < scans.size(); ++i) {
      WindowScan& s = scans[i];
      if (!s.deskewed()) continue;
      if (i + 1 < scans.size() && scans[i + 1].id == s.id + 1) {
        s.velocity = velocity_between(s.pose, s.stamp, scans[i + 1].pose, scans[i + 1].stamp);
      } else if (i > 0 && scans[i - 1].id == s.id - 1) {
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

  // Sec. III-C: the map regenerated from the current (smoothed) poses of the window scans.
  void rebuild_map() {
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

  // The newest pose's weak prior on its prediction (Config::prediction_sigma). Only while
  // the scan is registered: it regularizes the ICP step, and later solves keep what the
  // matches could not move.
  LinearTerm prediction_prior(int k, const Pose& predicted) const {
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

  // Sec. III-B: ICP iterations on the semi-linearized window, then the full solve.
  void optimize(int k) {
    const int kslot = static_cast<int>(scans.size()) - 1;
    Window w = view();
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
    auto t_cache = Clock::now();
    if (!config.disable_smoothing) {
      const DenseSystem sys = linearize(w, old_terms);
      cached.scans = w.ids;
      cached.lin = w.poses;
      cached.H = sys.H;
      cached.b = sys.g;
    }
    stats.ms_semilinear += ms_since(t_cache);

    const std::vector<Pose> smoothed = w.poses;
    const LinearTerm prediction = prediction_prior(k, w.poses[static_cast<size_t>(kslot)]);
    // Poses the loop has already produced: matching can flip a few correspondences back
    // and forth, so the pose cycles between nearby values and never settles. Returning to
    // an earlier pose means the loop has converged as far as matching allows.
    std::array<Pose, kCycleMemory> seen;
    int num_seen = 0;
    for (int it = 0; it < config.max_num_rematches; ++it) {
      auto t0 = Clock::now();
      const auto t_iteration = t0;
      match_scan(scans.back().features, w.poses[static_cast<size_t>(kslot)], k, planar_map, point_map,
                 config.max_dist_matching, matches);
      stats.ms_match += ms_since(t0);
      t0 = Clock::now();
      update_robust_scale(w, matches.factors);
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
      if (local(before, after).norm() < config.new_pose_threshold) break;
      if (returns_to(seen, num_seen, after, config.new_pose_threshold)) {
        stats.icp_cycles = 1;
        break;
      }
      seen[static_cast<size_t>(num_seen % kCycleMemory)] = before;
      ++num_seen;
      if (it + 1 < config.max_num_rematches && icp_out_of_time(it + 1, ms_since(t_iteration))) {
        stats.icp_budget_stop = true;
        break;
      }
    }
    icp_end_ms = ms_since(scan_start);

    // Full nonlinear solve with every factor relinearized.
    const auto t0 = Clock::now();
    // Filtering ablation: the other poses are fixed, so their factors are constant.
    Terms all = config.disable_smoothing ? make_terms() : old_terms;
    all.robust = robust;  // the scale from the newest matches, for every factor
    for (const PairFactor& f : matches.factors) all.factors.push_back(&f);
    if (!prediction.empty()) all.linear.push_back(&prediction);
    const int lm_cap = caps.max_full_lm_iterations > 0 ? std::min(caps.max_full_lm_iterations, config.max_lm_iterations)
                                                      : config.max_lm_iterations;
    stats.lm_budget_cap = lm_cap < config.max_lm_iterations;
    DenseSystem last;
    stats.full_lm_iterations =
        solve(w, all, variable, lm_cap, config.compute_covariance ? &last : nullptr).iterations;
    store(w);
    stats.ms_full += ms_since(t0);
    if (config.compute_covariance) update_covariance(last, w, variable);
  }

  // H of the full solve (every factor and the prior) over every window pose, including the
  // oldest one the solver holds for the gauge (the prior carries its uncertainty); with
  // disable_smoothing only the newest pose, conditional on the fixed others. It is the
  // solver's last linearization, at most one converged step (< 1e-6 relative cost
  // decrease) from the solution: re-linearizing cost 35% of the full solve (measured).
  void update_covariance(const DenseSystem& sys, const Window& w, const std::vector<char>& variable) {
    const auto t0 = Clock::now();
    std::vector<int> slots, ids;
    for (int s = 0; s < w.size(); ++s) {
      if (config.disable_smoothing && variable[static_cast<size_t>(s)] == 0) continue;
      slots.push_back(s);
      ids.push_back(w.ids[static_cast<size_t>(s)]);
    }
    Eigen::MatrixXd H(6 * slots.size(), 6 * slots.size());
    for (size_t i = 0; i < slots.size(); ++i)
      for (size_t j = 0; j < slots.size(); ++j)
        H.block<6, 6>(6 * static_cast<int>(i), 6 * static_cast<int>(j)) = sys.H.block<6, 6>(6 * slots[i], 6 * slots[j]);
    cov = WindowCovariance(H, std::move(ids), config.covariance_scale);
    scans.back().covariance = cov.marginal(scans.back().id);
    stats.ms_covariance = ms_since(t0);
  }
  Matrix6d covariance_of(const WindowScan& s) const {
    if (!config.compute_covariance) return Matrix6d::Zero();
    return cov.contains(s.id) ? cov.marginal(s.id) : s.covariance;
  }

  // Sec. III-C: keypoints far from the map (or unmatched) become map points.
  void insert_into_map(WindowScan& s) const {
    const double d = config.min_dist_map;
    for (size_t i = 0; i < s.features.planar_points.size(); ++i) {
      if (!(static_cast<double>(matches.planar_distance[i]) <= d)) s.planar_in_map.push_back(static_cast<int>(i));
    }
    for (size_t i = 0; i < s.features.point_points.size(); ++i) {
      if (!(static_cast<double>(matches.point_distance[i]) <= d)) s.point_in_map.push_back(static_cast<int>(i));
    }
  }

  void manage_window(int k) {
    std::map<std::pair<int, int>, int> counts;
    for (const PairFactor& f : factors) counts[{f.query_scan, f.map_scan}] += f.size();
    const auto match_count = [&](int from, int to) {
      const auto it = counts.find({from, to});
      return it == counts.end() ? 0 : it->second;
    };
    const auto keypoints = [&](int id) {
      const auto it = std::lower_bound(scans.begin(), scans.end(), id,
                                       [](const WindowScan& s, int v) { return s.id < v; });
      return it == scans.end() ? 0 : static_cast<int>(it->features.size());
    };
    const std::vector<int> leave = keyscans.step(k, match_count, keypoints);
    if (leave.empty()) return;
    const auto is_leaving = [&](int id) { return std::binary_search(leave.begin(), leave.end(), id); };

    if (!config.disable_smoothing) {
      Terms terms = make_terms();
      for (const PairFactor& f : factors)
        if (is_leaving(f.query_scan) || is_leaving(f.map_scan)) terms.factors.push_back(&f);
      if (!prior.empty()) terms.linear.push_back(&prior);
      prior = marginalize(view(), terms, leave);
    }
    std::erase_if(factors, [&](const PairFactor& f) { return is_leaving(f.query_scan) || is_leaving(f.map_scan); });
    for (const WindowScan& s : scans)
      if (is_leaving(s.id)) finished.push_back({s.id, s.stamp, s.pose, covariance_of(s)});
    std::erase_if(scans, [&](const WindowScan& s) { return is_leaving(s.id); });
  }

  Pose register_scan(const Scan& scan, double stamp) {
    const auto t_start = Clock::now();
    scan_start = t_start;
    check_input(scan, stamp);
    stats = ScanStats{};
    caps = budget_caps(budget_params, budget);
    auto t0 = Clock::now();
    ExtractTimes extract_times;
    Features features = extract_features(scan, budget_on() ? extraction_config() : config, &extract_times);
    stats.ms_extract = ms_since(t0);
    stats.ms_normals = extract_times.ms_normals;
    stats.feature_fraction = caps.feature_fraction;
    if (features.size() == 0) {
      throw Error("scan has no features (" + std::to_string(count_valid(scan)) +
                  " valid points); check min_range/max_range and the grid layout");
    }
    const int k = next_id;
    WindowScan ws;
    ws.id = k;
    ws.stamp = stamp;
    ws.pose = predict(stamp);
    if (config.deskew) ws.times = feature_times(scan, features);
    if (ws.deskewed()) ws.raw = features;
    ws.features = std::move(features);
    stats.planar_features = static_cast<int>(ws.features.planar_points.size());
    stats.point_features = static_cast<int>(ws.features.point_points.size());

    t0 = Clock::now();
    redeskew_window();
    rebuild_map();
    stats.ms_map = ms_since(t0);
    scans.push_back(std::move(ws));
    deskew_newest();
    if (k == 0) {
      // Prior on the first pose: it defines the world frame.
      const double w = 1.0 / (config.first_pose_sigma * config.first_pose_sigma);
      prior.scans = {0};
      prior.lin = {Pose::Identity()};
      prior.H = w * Eigen::MatrixXd::Identity(6, 6);
      prior.b = Eigen::VectorXd::Zero(6);
      match_scan(scans.back().features, scans.back().pose, k, planar_map, point_map, config.max_dist_matching,
                 matches);
      if (config.compute_covariance) {
        Terms t = make_terms();
        t.linear.push_back(&prior);
        update_covariance(linearize(view(), t), view(), {1});
      }
    } else {
      optimize(k);
    }
    insert_into_map(scans.back());
    stats.planar_matches = matches.planar_matches;
    stats.point_matches = matches.point_matches;
    for (PairFactor& f : matches.factors) factors.push_back(std::move(f));
    matches.factors.clear();

    current = scans.back().pose;
    prev2 = prev1;
    prev1 = StampedPose{stamp, current};
    if (scans.size() >= 2) prev2 = StampedPose{scans[scans.size() - 2].stamp, scans[scans.size() - 2].pose};
    rows = scan.rows;
    cols = scan.cols;
    ++next_id;

    t0 = Clock::now();
    manage_window(k);
    stats.ms_marginalize = ms_since(t0);
    stats.scan = k;
    stats.stamp = stamp;
    stats.window_size = static_cast<int>(scans.size());
    stats.keyscans = static_cast<int>(keyscans.keyscans().size());
    stats.map_points = static_cast<int>(planar_map.size() + point_map.size());
    stats.ms_total = ms_since(t_start);
    if (budget_on()) {
      stats.late = stats.ms_total > budget_params.budget_ms;
      // The first scan has no ICP loop, hence no time after it to learn from.
      const double tail = k == 0 ? 0.0 : stats.ms_total - icp_end_ms;
      budget = update_time_budget(budget_params, budget, stats.ms_total, tail);
    }
    return current;
  }
};

Estimator::Estimator(const Config& config) {
  validate(config);
  impl_ = std::make_unique<Impl>(config);
}
Estimator::~Estimator() = default;
Estimator::Estimator(Estimator&&) noexcept = default;
Estimator& Estimator::operator=(Estimator&&) noexcept = default;

Pose Estimator::register_scan(const Scan& scan, double stamp) {
  Pose out;
  impl_->arena.execute([&] { out = impl_->register_scan(scan, stamp); });
  return out;
}

const Pose& Estimator::current_pose() const { return impl_->current; }

const Matrix6d& Estimator::current_covariance() const {
  if (!impl_->config.compute_covariance) throw Error("current_covariance: set Config::compute_covariance");
  if (impl_->scans.empty()) throw Error("current_covariance: no scan registered yet");
  return impl_->scans.back().covariance;
}

Matrix6d Estimator::relative_covariance(int scan) const {
  const Impl& m = *impl_;
  if (!m.config.compute_covariance) throw Error("relative_covariance: set Config::compute_covariance");
  if (m.scans.empty()) throw Error("relative_covariance: no scan registered yet");
  const auto it = std::find_if(m.scans.begin(), m.scans.end(), [&](const WindowScan& s) { return s.id == scan; });
  if (it == m.scans.end()) throw Error("relative_covariance: scan " + std::to_string(scan) + " is not in the window");
  const WindowScan& b = m.scans.back();
  Eigen::Matrix<double, 12, 12> joint = Eigen::Matrix<double, 12, 12>::Zero();
  if (m.cov.contains(scan)) joint = m.cov.joint({scan, b.id});
  else joint.bottomRightCorner<6, 6>() = b.covariance;  // the other pose is fixed
  return form::relative_covariance(it->pose, b.pose, joint);
}
const ScanStats& Estimator::last_stats() const { return impl_->stats; }
int Estimator::num_scans() const { return impl_->next_id; }
const Config& Estimator::config() const { return impl_->config; }

std::vector<SmoothedPose> Estimator::window_poses() const {
  std::vector<SmoothedPose> out;
  for (const WindowScan& s : impl_->scans) out.push_back({s.id, s.stamp, s.pose, impl_->covariance_of(s)});
  return out;
}

std::vector<SmoothedPose> Estimator::pop_smoothed() {
  std::vector<SmoothedPose> out;
  out.swap(impl_->finished);
  std::sort(out.begin(), out.end(), [](const SmoothedPose& a, const SmoothedPose& b) { return a.scan < b.scan; });
  return out;
}

std::vector<MapPoint> Estimator::world_map() const {
  std::vector<MapPoint> out;
  for (const WindowScan& s : impl_->scans) {
    for (int i : s.planar_in_map)
      out.push_back({s.pose * s.features.planar_points[static_cast<size_t>(i)], s.id, FeatureType::Planar});
    for (int i : s.point_in_map)
      out.push_back({s.pose * s.features.point_points[static_cast<size_t>(i)], s.id, FeatureType::Point});
  }
  return out;
}

const Features& Estimator::last_features() const {
  static const Features kEmpty;
  return impl_->scans.empty() ? kEmpty : impl_->scans.back().features;
}

}  // namespace form
