#pragma once
// What each libFuzzer target does with one input (fuzz/fuzz_<name>.cpp calls fuzz_<name>), shared
// with tests/io/test_fuzz_regressions.cpp, which replays the committed seeds and past findings.
// Each returns true when the reader accepted the input, false when it rejected it with a
// form::Error; anything else (another exception, a crash, a sanitizer report) is a finding.
#include <cstring>
#include <vector>

#include "form_io/cdr.hpp"
#include "form_io/config_yaml.hpp"
#include "form_io/kitti_reader.hpp"
#include "form_io/ouster_metadata.hpp"
#include "form_io/pointcloud2.hpp"
#include "form_io/trajectory_io.hpp"
#include "fuzz_common.hpp"

namespace form_fuzz {

inline bool fuzz_pcd(const std::uint8_t* d, std::size_t n) { return run_source(d, n, "scan.pcd", "pcd"); }
inline bool fuzz_ply(const std::uint8_t* d, std::size_t n) { return run_source(d, n, "scan.ply", "ply"); }
inline bool fuzz_kitti_bin(const std::uint8_t* d, std::size_t n) { return run_source(d, n, "000000.bin", "kitti"); }
inline bool fuzz_ros1_bag(const std::uint8_t* d, std::size_t n) { return run_source(d, n, "log.bag", "rosbag"); }
inline bool fuzz_ros2_db3(const std::uint8_t* d, std::size_t n) { return run_source(d, n, "log.db3", "ros2"); }
inline bool fuzz_mcap(const std::uint8_t* d, std::size_t n) { return run_source(d, n, "log.mcap", "mcap"); }
inline bool fuzz_velodyne_pcap(const std::uint8_t* d, std::size_t n) { return run_source(d, n, "cap.pcap", "velodyne"); }

// One serialized sensor_msgs/PointCloud2; the first byte picks the encoding (even: ROS 1,
// odd: CDR). Decoded, converted and organized as the bag readers do.
inline bool fuzz_pointcloud2(const std::uint8_t* d, std::size_t n) {
  if (n < 1) return false;
  const bool cdr = (d[0] & 1) != 0;
  const std::vector<std::uint8_t> message(d + 1, d + n);  // exact size, so ASan sees overreads
  try {
    const form::io::PointCloud2 cloud = cdr ? form::io::decode_cdr_pointcloud2(message.data(), message.size(), "msg")
                                            : form::io::decode_ros1_pointcloud2(message.data(), message.size(), "msg");
    (void)form::io::make_frame(form::io::to_raw_cloud(cloud, "msg"), form::io::organize_options({}), 0);
    return true;
  } catch (const form::Error&) {
    return false;
  }
}

inline bool fuzz_ouster_metadata(const std::uint8_t* d, std::size_t n) {
  const std::string path = write_input(d, n, "meta.json");
  try {
    (void)form::io::read_ouster_metadata(path).packet_size();
    return true;
  } catch (const form::Error&) {
    return false;
  }
}

// u32 little-endian length N, N bytes of metadata JSON, then the pcap bytes.
inline bool fuzz_ouster_pcap(const std::uint8_t* d, std::size_t n) {
  if (n < 4) return false;
  std::uint32_t json_size = 0;
  std::memcpy(&json_size, d, 4);
  if (json_size > n - 4) return false;
  form::io::SourceOptions options;
  options.format = "ouster";
  options.metadata = write_input(d + 4, json_size, "ouster.json");
  return open_and_drain(write_input(d + 4 + json_size, n - 4 - json_size, "ouster.pcap"), options);
}

// A YAML config; one that loads must survive a round trip through config_to_yaml.
inline bool fuzz_config_yaml(const std::uint8_t* d, std::size_t n) {
  try {
    const form::Config config = form::io::config_from_yaml(std::string(reinterpret_cast<const char*>(d), n), "fuzz.yaml");
    (void)form::io::config_from_yaml(form::io::config_to_yaml(config), "round trip");
    return true;
  } catch (const form::Error&) {
    return false;
  }
}

// A trajectory file (format detected), its CSV metadata header, the same bytes as KITTI poses.
inline bool fuzz_trajectory(const std::uint8_t* d, std::size_t n) {
  const std::string path = write_input(d, n, "traj.txt");
  bool ok = true;
  try {
    (void)form::io::read_trajectory(path);
  } catch (const form::Error&) {
    ok = false;
  }
  try {
    (void)form::io::read_csv_metadata(path);
  } catch (const form::Error&) {
  }
  try {
    (void)form::io::read_kitti_poses(path);
  } catch (const form::Error&) {
  }
  return ok;
}

}  // namespace form_fuzz
