#pragma once
// A sweep as a reader decodes it, before it is organized into a form::Scan grid.
// Readers fill what their format knows; organize() (organize.hpp) fills the rest.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace form::io {

struct RawCloud {
  std::vector<Eigen::Vector3f> xyz;  // sensor frame [m], in storage order
  std::vector<int> ring;             // scanline per point (0 = first row); empty if unknown
  std::vector<int> column;           // column per point when the source knows it; else empty
  std::vector<double> time;          // per-point time offset from the sweep start [s]; empty if unknown
  int rows = 0;                      // grid height when the source knows it (0 = infer)
  int cols = 0;                      // grid width when the source knows it (0 = infer)
  // Beam elevation per row [rad] (row 0 = top) when the source knows the sensor's beam table
  // (e.g. form_sim.txt beside a simulated KITTI folder); empty if unknown. Without a ring field,
  // each point then goes to the row of the nearest beam, so even a scanline without any return
  // keeps its row.
  std::vector<double> beam_elevation;
  // Every point was taken at the sweep start (a simulated sweep without motion distortion):
  // the grid still comes from the azimuth, but every time is 0.
  bool instantaneous = false;
  double stamp = 0.0;                // sweep start [s]
  std::string origin;                // file (and message/packet) this came from, for error messages
};

}  // namespace form::io
