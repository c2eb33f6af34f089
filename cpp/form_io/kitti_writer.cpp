#include "form_io/kitti_writer.hpp"

#include <array>
#include <bit>
#include <charconv>
#include <cstdio>
#include <filesystem>

#include "form/error.hpp"
#include "form_io/trajectory_io.hpp"

namespace form::io {

static_assert(std::endian::native == std::endian::little, "KITTI .bin files are little-endian");

void write_kitti_bin(const std::string& path, const form::Scan& scan, const std::vector<float>& intensity) {
  if (!intensity.empty() && intensity.size() != static_cast<size_t>(scan.size()))
    throw form::Error(path + ": intensity has " + std::to_string(intensity.size()) + " values for " +
                      std::to_string(scan.size()) + " cells");
  std::vector<float> records;
  records.reserve(static_cast<size_t>(scan.size()) * 4);
  for (int i = 0; i < scan.size(); ++i) {  // row-major = ring by ring from the top, columns in order
    if (!scan.valid[static_cast<size_t>(i)]) continue;
    const Eigen::Vector3f& p = scan.points[static_cast<size_t>(i)];
    records.insert(records.end(), {p.x(), p.y(), p.z(), intensity.empty() ? 0.0f : intensity[static_cast<size_t>(i)]});
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw form::Error(path + ": cannot open for writing");
  out.write(reinterpret_cast<const char*>(records.data()), static_cast<std::streamsize>(records.size() * sizeof(float)));
  if (!out) throw form::Error(path + ": write failed");
}

std::string format_kitti_pose(const form::Pose& pose) {
  std::string line;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (!line.empty()) line += ' ';
      line += format_shortest(pose.matrix()(r, c));
    }
  }
  return line;
}

KittiSequenceWriter::KittiSequenceWriter(const std::string& dir) : dir_(dir) {
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(dir) / "velodyne", ec);
  if (ec) throw form::Error(dir + ": cannot create the sequence folder (" + ec.message() + ")");
  const std::string times = (std::filesystem::path(dir) / "times.txt").string();
  const std::string poses = (std::filesystem::path(dir) / "poses.txt").string();
  times_.open(times, std::ios::trunc);
  if (!times_) throw form::Error(times + ": cannot open for writing");
  poses_.open(poses, std::ios::trunc);
  if (!poses_) throw form::Error(poses + ": cannot open for writing");
}

std::string KittiSequenceWriter::bin_path(int index) const {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.bin", index);
  return (std::filesystem::path(dir_) / "velodyne" / name).string();
}

void KittiSequenceWriter::write(const form::Scan& scan, double stamp, const form::Pose& pose) {
  write_kitti_bin(bin_path(count_), scan);
  times_ << format_shortest(stamp) << '\n' << std::flush;
  poses_ << format_kitti_pose(pose) << '\n' << std::flush;
  if (!times_ || !poses_) throw form::Error(dir_ + ": writing times.txt / poses.txt failed");
  ++count_;
}

}  // namespace form::io
