#include "form_io/config_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <iomanip>
#include <sstream>
#include <variant>
#include <vector>

#include "form/error.hpp"

namespace form::io {
namespace {

using Field = std::variant<int form::Config::*, double form::Config::*, bool form::Config::*,
                           form::RobustKernel form::Config::*>;

struct Param {
  const char* name;
  Field field;
  const char* help;
};

// The single list of parameters: YAML keys, their fields and their documentation.
const std::vector<Param>& params() {
  static const std::vector<Param> kParams = {
      {"neighbor_points", &Config::neighbor_points, "N_neighbor: curvature half-window and feature spacing (columns)"},
      {"num_sectors", &Config::num_sectors, "N_sectors: sectors per scanline for feature spreading"},
      {"planar_threshold", &Config::planar_threshold, "delta_planar: max (N_neighbor*curvature)^2 of a planar feature [m^2]"},
      {"max_invalid_neighbor_pairs", &Config::max_invalid_neighbor_pairs, "pairs of row neighbours of a planar candidate that may lack a usable return (0 = none, the paper; never the nearest)"},
      {"planar_feats_per_sector", &Config::planar_feats_per_sector, "N_planar: planar features per sector"},
      {"point_feats_per_sector", &Config::point_feats_per_sector, "N_point: point features per sector (0 = planar only)"},
      {"radius", &Config::radius, "delta_radius: neighbourhood radius for normals [m]"},
      {"min_points", &Config::min_points, "minimum neighbourhood size for a normal"},
      {"upstream_point_selection", &Config::upstream_point_selection, "take point features as the authors' code does (more than N_point)"},
      {"normal_adjacent_reach", &Config::normal_adjacent_reach, "a normal's nearest point on an adjacent scanline may be this many radius away"},
      {"normal_search_columns", &Config::normal_search_columns, "half-width of the adjacent-scanline search for normals (<= 0: whole row)"},
      {"deskew", &Config::deskew, "deskew keypoints within each sweep from the window's motion (needs point times)"},
      {"estimate_scan_velocity", &Config::estimate_scan_velocity, "estimate the newest scan's velocity from its distortion, with its pose"},
      {"joint_deskew", &Config::joint_deskew, "deskew fast-moving sweeps inside the smoother, along the curve through the window poses"},
      {"sweep_curve_nodes", &Config::sweep_curve_nodes, "window poses the curve of a sweep deskewed in the smoother passes through (2-6; 4 = cubic)"},
      {"joint_deskew_sweeps", &Config::joint_deskew_sweeps, "the newest this many sweeps are deskewed inside the smoother (0 = every one in the window)"},
      {"sweep_midpoint_scale", &Config::sweep_midpoint_scale, "linked sweeps' free midpoint: its prior's sigma in RMS velocity changes per sweep (0 = off)"},
      {"scan_velocity_gate_deg", &Config::scan_velocity_gate_deg, "estimate a scan's velocity only when the angular velocity changes by more than this RMS per sweep [deg/s] (0 = always)"},
      {"scan_velocity_weak_ratio", &Config::scan_velocity_weak_ratio, "hold the estimated velocity at its prediction along a direction whose share of the matched normals' information is under this fraction of the middle one's (0 = off)"},
      {"scan_motion_history", &Config::scan_motion_history, "earlier window poses the estimated sweep's motion curve passes through (0 = constant velocity, 1, 2)"},
      {"min_range", &Config::min_range, "returns closer than this are ignored [m]"},
      {"max_range", &Config::max_range, "returns farther than this are ignored [m]"},
      {"max_dist_matching", &Config::max_dist_matching, "delta_match: maximum match distance, also the map voxel size [m]"},
      {"new_pose_threshold", &Config::new_pose_threshold, "delta_icp: stop ICP when the new pose moves less than this"},
      {"max_num_rematches", &Config::max_num_rematches, "N_icp: maximum ICP (rematch) iterations per scan"},
      {"disable_smoothing", &Config::disable_smoothing, "ablation: estimate only the newest pose (filtering)"},
      {"feature_sigma", &Config::feature_sigma, "standard deviation of the point-to-plane residuals [m]"},
      {"point_sigma", &Config::point_sigma, "standard deviation of the point-to-point residuals [m]"},
      {"first_pose_sigma", &Config::first_pose_sigma, "standard deviation of the prior on the first pose"},
      {"prediction_sigma", &Config::prediction_sigma, "prior of the newest pose on its constant-velocity prediction [m] (0 = off)"},
      {"prediction_sigma_deg", &Config::prediction_sigma_deg, "rotation part of that prior [deg]"},
      {"max_lm_iterations", &Config::max_lm_iterations, "Levenberg-Marquardt iterations per solve"},
      {"velocity_prior_scale", &Config::velocity_prior_scale, "constant-velocity prior between consecutive window poses: sigma of the velocity change per sweep in units of its RMS over the window (0 = off)"},
      {"robust_kernel", &Config::robust_kernel, "kernel on the match residuals: none, huber, cauchy or geman_mcclure"},
      {"robust_scale", &Config::robust_scale, "kernel scale in units of sigma (0 = automatic from the residuals)"},
      {"robust_scale_floor", &Config::robust_scale_floor, "the automatic scale's spread is at least this [sigma]"},
      {"robust_outlier_fraction", &Config::robust_outlier_fraction,
       "the automatic scale gives at most this fraction of the newest matches under half weight (0 = off)"},
      {"robust_weak_ratio", &Config::robust_weak_ratio,
       "the floor widens to 1 where the matched normals' weakest direction has less than this fraction of the middle one's information (0 = off)"},
      {"compute_covariance", &Config::compute_covariance, "marginal covariances of the newest and the smoothed poses"},
      {"calibrated_covariance", &Config::calibrated_covariance, "covariances from the measured residual spread plus motion distortion (false: information at feature_sigma)"},
      {"covariance_scale", &Config::covariance_scale, "multiplies every covariance (1 = as modelled)"},
      {"drift_sigma", &Config::drift_sigma, "absolute covariances: position drift sigma after 1 m travelled [m] (random walk)"},
      {"drift_sigma_deg", &Config::drift_sigma_deg, "rotation drift sigma after 1 m travelled [deg]"},
      {"drift_turn_sigma", &Config::drift_turn_sigma, "position drift sigma after 1 rad turned [m]"},
      {"drift_turn_sigma_deg", &Config::drift_turn_sigma_deg, "rotation drift sigma after 1 rad turned [deg]"},
      {"drift_weak_sigma", &Config::drift_weak_sigma,
       "position drift sigma after 1 m travelled along a direction the matches leave weak [m]"},
      {"max_num_keyscans", &Config::max_num_keyscans, "N_key: maximum keyscans in the window"},
      {"max_num_recent_scans", &Config::max_num_recent_scans, "N_recent: recent scans in the window"},
      {"max_steps_unused_keyscan", &Config::max_steps_unused_keyscan, "N_marg: steps a keyscan may go unmatched before it is marginalized"},
      {"keyscan_match_ratio", &Config::keyscan_match_ratio, "delta_key: keyscan criterion threshold (Eq. 5)"},
      {"min_dist_map", &Config::min_dist_map, "delta_map: keypoints farther than this from the map join it [m]"},
      {"num_threads", &Config::num_threads, "worker threads (0 = all cores)"},
      {"time_budget_ms", &Config::time_budget_ms, "real-time budget per scan [ms]: fewer features and ICP iterations when over it (0 = off; not deterministic)"},
      {"time_budget_spread", &Config::time_budget_spread, "budget margin in running standard deviations of the scan time (0 = steer the mean)"},
  };
  return kParams;
}

std::string format_value(const form::Config& c, const Field& f) {
  std::ostringstream os;
  std::visit(
      [&](auto member) {
        using T = std::decay_t<decltype(c.*member)>;
        if constexpr (std::is_same_v<T, bool>) os << (c.*member ? "true" : "false");
        else if constexpr (std::is_same_v<T, form::RobustKernel>) os << robust_kernel_name(c.*member);
        else if constexpr (std::is_same_v<T, double>) os << std::setprecision(10) << c.*member;
        else os << c.*member;
      },
      f);
  std::string s = os.str();
  // Keep doubles recognisable as such (1 -> 1.0) so the file documents the type.
  if (std::holds_alternative<double form::Config::*>(f) && s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

std::string config_to_yaml(const form::Config& config) {
  std::ostringstream os;
  os << "# form configuration (parameter names follow evalio's FORM pipeline)\n";
  for (const Param& p : params()) {
    os << "# " << p.help << "\n" << p.name << ": " << format_value(config, p.field) << "\n";
  }
  return os.str();
}

form::Config config_from_yaml(const std::string& text, const std::string& origin, const form::Config& base) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(origin + ": not valid YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ")");
  }
  form::Config c = base;
  if (root.IsNull()) return c;
  if (!root.IsMap()) throw Error(origin + ": expected a mapping of parameter: value");
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const Param* param = nullptr;
    for (const Param& p : params())
      if (key == p.name) param = &p;
    if (param == nullptr) throw Error(origin + ": unknown parameter '" + key + "' (see `form config`)");
    if (!kv.second.IsScalar()) throw Error(origin + ": parameter '" + key + "' must be a single value");
    try {
      std::visit(
          [&](auto member) {
            using T = std::decay_t<decltype(c.*member)>;
            if constexpr (std::is_same_v<T, form::RobustKernel>) {
              try {
                c.*member = parse_robust_kernel(kv.second.as<std::string>());
              } catch (const Error& e) {
                throw Error(origin + ": parameter '" + key + "': " + e.what());
              }
            } else {
              c.*member = kv.second.as<T>();
            }
          },
          param->field);
    } catch (const YAML::Exception&) {
      const char* type = std::holds_alternative<bool form::Config::*>(param->field)    ? "true or false"
                         : std::holds_alternative<int form::Config::*>(param->field) ? "an integer"
                                                                                    : "a number";
      throw Error(origin + ": parameter '" + key + "' must be " + type + ", got '" + kv.second.Scalar() + "'");
    }
  }
  try {
    validate(c);
  } catch (const Error& e) {
    throw Error(origin + ": " + e.what());
  }
  return c;
}

form::Config load_config(const std::string& path, const form::Config& base) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open config file");
  std::stringstream ss;
  ss << in.rdbuf();
  return config_from_yaml(ss.str(), path, base);
}

void save_config(const std::string& path, const form::Config& config) {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot write config file");
  out << config_to_yaml(config);
  if (!out) throw Error(path + ": write failed");
}

}  // namespace form::io
