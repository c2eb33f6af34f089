#pragma once
// A run folder as written by `form run -o DIR` (and each variant folder of `form demo -o`):
//   poses_causal.{tum,txt,csv}, poses_smoothed.{tum,txt,csv}  (KITTI .txt with times_*.txt)
//   stats.csv    one row per registered scan (columns below)
//   config.yaml  the configuration used (shown verbatim)
//   map.ply      optional, the final map
//   ground_truth.{tum,txt,csv}  optional, used when no ground truth is given explicitly
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "form/estimator.hpp"
#include "form_io/trajectory_io.hpp"

namespace form::eval {

// Columns of stats.csv the report needs; any others are kept too.
inline const std::vector<std::string> kStatsColumns = {
    "scan",          "stamp",         "planar_features", "point_features", "planar_matches", "point_matches",
    "window_size",   "keyscans",      "map_points",      "ms_extract",     "ms_map",         "ms_match",
    "ms_semilinear", "ms_full",       "ms_marginalize",  "ms_total"};

// Column name -> one value per row.
using StatsTable = std::map<std::string, std::vector<double>>;

// Header line, then numbers; throws form::Error naming the file and line on a missing
// kStatsColumns entry, a row of the wrong width or a bad number.
StatsTable read_stats_csv(const std::string& path);
std::size_t num_rows(const StatsTable& table);

struct RunFolder {
  std::string dir;   // as given
  std::string name;  // label in the report: the folder name
  io::Trajectory causal, smoothed;
  StatsTable stats;
  std::string config_yaml;                 // empty when there is no config.yaml
  std::vector<form::MapPoint> map;         // subsampled; empty without map.ply
  std::size_t map_points_total = 0;        // before subsampling
  std::optional<io::Trajectory> ground_truth;
  std::string ground_truth_path;
};

// Loads everything in `dir`. `ground_truth_path` (may be empty) takes precedence over a
// ground_truth.* file in the folder. Throws form::Error "DIR: no poses_causal.* (...)"
// style messages naming the folder and the missing or bad file.
RunFolder load_run_folder(const std::string& dir, const std::string& ground_truth_path,
                          std::size_t max_map_points = 20000);

}  // namespace form::eval
