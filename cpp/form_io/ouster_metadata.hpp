#pragma once
// Ouster sensor metadata JSON: the flat layout of firmware 2.x (beam_altitude_angles,
// data_format{...}, lidar_to_sensor_transform, ...), the reduced legacy file (beam angles and
// lidar_mode only) and the nested layout of newer SDKs (sensor_info, beam_intrinsics,
// lidar_intrinsics, lidar_data_format, config_params). Missing values get the firmware 2.0
// defaults (documented at each field).
#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace form::io {

enum class OusterProfile { Legacy, Single, Dual, LowBandwidth };

struct OusterMetadata {
  std::string path;
  std::string prod_line;                  // e.g. "OS-1-128" ("" when absent)
  std::string lidar_mode;                 // e.g. "1024x10"
  int rows = 0;                           // pixels_per_column (default: number of beams)
  int cols = 0;                           // columns_per_frame (default: from lidar_mode)
  int columns_per_packet = 16;
  double rate_hz = 10.0;                  // from lidar_mode
  std::vector<double> altitude_deg;       // per beam
  std::vector<double> azimuth_deg;        // per beam
  std::vector<int> pixel_shift;           // per beam (default: from the beam azimuths)
  double beam_origin_mm = 12.163;         // lidar_origin_to_beam_origin_mm (default: OS-1 fw 2.0)
  Eigen::Matrix4d lidar_to_sensor;        // translation in mm (default: 180 deg about z, 36.18 mm up)
  OusterProfile profile = OusterProfile::Legacy;
  std::string profile_name = "LEGACY";
  int lidar_port = 7502;

  size_t packet_size() const;             // bytes of one lidar UDP packet
};

// Throws form::Error naming the file for unreadable JSON, missing beam tables, inconsistent
// sizes or an unsupported udp_profile_lidar.
OusterMetadata read_ouster_metadata(const std::string& path);

}  // namespace form::io
