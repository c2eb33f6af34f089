#include "form/estimator_impl.hpp"

#include <algorithm>
#include <map>
#include <string>

#include "form/error.hpp"

namespace form {

// Sec. III-C: keypoints far from the map (or unmatched) become map points.
void Estimator::Impl::insert_into_map(WindowScan& s) const {
  const double d = config.min_dist_map;
  for (size_t i = 0; i < s.features.planar_points.size(); ++i) {
    if (!(static_cast<double>(matches.planar_distance[i]) <= d)) s.planar_in_map.push_back(static_cast<int>(i));
  }
  for (size_t i = 0; i < s.features.point_points.size(); ++i) {
    if (!(static_cast<double>(matches.point_distance[i]) <= d)) s.point_in_map.push_back(static_cast<int>(i));
  }
}

void Estimator::Impl::manage_window(int k) {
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
  const std::vector<int> leave = keyscans.step(k, match_count, keypoints, caps.max_keyscans);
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

Pose Estimator::Impl::register_scan(const Scan& scan, double stamp) {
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
  settle_second_scan(stamp);
  redeskew_window();
  rebuild_map(match_distance(k, 0, 0.0, 0.0));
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
      update_covariance(linearize(view(), t), view(), {1}, t.linear);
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
  stats.keyscan_budget_cap = caps.max_keyscans;
  stats.map_points = static_cast<int>(planar_map.size() + point_map.size());
  stats.ms_total = ms_since(t_start);
  if (budget_on()) {
    stats.late = stats.ms_total > budget_params.budget_ms;
    // The first scan has no ICP loop, hence no time after it to learn from.
    ScanTimes times;
    times.total_ms = stats.ms_total;
    times.tail_ms = k == 0 ? 0.0 : stats.ms_total - icp_end_ms;
    // ICP past the deadline (held there while far from converged) is time the scan
    // needed, not time the deadline bounds: it counts in the steered time.
    times.extra_icp_ms = k == 0 ? 0.0 : std::max(0.0, std::min(icp_end_ms, caps.icp_deadline_ms) - icp_floor_ms);
    times.keyscans = stats.keyscans;
    times.post_ms = k == 0 ? 0.0 : stats.ms_total - solve_end_ms;
    budget = update_time_budget(budget_params, budget, times);
  }
  return current;
}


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
