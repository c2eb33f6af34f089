#pragma once
// Trajectory files: TUM, KITTI (3x4 poses, optional times file), evalio CSV.
#include <string>
#include <vector>

#include "form/lie.hpp"

namespace form::io {

struct StampedPose {
  double stamp = 0.0;  // [s]
  form::Pose pose = form::Pose::Identity();
};
using Trajectory = std::vector<StampedPose>;

enum class TrajectoryFormat { Tum, Kitti, EvalioCsv };

// "tum", "kitti", "csv"/"evalio"; throws form::Error otherwise.
TrajectoryFormat parse_trajectory_format(const std::string& name);

// Appends-as-you-go writer: every line is flushed, so a file cut short stays valid.
class TrajectoryWriter {
 public:
  TrajectoryWriter(const std::string& path, TrajectoryFormat format);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;
  void write(const StampedPose& pose);
  void flush();

 private:
  struct Impl;
  Impl* impl_;
};

void write_trajectory(const std::string& path, const Trajectory& trajectory, TrajectoryFormat format);

// Format detected from the content when not given. For KITTI, stamps come from
// `kitti_times_path` (one time per line) when given, else from a `times.txt` beside the
// file, else the index * 0.1 s. Throws form::Error naming the file and the line.
Trajectory read_trajectory(const std::string& path);
Trajectory read_trajectory(const std::string& path, TrajectoryFormat format,
                           const std::string& kitti_times_path = "");

}  // namespace form::io
