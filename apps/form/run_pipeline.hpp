#pragma once
// Runs the estimator over a stream of frames, writing outputs as it goes. Shared by
// `form run` (recordings) and `form demo` (simulated sequences).
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "form/config.hpp"
#include "form/estimator.hpp"
#include "form_io/scan_source.hpp"
#include "form_io/trajectory_io.hpp"

namespace form::cli {

struct Outputs {
  std::string dir;  // empty = write nothing
  io::TrajectoryFormat format = io::TrajectoryFormat::Tum;
  bool map = false;        // map.ply at the end (points with scan index and feature type)
  bool keypoints = false;  // keypoints.ply: the last scan's features in the world frame
};

struct RunResult {
  io::Trajectory causal;    // each pose as estimated when its scan arrived
  io::Trajectory smoothed;  // each pose when it left the window (or at the end)
  size_t scans = 0;         // registered
  size_t skipped = 0;       // rejected by the estimator (reported, run goes on)
  double compute_s = 0.0;   // time inside register_scan only (excludes I/O)
  double wall_s = 0.0;
  double planar_per_scan = 0.0, point_per_scan = 0.0;
  bool interrupted = false;
  double hz() const { return compute_s > 0 ? static_cast<double>(scans) / compute_s : 0.0; }
};

using FrameSource = std::function<std::optional<io::Frame>()>;

// `stop` is polled between scans (Ctrl-C). Everything written stays valid at any stop.
RunResult run_odometry(const FrameSource& next, std::optional<size_t> total, const form::Config& config,
                       const Outputs& outputs, bool quiet, const std::string& label,
                       const std::atomic<bool>* stop = nullptr);

// File name of a trajectory output, e.g. "poses_causal.tum".
std::string trajectory_file(const std::string& kind, io::TrajectoryFormat format);

}  // namespace form::cli
