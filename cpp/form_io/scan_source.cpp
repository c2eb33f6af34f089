// open_source / detect_format: picks the reader for a path and wraps it as a ScanSource.
#include "form_io/scan_source.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>

#include "form/error.hpp"
#include "form_io/bag_sources.hpp"
#include "form_io/file_sequence_source.hpp"
#include "form_io/file_utils.hpp"
#include "form_io/kitti_reader.hpp"
#include "form_io/ouster_pcap.hpp"
#include "form_io/pcap_file.hpp"
#include "form_io/pcd_reader.hpp"
#include "form_io/ply_reader.hpp"
#include "form_io/velodyne_pcap.hpp"

namespace form::io {
namespace fs = std::filesystem;

namespace {

const char* const kSupported =
    "supported: kitti (folder of .bin), pcd (file or folder), ply (file or folder), velodyne (.pcap), "
    "ouster (.pcap + metadata .json), rosbag (.bag), ros2 (bag folder with metadata.yaml / .db3), mcap (.mcap)";

std::string file_magic(const std::string& path, size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  s.resize(static_cast<size_t>(in.gcount()));
  return s;
}

bool any_file_with(const std::string& folder, const std::string& ext) { return !list_files(folder, ext).empty(); }

std::string detect_file(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".bin") return "kitti";
  if (ext == ".pcd") return "pcd";
  if (ext == ".ply") return "ply";
  if (ext == ".bag") return "rosbag";
  if (ext == ".db3") return "ros2";
  if (ext == ".mcap") return "mcap";
  if (ext == ".pcap" || ext == ".pcapng") return pcap_sensor_kind(path);
  const std::string magic = file_magic(path, 16);
  if (magic.rfind("#ROSBAG", 0) == 0) return "rosbag";
  if (magic.rfind("\x89MCAP", 0) == 0) return "mcap";
  if (magic.rfind("SQLite format 3", 0) == 0) return "ros2";
  if (magic.rfind("ply", 0) == 0) return "ply";
  if (magic.rfind("# .PCD", 0) == 0 || magic.rfind("VERSION", 0) == 0) return "pcd";
  if (magic.size() >= 4) {
    std::uint32_t m = 0;
    std::memcpy(&m, magic.data(), 4);
    if (m == 0xa1b2c3d4u || m == 0xd4c3b2a1u || m == 0xa1b23c4du || m == 0x4d3cb2a1u || m == 0x0a0d0d0au) {
      return pcap_sensor_kind(path);
    }
  }
  throw form::Error(path + ": cannot tell the format of this file (" + kSupported + "; or pass --format)");
}

std::string detect_folder(const std::string& path) {
  if (fs::is_regular_file(fs::path(path) / "metadata.yaml") || any_file_with(path, ".db3")) return "ros2";
  if (fs::is_directory(fs::path(path) / "velodyne") || any_file_with(path, ".bin")) return "kitti";
  if (any_file_with(path, ".pcd")) return "pcd";
  if (any_file_with(path, ".ply")) return "ply";
  if (any_file_with(path, ".mcap")) return "mcap";
  if (any_file_with(path, ".bag")) return "rosbag";
  throw form::Error(path + ": folder holds no scans in a known format (" + kSupported + ")");
}

FileSequence file_sequence(const std::string& path, const std::string& ext, const std::string& kind) {
  FileSequence seq;
  seq.root = path;
  if (fs::is_directory(path)) {
    seq.kind = kind + " folder";
    seq.files = list_files(path, ext);
    if (seq.files.empty()) throw form::Error(path + ": no " + ext + " files in this folder");
    const fs::path times = fs::path(path) / "times.txt";
    if (fs::is_regular_file(times)) seq.stamps = read_number_column(times.string());
  } else {
    seq.kind = kind + " file";
    seq.files = {path};
  }
  return seq;
}

}  // namespace

std::string detect_format(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return detect_folder(path);
  if (fs::is_regular_file(path, ec)) return detect_file(path);
  throw form::Error(path + ": no such file or folder");
}

OrganizeOptions organize_options(const SourceOptions& options, double default_rate) {
  OrganizeOptions o;
  o.rows = options.rows;
  o.cols = options.cols;
  o.rate_hz = options.rate_hz > 0 ? options.rate_hz : (default_rate > 0 ? default_rate : 10.0);
  o.min_range = options.min_range;
  o.max_range = options.max_range;
  return o;
}

Frame make_frame(RawCloud cloud, const OrganizeOptions& options, int index) {
  normalize_times(cloud);
  if (count_usable_points(cloud, options) == 0) {
    const std::string what = cloud.xyz.empty() ? "no points" : "no usable point (all " + std::to_string(cloud.xyz.size()) +
                                                                   " are NaN, zero or out of range)";
    const std::string name = cloud.origin.empty() ? std::string("point cloud") : cloud.origin;
    throw EmptyScan(name + ": " + what, index, name);
  }
  Frame frame;
  frame.scan = organize(cloud, options);
  frame.stamp = cloud.stamp;
  frame.index = index;
  frame.origin = std::move(cloud.origin);
  return frame;
}

int recovered_scanlines(RawCloud cloud, const OrganizeOptions& options) {
  if (!cloud.ring.empty() || cloud.rows > 0 || !cloud.beam_elevation.empty()) return -1;
  normalize_times(cloud);
  if (count_usable_points(cloud, options) == 0) return 0;
  return organize(cloud, options).rows;
}

int likely_beam_count(int found) {
  for (const int beams : {16, 32, 40, 64, 80, 128}) {
    if (beams >= found) return 3 * beams <= 4 * found ? beams : found;
  }
  return found;
}

std::unique_ptr<ScanSource> open_source(const std::string& path, const SourceOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw form::Error(path + ": no such file or folder");
  const std::string format = options.format.empty() || options.format == "auto" ? detect_format(path) : options.format;
  if (format == "kitti") {
    FileSequence seq;
    seq.root = path;
    seq.read = read_kitti_bin;
    if (fs::is_directory(path)) {
      const KittiLayout layout = find_kitti_layout(path);
      seq.kind = "KITTI folder";
      seq.read = kitti_bin_reader(layout);
      seq.files = list_files(layout.scans, ".bin");
      if (seq.files.empty()) throw form::Error(path + ": no .bin scans (looked in " + layout.scans + ")");
      if (!layout.times.empty()) seq.stamps = read_number_column(layout.times);
      if (!layout.poses.empty()) seq.poses = read_kitti_poses(layout.poses);
    } else {
      seq.kind = "KITTI scan";
      seq.files = {path};
    }
    return make_file_sequence_source(std::move(seq), options);
  }
  if (format == "pcd" || format == "ply") {
    FileSequence seq = file_sequence(path, "." + format, format == "pcd" ? "PCD" : "PLY");
    seq.read = format == "pcd" ? read_pcd : read_ply;
    return make_file_sequence_source(std::move(seq), options);
  }
  if (format == "velodyne") return open_velodyne_pcap(path, options);
  if (format == "ouster") return open_ouster_pcap(path, options);
  if (format == "rosbag") return open_rosbag_source(path, options);
  if (format == "ros2") return open_ros2_source(path, options);
  if (format == "mcap") return open_mcap_source(path, options);
  throw form::Error("unknown input format '" + format + "' (" + kSupported + ")");
}

}  // namespace form::io
