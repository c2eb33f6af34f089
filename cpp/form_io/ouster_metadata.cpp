#include "form_io/ouster_metadata.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "form/error.hpp"

namespace form::io {
namespace {

using nlohmann::json;

// A key at the top level or inside one of the nested sections of newer metadata files.
const json* find_key(const json& root, const char* key) {
  if (root.contains(key)) return &root[key];
  for (const char* section : {"data_format", "lidar_data_format", "beam_intrinsics", "lidar_intrinsics",
                              "sensor_info", "config_params"}) {
    if (root.contains(section) && root[section].is_object() && root[section].contains(key)) return &root[section][key];
  }
  return nullptr;
}

template <typename T>
std::vector<T> number_list(const json& root, const char* key, const std::string& path) {
  const json* v = find_key(root, key);
  if (v == nullptr) return {};
  if (!v->is_array()) throw form::Error(path + ": '" + key + "' is not a list");
  std::vector<T> out;
  for (const json& x : *v) {
    if (!x.is_number()) throw form::Error(path + ": '" + key + "' holds a non-number");
    out.push_back(x.get<T>());
  }
  return out;
}

std::string string_value(const json& root, const char* key) {
  const json* v = find_key(root, key);
  return v != nullptr && v->is_string() ? v->get<std::string>() : std::string();
}

}  // namespace

size_t OusterMetadata::packet_size() const {
  const size_t h = static_cast<size_t>(rows), c = static_cast<size_t>(columns_per_packet);
  switch (profile) {
    case OusterProfile::Legacy: return c * (16 + h * 12 + 4);
    case OusterProfile::Single: return 32 + c * (12 + h * 12) + 32;
    case OusterProfile::Dual: return 32 + c * (12 + h * 16) + 32;
    case OusterProfile::LowBandwidth: return 32 + c * (12 + h * 4) + 32;
  }
  return 0;
}

OusterMetadata read_ouster_metadata(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw form::Error(path + ": cannot open Ouster metadata");
  json root;
  try {
    root = json::parse(in);
  } catch (const json::exception& e) {
    throw form::Error(path + ": not valid JSON (" + e.what() + ")");
  }
  if (!root.is_object()) throw form::Error(path + ": Ouster metadata is not a JSON object");
  OusterMetadata m;
  m.path = path;
  try {
    m.prod_line = string_value(root, "prod_line");
    m.lidar_mode = string_value(root, "lidar_mode");
    m.altitude_deg = number_list<double>(root, "beam_altitude_angles", path);
    m.azimuth_deg = number_list<double>(root, "beam_azimuth_angles", path);
    m.pixel_shift = number_list<int>(root, "pixel_shift_by_row", path);
    if (const json* v = find_key(root, "pixels_per_column"); v && v->is_number_integer()) m.rows = v->get<int>();
    if (const json* v = find_key(root, "columns_per_frame"); v && v->is_number_integer()) m.cols = v->get<int>();
    if (const json* v = find_key(root, "columns_per_packet"); v && v->is_number_integer()) m.columns_per_packet = v->get<int>();
    if (const json* v = find_key(root, "lidar_origin_to_beam_origin_mm"); v && v->is_number()) m.beam_origin_mm = v->get<double>();
    if (const json* v = find_key(root, "udp_port_lidar"); v && v->is_number_integer()) m.lidar_port = v->get<int>();
    const std::string profile = string_value(root, "udp_profile_lidar");
    if (!profile.empty()) m.profile_name = profile;
    const std::vector<double> transform = number_list<double>(root, "lidar_to_sensor_transform", path);
    m.lidar_to_sensor << -1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1;
    if (!transform.empty()) {
      if (transform.size() != 16) throw form::Error(path + ": lidar_to_sensor_transform must hold 16 numbers");
      for (int i = 0; i < 16; ++i) m.lidar_to_sensor(i / 4, i % 4) = transform[static_cast<size_t>(i)];
    }
  } catch (const json::exception& e) {
    throw form::Error(path + ": bad Ouster metadata value (" + e.what() + ")");
  }
  if (m.profile_name == "LEGACY") m.profile = OusterProfile::Legacy;
  else if (m.profile_name == "RNG19_RFL8_SIG16_NIR16") m.profile = OusterProfile::Single;
  else if (m.profile_name == "RNG19_RFL8_SIG16_NIR16_DUAL") m.profile = OusterProfile::Dual;
  else if (m.profile_name == "RNG15_RFL8_NIR8") m.profile = OusterProfile::LowBandwidth;
  else {
    throw form::Error(path + ": unsupported udp_profile_lidar '" + m.profile_name +
                      "' (LEGACY, RNG19_RFL8_SIG16_NIR16, RNG19_RFL8_SIG16_NIR16_DUAL, RNG15_RFL8_NIR8)");
  }
  if (m.altitude_deg.empty() || m.altitude_deg.size() != m.azimuth_deg.size()) {
    throw form::Error(path + ": beam_altitude_angles and beam_azimuth_angles missing or of different lengths");
  }
  if (m.rows == 0) m.rows = static_cast<int>(m.altitude_deg.size());
  if (static_cast<size_t>(m.rows) != m.altitude_deg.size()) {
    throw form::Error(path + ": pixels_per_column " + std::to_string(m.rows) + " differs from the " +
                      std::to_string(m.altitude_deg.size()) + " beam angles");
  }
  // lidar_mode "WxR": columns per frame and rotation rate.
  const size_t x = m.lidar_mode.find('x');
  if (x != std::string::npos) {
    const int w = std::atoi(m.lidar_mode.substr(0, x).c_str());
    const int r = std::atoi(m.lidar_mode.substr(x + 1).c_str());
    if (m.cols == 0) m.cols = w;
    if (r > 0) m.rate_hz = r;
  }
  if (m.cols <= 0 || m.cols > 8192) throw form::Error(path + ": no valid columns_per_frame or lidar_mode");
  if (m.columns_per_packet <= 0 || m.columns_per_packet > m.cols) throw form::Error(path + ": bad columns_per_packet");
  if (m.pixel_shift.empty()) {
    // Older files omit the shifts: align columns by the beam azimuth offsets.
    const double lowest = *std::min_element(m.azimuth_deg.begin(), m.azimuth_deg.end());
    for (double a : m.azimuth_deg) m.pixel_shift.push_back(static_cast<int>(std::lround((a - lowest) / 360.0 * m.cols)));
  }
  if (m.pixel_shift.size() != static_cast<size_t>(m.rows)) throw form::Error(path + ": pixel_shift_by_row has the wrong length");
  return m;
}

}  // namespace form::io
