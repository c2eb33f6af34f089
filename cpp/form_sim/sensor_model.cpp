#include "form_sim/sensor_model.hpp"

#include <cmath>
#include <numbers>

#include "form/error.hpp"

namespace form::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// n evenly spaced values from `first` to `last`.
std::vector<double> linspace(double first, double last, int n) {
  std::vector<double> v(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) v[static_cast<size_t>(i)] = n == 1 ? first : first + (last - first) * i / (n - 1);
  return v;
}

SensorModel make(const std::string& name, int cols, std::vector<double> elevation, double min_range, double max_range,
                 double sigma) {
  SensorModel m;
  m.name = name;
  m.rows = static_cast<int>(elevation.size());
  m.cols = cols;
  m.elevation_deg = std::move(elevation);
  m.azimuth_offset_deg.assign(static_cast<size_t>(m.rows), 0.0);
  m.min_range = min_range;
  m.max_range = max_range;
  m.range_sigma = sigma;
  return m;
}

}  // namespace

Eigen::Vector3d SensorModel::direction(int row, int col) const {
  const double e = elevation_deg[static_cast<size_t>(row)] * kDeg;
  const double a = azimuth(row, col);
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

double SensorModel::azimuth(int row, int col) const {
  return start_azimuth_deg * kDeg + spin * 2.0 * std::numbers::pi * col / cols +
         azimuth_offset_deg[static_cast<size_t>(row)] * kDeg;
}

std::vector<std::string> sensor_names() { return {"vlp16", "hdl64", "os1-64", "os0-128", "pandarxt32"}; }

SensorModel sensor_model(const std::string& name) {
  if (name == "vlp16") {
    // Velodyne VLP-16: 16 beams, -15..+15 deg in 2 deg steps (real: ~1800 columns at 10 Hz).
    return make(name, 1024, linspace(15.0, -15.0, 16), 0.5, 100.0, 0.02);
  }
  if (name == "hdl64") {
    // Velodyne HDL-64E: upper block of 32 lasers +2..-8.33 deg (1/3 deg apart), lower block of
    // 32 lasers -8.87..-24.87 deg (~1/2 deg apart) (real: ~2048 columns at 10 Hz).
    std::vector<double> e = linspace(2.0, 2.0 - 31.0 / 3.0, 32);
    const std::vector<double> lower = linspace(-8.87, -24.87, 32);
    e.insert(e.end(), lower.begin(), lower.end());
    return make(name, 1024, std::move(e), 0.9, 120.0, 0.02);
  }
  if (name == "os1-64") {
    // Ouster OS1-64: 64 beams uniform over 33.2 deg (+16.6..-16.6).
    return make(name, 1024, linspace(16.6, -16.6, 64), 0.3, 120.0, 0.015);
  }
  if (name == "os0-128") {
    // Ouster OS0-128: 128 beams uniform over 90 deg (+45..-45), short range.
    return make(name, 1024, linspace(45.0, -45.0, 128), 0.3, 75.0, 0.015);
  }
  if (name == "pandarxt32") {
    // Hesai PandarXT-32: 32 beams +15..-16 deg in 1 deg steps, 1000 columns at 10 Hz.
    return make(name, 1000, linspace(15.0, -16.0, 32), 0.05, 120.0, 0.01);
  }
  std::string valid;
  for (const std::string& n : sensor_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw form::Error("sim: unknown sensor '" + name + "' (valid: " + valid + ")");
}

}  // namespace form::sim
