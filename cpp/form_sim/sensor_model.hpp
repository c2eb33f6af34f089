#pragma once
// Beam layouts of common rotating LiDARs.
//
// Conventions: row 0 is the highest beam and rows descend in elevation (a driver's
// interleaved firing order is not reproduced: rows are sorted). Columns are in firing
// order; by default the head spins counter-clockwise seen from above, column c points at
// azimuth 2 pi c / cols (+ the row's azimuth offset), column 0 along +x (forward), and is
// fired at c / cols of the sweep period after the sweep start. `spin` = -1 turns clockwise
// (as Velodyne and Ouster heads do) and `start_azimuth_deg` moves column 0, so the readers'
// inference of spin direction and sweep start is exercised end to end. A beam's unit direction in the
// sensor frame is (cos e cos a, cos e sin a, sin e).
#include <Eigen/Core>
#include <string>
#include <vector>

namespace form::sim {

struct SensorModel {
  std::string name;
  int rows = 0;
  int cols = 0;                             // columns per sweep (default; SimOptions::cols overrides)
  std::vector<double> elevation_deg;        // per row, descending
  std::vector<double> azimuth_offset_deg;   // per row, added to the column azimuth (0 for all here)
  double min_range = 0.5;                   // [m] closer returns are dropped
  double max_range = 100.0;                 // [m]
  double rate_hz = 10.0;                    // sweeps per second
  double range_sigma = 0.015;               // Gaussian range noise [m]
  double dropout = 0.01;                    // probability a return is lost
  double outlier = 0.001;                   // probability a return has a random range
  int spin = 1;                             // +1 counter-clockwise seen from above, -1 clockwise
  double start_azimuth_deg = 0.0;           // azimuth of column 0

  // Unit direction of beam (row, col) in the sensor frame.
  Eigen::Vector3d direction(int row, int col) const;
  double azimuth(int row, int col) const;   // [rad]
  double period() const { return 1.0 / rate_hz; }
};

// "vlp16", "hdl64", "os1-64", "os0-128", "pandarxt32"; throws form::Error listing them otherwise.
SensorModel sensor_model(const std::string& name);
std::vector<std::string> sensor_names();

}  // namespace form::sim
