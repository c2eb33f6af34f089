#include "form_io/kitti_reader.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "form/error.hpp"
#include "form_io/file_utils.hpp"

namespace form::io {

RawCloud read_kitti_bin(const std::string& path) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  if (bytes.size() % 16 != 0) {
    throw form::Error(path + ": KITTI .bin size " + std::to_string(bytes.size()) +
                      " is not a multiple of 16 bytes (float32 x, y, z, intensity): truncated or not a KITTI scan");
  }
  RawCloud cloud;
  cloud.origin = path;
  const size_t n = bytes.size() / 16;
  cloud.xyz.resize(n);
  for (size_t i = 0; i < n; ++i) {
    float v[3];
    std::memcpy(v, bytes.data() + 16 * i, sizeof(v));
    cloud.xyz[i] = Eigen::Vector3f(v[0], v[1], v[2]);
  }
  return cloud;
}

std::vector<form::Pose> read_kitti_poses(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw form::Error(path + ": cannot open file");
  std::vector<form::Pose> poses;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream ss(line);
    double m[12];
    for (double& v : m) {
      if (!(ss >> v)) throw form::Error(path + ":" + std::to_string(number) + ": expected 12 numbers (KITTI 3x4 pose)");
    }
    form::Pose pose = form::Pose::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) pose.matrix()(r, c) = m[4 * r + c];
    }
    poses.push_back(pose);
  }
  return poses;
}

KittiLayout find_kitti_layout(const std::string& path) {
  namespace fs = std::filesystem;
  KittiLayout layout;
  const fs::path root(path);
  layout.scans = fs::is_directory(root / "velodyne") ? (root / "velodyne").string() : root.string();
  const fs::path scans(layout.scans);
  for (const fs::path& dir : {scans, scans.parent_path()}) {
    if (layout.times.empty() && fs::is_regular_file(dir / "times.txt")) layout.times = (dir / "times.txt").string();
    if (layout.poses.empty() && fs::is_regular_file(dir / "poses.txt")) layout.poses = (dir / "poses.txt").string();
    if (layout.sensor.empty() && fs::is_regular_file(dir / "form_sim.txt")) layout.sensor = (dir / "form_sim.txt").string();
  }
  return layout;
}

SensorGrid read_sensor_grid(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw form::Error(path + ": cannot open file");
  SensorGrid grid;
  std::string line;
  int number = 0;
  auto bad = [&](const std::string& what) { return form::Error(path + ":" + std::to_string(number) + ": " + what); };
  while (std::getline(in, line)) {
    ++number;
    line = line.substr(0, line.find('#'));
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(0, colon);
    std::string value = line.substr(colon + 1);
    if (key == "rows" || key == "cols") {
      std::istringstream ss(value);
      int v = 0;
      if (!(ss >> v) || v <= 0 || v > 65536) throw bad(key + " must be a positive integer");
      (key == "rows" ? grid.rows : grid.cols) = v;
    } else if (key == "distortion") {
      std::istringstream ss(value);
      std::string v;
      ss >> v;
      if (v != "true" && v != "false") throw bad("distortion must be true or false");
      grid.distortion = v == "true";
    } else if (key == "elevation_deg") {
      const size_t open = value.find('['), close = value.find(']');
      if (open == std::string::npos || close == std::string::npos || close < open) throw bad("elevation_deg must be a [list] on one line");
      std::string list = value.substr(open + 1, close - open - 1);
      for (char& c : list) c = c == ',' ? ' ' : c;
      std::istringstream ss(list);
      double deg = 0.0;
      while (ss >> deg) {
        if (!std::isfinite(deg) || std::abs(deg) > 90.0) throw bad("elevation out of [-90, 90] degrees");
        grid.elevation_rad.push_back(deg * 3.14159265358979323846 / 180.0);
      }
      if (!ss.eof()) throw bad("elevation_deg holds something that is not a number");
    }
  }
  if (!grid.elevation_rad.empty() && grid.rows > 0 && static_cast<int>(grid.elevation_rad.size()) != grid.rows) {
    throw form::Error(path + ": elevation_deg lists " + std::to_string(grid.elevation_rad.size()) + " beams for " +
                      std::to_string(grid.rows) + " rows");
  }
  return grid;
}

std::function<RawCloud(const std::string&)> kitti_bin_reader(const KittiLayout& layout) {
  if (layout.sensor.empty()) return read_kitti_bin;
  SensorGrid grid = read_sensor_grid(layout.sensor);
  return [grid = std::move(grid)](const std::string& path) {
    RawCloud cloud = read_kitti_bin(path);
    cloud.rows = grid.rows;
    cloud.cols = grid.cols;
    cloud.beam_elevation = grid.elevation_rad;
    cloud.instantaneous = !grid.distortion;
    return cloud;
  };
}

}  // namespace form::io
