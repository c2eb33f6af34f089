#include "form_io/kitti_reader.hpp"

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
  }
  return layout;
}

}  // namespace form::io
