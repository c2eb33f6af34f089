#include "form/config.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "form/error.hpp"

namespace form {
namespace {
void require(bool ok, const char* name, const std::string& why) {
  if (!ok) throw Error(std::string("invalid config: ") + name + " " + why);
}
}  // namespace

void validate(const Config& c) {
  require(c.neighbor_points >= 1, "neighbor_points", "must be >= 1");
  require(c.num_sectors >= 1, "num_sectors", "must be >= 1");
  require(c.max_invalid_neighbor_pairs >= 0 && c.max_invalid_neighbor_pairs < c.neighbor_points,
          "max_invalid_neighbor_pairs", "must be >= 0 and < neighbor_points (0 = every neighbour usable, the paper)");
  require(std::isfinite(c.planar_threshold) && c.planar_threshold >= 0, "planar_threshold", "must be >= 0");
  require(c.planar_feats_per_sector >= 0, "planar_feats_per_sector", "must be >= 0");
  require(c.point_feats_per_sector >= 0, "point_feats_per_sector", "must be >= 0");
  require(std::isfinite(c.radius) && c.radius > 0, "radius", "must be > 0");
  require(c.min_points >= 3, "min_points", "must be >= 3");
  require(std::isfinite(c.normal_adjacent_reach) && c.normal_adjacent_reach > 0, "normal_adjacent_reach",
          "must be > 0 (in units of radius)");
  require(std::isfinite(c.min_range) && c.min_range >= 0, "min_range", "must be >= 0");
  require(std::isfinite(c.max_range) && c.max_range > c.min_range, "max_range", "must be > min_range");
  require(std::isfinite(c.max_dist_matching) && c.max_dist_matching > 0, "max_dist_matching", "must be > 0");
  require(std::isfinite(c.new_pose_threshold) && c.new_pose_threshold >= 0, "new_pose_threshold", "must be >= 0");
  require(c.max_num_rematches >= 1, "max_num_rematches", "must be >= 1");
  require(std::isfinite(c.feature_sigma) && c.feature_sigma > 0, "feature_sigma", "must be > 0");
  require(std::isfinite(c.scan_velocity_gate_deg) && c.scan_velocity_gate_deg >= 0, "scan_velocity_gate_deg",
          "must be >= 0 (0 = every scan)");
  require(std::isfinite(c.scan_velocity_weak_ratio) && c.scan_velocity_weak_ratio >= 0 &&
              c.scan_velocity_weak_ratio <= 1,
          "scan_velocity_weak_ratio", "must be in [0, 1]");
  require(c.scan_motion_history >= 0 && c.scan_motion_history <= 2, "scan_motion_history",
          "must be 0 (constant velocity), 1 or 2 (earlier poses in the newest sweep's curve)");
  require(c.sweep_curve_nodes >= 2 && c.sweep_curve_nodes <= 6, "sweep_curve_nodes",
          "must be 2 (constant velocity) to 6 (window poses in a joint-deskewed sweep's curve)");
  require(c.joint_deskew_sweeps >= 0, "joint_deskew_sweeps", "must be >= 0 (0 = every sweep in the window)");
  require(c.sweep_midpoint_scale >= 0, "sweep_midpoint_scale", "must be >= 0 (0 = off)");
  require(std::isfinite(c.point_sigma) && c.point_sigma > 0, "point_sigma", "must be > 0");
  require(std::isfinite(c.first_pose_sigma) && c.first_pose_sigma > 0, "first_pose_sigma", "must be > 0");
  require(std::isfinite(c.prediction_sigma) && c.prediction_sigma >= 0, "prediction_sigma", "must be >= 0 (0 = off)");
  require(std::isfinite(c.prediction_sigma_deg) && c.prediction_sigma_deg >= 0, "prediction_sigma_deg",
          "must be >= 0 (0 = off)");
  require((c.prediction_sigma > 0) == (c.prediction_sigma_deg > 0), "prediction_sigma",
          "and prediction_sigma_deg must both be > 0 or both 0");
  require(std::isfinite(c.velocity_prior_scale) && c.velocity_prior_scale >= 0, "velocity_prior_scale",
          "must be >= 0 (0 = off)");
  const int kernel = static_cast<int>(c.robust_kernel);
  require(kernel >= static_cast<int>(RobustKernel::None) && kernel <= static_cast<int>(RobustKernel::GemanMcClure),
          "robust_kernel", "must be one of none, huber, cauchy, geman_mcclure");
  require(std::isfinite(c.robust_scale) && c.robust_scale >= 0, "robust_scale", "must be >= 0 (0 = automatic)");
  require(std::isfinite(c.robust_scale_floor) && c.robust_scale_floor > 0, "robust_scale_floor", "must be > 0");
  require(std::isfinite(c.robust_outlier_fraction) && c.robust_outlier_fraction >= 0 && c.robust_outlier_fraction < 1,
          "robust_outlier_fraction", "must be in [0, 1)");
  require(std::isfinite(c.robust_weak_ratio) && c.robust_weak_ratio >= 0 && c.robust_weak_ratio <= 1,
          "robust_weak_ratio", "must be in [0, 1]");
  require(std::isfinite(c.covariance_scale) && c.covariance_scale > 0, "covariance_scale", "must be > 0");
  for (const auto& [v, name] : {std::pair{c.drift_sigma, "drift_sigma"}, std::pair{c.drift_sigma_deg, "drift_sigma_deg"},
                                std::pair{c.drift_turn_sigma, "drift_turn_sigma"},
                                std::pair{c.drift_turn_sigma_deg, "drift_turn_sigma_deg"},
                                std::pair{c.drift_weak_sigma, "drift_weak_sigma"}})
    require(std::isfinite(v) && v >= 0, name, "must be >= 0 (0 = off)");
  require(c.max_lm_iterations >= 1, "max_lm_iterations", "must be >= 1");
  require(c.max_num_keyscans >= 1, "max_num_keyscans", "must be >= 1");
  require(c.max_num_recent_scans >= 1, "max_num_recent_scans", "must be >= 1");
  require(c.max_steps_unused_keyscan >= 0, "max_steps_unused_keyscan", "must be >= 0");
  require(std::isfinite(c.keyscan_match_ratio) && c.keyscan_match_ratio >= 0, "keyscan_match_ratio", "must be >= 0");
  require(std::isfinite(c.min_dist_map) && c.min_dist_map >= 0, "min_dist_map", "must be >= 0");
  require(c.num_threads >= 0, "num_threads", "must be >= 0 (0 = all cores)");
  require(std::isfinite(c.time_budget_ms) && c.time_budget_ms >= 0, "time_budget_ms", "must be >= 0 ms (0 = off)");
  require(std::isfinite(c.time_budget_spread) && c.time_budget_spread >= 0, "time_budget_spread", "must be >= 0 (0 = steer the mean)");
}

}  // namespace form
