#include "form_eval/report_html_run.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "form/error.hpp"
#include "form_eval/report_html_map.hpp"

namespace form::eval {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

// The first existing file among stem + each extension, or "".
std::string find_with_ext(const fs::path& dir, const std::string& stem) {
  for (const char* ext : {".tum", ".txt", ".csv"}) {
    const fs::path p = dir / (stem + ext);
    if (fs::is_regular_file(p)) return p.string();
  }
  return "";
}

io::Trajectory read_poses(const fs::path& dir, const std::string& kind) {
  const std::string path = find_with_ext(dir, "poses_" + kind);
  if (path.empty()) {
    throw Error(dir.string() + ": not a run folder: no poses_" + kind +
                ".tum/.txt/.csv (write one with `form run PATH -o " + dir.string() + "`)");
  }
  io::Trajectory t;
  if (fs::path(path).extension() == ".txt") {
    // KITTI poses carry no stamps: the run writes them beside the poses.
    const fs::path times = dir / ("times_" + kind + ".txt");
    t = io::read_trajectory(path, io::TrajectoryFormat::Kitti, fs::exists(times) ? times.string() : "");
  } else {
    t = io::read_trajectory(path);
  }
  if (t.empty()) throw Error(path + ": no poses");
  return t;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

StatsTable read_stats_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) throw Error(path + ": empty file, expected a header line");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = split_commas(line);
  for (const std::string& c : kStatsColumns) {
    if (std::find(header.begin(), header.end(), c) == header.end()) {
      throw Error(path + ": header has no '" + c + "' column");
    }
  }
  StatsTable table;
  for (const std::string& c : header) table[c];
  for (int number = 2; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> cells = split_commas(line);
    if (cells.size() != header.size()) {
      throw Error(path + ":" + std::to_string(number) + ": " + std::to_string(cells.size()) + " values, header has " +
                  std::to_string(header.size()));
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      double v = 0.0;
      const char* end = cells[i].data() + cells[i].size();
      const auto [ptr, ec] = std::from_chars(cells[i].data(), end, v);
      if (ec != std::errc() || ptr != end) {
        throw Error(path + ":" + std::to_string(number) + ": bad number '" + cells[i] + "' in column " + header[i]);
      }
      table[header[i]].push_back(v);
    }
  }
  return table;
}

std::size_t num_rows(const StatsTable& table) { return table.empty() ? 0 : table.begin()->second.size(); }

RunFolder load_run_folder(const std::string& dir, const std::string& ground_truth_path, std::size_t max_map_points) {
  const fs::path d(dir);
  if (!fs::is_directory(d)) throw Error(dir + ": no such run folder");
  RunFolder run;
  run.dir = dir;
  run.name = fs::absolute(d).lexically_normal().filename().string();
  if (run.name.empty()) run.name = fs::absolute(d).lexically_normal().parent_path().filename().string();
  run.causal = read_poses(d, "causal");
  run.smoothed = read_poses(d, "smoothed");
  const fs::path stats = d / "stats.csv";
  if (!fs::is_regular_file(stats)) throw Error(dir + ": not a run folder: no stats.csv");
  run.stats = read_stats_csv(stats.string());
  if (fs::is_regular_file(d / "config.yaml")) run.config_yaml = read_text(d / "config.yaml");
  if (fs::is_regular_file(d / "map.ply")) {
    const std::vector<form::MapPoint> map = read_map_ply((d / "map.ply").string());
    run.map_points_total = map.size();
    run.map = subsample(map, max_map_points);
  }
  run.ground_truth_path = ground_truth_path.empty() ? find_with_ext(d, "ground_truth") : ground_truth_path;
  if (!run.ground_truth_path.empty()) {
    // A ground_truth.txt is KITTI; its times.txt sits beside it (read_trajectory finds it).
    run.ground_truth = io::read_trajectory(run.ground_truth_path);
    if (run.ground_truth->empty()) throw Error(run.ground_truth_path + ": no poses in the ground truth");
  }
  return run;
}

}  // namespace form::eval
