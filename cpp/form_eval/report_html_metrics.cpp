#include "form_eval/report_html_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "form/error.hpp"

namespace form::eval {
namespace {

double column_mean(const StatsTable& stats, const std::string& name) {
  const auto it = stats.find(name);
  if (it == stats.end() || it->second.empty()) return 0.0;
  return std::accumulate(it->second.begin(), it->second.end(), 0.0) / static_cast<double>(it->second.size());
}

// The estimate moved rigidly so that its matched first pose lands on the ground truth's,
// as match_and_align does for the matched pairs.
io::Trajectory in_gt_frame(const io::Trajectory& est, const Aligned& a) {
  const auto first = std::lower_bound(est.begin(), est.end(), a.est_stamps.front(),
                                      [](const io::StampedPose& p, double t) { return p.stamp < t; });
  const form::Pose T = a.est.front() * first->pose.inverse();
  io::Trajectory out = est;
  for (io::StampedPose& p : out) p.pose = T * p.pose;
  return out;
}

TrajectoryErrors errors(const io::Trajectory& gt, const io::Trajectory& est, const std::vector<double>& windows) {
  TrajectoryErrors e;
  e.aligned = match_and_align(gt, est);
  e.est_in_gt = in_gt_frame(est, e.aligned);
  e.rte = rte(e.aligned, windows);
  e.rte1 = rte(e.aligned, 1.0);
  e.rte30 = rte(e.aligned, 30.0);
  e.ate = ate_first_pose(e.aligned);
  return e;
}

}  // namespace

std::vector<double> path_distance(const io::Trajectory& trajectory) {
  std::vector<double> d(trajectory.size(), 0.0);
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    d[i] = d[i - 1] + (trajectory[i].pose.translation() - trajectory[i - 1].pose.translation()).norm();
  }
  return d;
}

RunMetrics compute_metrics(const RunFolder& run, const std::vector<double>& windows) {
  RunMetrics m;
  m.scans = num_rows(run.stats);
  if (!run.causal.empty()) m.duration_s = run.causal.back().stamp - run.causal.front().stamp;
  if (!run.smoothed.empty()) m.path_m = path_distance(run.smoothed).back();
  const double ms_total = column_mean(run.stats, "ms_total") * static_cast<double>(m.scans);
  m.hz = ms_total > 0.0 ? static_cast<double>(m.scans) / (ms_total / 1000.0) : 0.0;
  if (run.causal.size() >= 2) {
    std::vector<double> dt;
    for (std::size_t i = 1; i < run.causal.size(); ++i) dt.push_back(run.causal[i].stamp - run.causal[i - 1].stamp);
    std::nth_element(dt.begin(), dt.begin() + static_cast<long>(dt.size() / 2), dt.end());
    m.sensor_period_s = dt[dt.size() / 2];
  }
  m.planar_per_scan = column_mean(run.stats, "planar_features");
  m.point_per_scan = column_mean(run.stats, "point_features");
  if (run.ground_truth) {
    try {
      m.causal = errors(*run.ground_truth, run.causal, windows);
      m.smoothed = errors(*run.ground_truth, run.smoothed, windows);
    } catch (const form::Error& e) {
      throw Error(run.dir + ": " + e.what() + " (ground truth " + run.ground_truth_path + ")");
    }
  }
  return m;
}

Curve success_curve(const std::vector<double>& values, double x_max) {
  std::vector<double> ok;
  for (double v : values) {
    if (std::isfinite(v)) ok.push_back(v);
  }
  std::sort(ok.begin(), ok.end());
  const double n = static_cast<double>(values.size());
  Curve c;
  c.x.push_back(0.0);
  c.y.push_back(0.0);
  for (std::size_t i = 0; i < ok.size() && ok[i] <= x_max; ++i) {
    c.x.push_back(ok[i]);  // the curve is flat up to each value, then steps up
    c.y.push_back(c.y.back());
    c.x.push_back(ok[i]);
    c.y.push_back(static_cast<double>(i + 1) / n);
  }
  c.x.push_back(x_max);
  c.y.push_back(c.y.back());
  return c;
}

}  // namespace form::eval
