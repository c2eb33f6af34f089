#pragma once
// An organized scan: a rows x cols grid, row = scanline (ring), column = firing
// order along the sweep, stored row-major (index = row * cols + col).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace form {

struct Scan {
  int rows = 0;
  int cols = 0;
  std::vector<Eigen::Vector3f> points;  // sensor frame [m]; invalid cells hold anything
  std::vector<float> times;             // per-point offset from the sweep start [s]; empty if unknown
  std::vector<std::uint8_t> valid;      // 1 where the point is a real, finite return

  int size() const { return rows * cols; }
  int index(int row, int col) const { return row * cols + col; }
  const Eigen::Vector3f& at(int row, int col) const { return points[static_cast<size_t>(index(row, col))]; }
  bool is_valid(int row, int col) const { return valid[static_cast<size_t>(index(row, col))] != 0; }
  bool has_times() const { return !times.empty(); }
};

// Builds a scan from a row-major buffer of rows*cols points. Points that are NaN,
// infinite or exactly zero are marked invalid. `times` is empty or rows*cols long.
// Throws form::Error on a wrong size, or when no point is valid.
Scan make_scan(int rows, int cols, std::vector<Eigen::Vector3f> points, std::vector<float> times = {});

// Same, from a raw buffer of rows*cols*3 floats (x, y, z interleaved).
Scan make_scan(int rows, int cols, const float* xyz, const float* times = nullptr);

// Number of valid points.
int count_valid(const Scan& scan);

}  // namespace form
