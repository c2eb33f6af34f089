#pragma once
// Trajectory files: TUM, KITTI (3x4 poses, optional times file), evalio CSV.
//
//   TUM        `stamp tx ty tz qx qy qz qw`, whitespace separated, `#` comments.
//   KITTI      12 numbers a line (row-major 3x4 [R|t]); no stamps in the file.
//   evalio CSV `sec.nsec,x,y,z,qx,qy,qz,qw` after `# `-prefixed header lines (a YAML
//              metadata block, then `# timestamp, x, y, z, qx, qy, qz, qw`).
//
// Stamps are double seconds. A double holds ~16 significant digits, so an epoch stamp
// (~1.6e9 s) keeps about 0.2 us: reading picks the double nearest the decimal text,
// and writing prints the shortest decimal that reads back as the same double, padded to
// nanoseconds. Double -> text -> double is therefore exact.
#include <string>
#include <string_view>
#include <utility>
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
std::string to_string(TrajectoryFormat format);

// Appends-as-you-go writer: every line is flushed, so a file cut short stays valid.
// KITTI files carry no stamps; use write_kitti_times() for those.
class TrajectoryWriter {
 public:
  TrajectoryWriter(const std::string& path, TrajectoryFormat format);
  // `csv_metadata` are YAML lines ("key: value") written as evalio's `# ` header block
  // (see evalio_ground_truth_metadata / evalio_experiment_metadata). Ignored for TUM/KITTI.
  TrajectoryWriter(const std::string& path, TrajectoryFormat format,
                   const std::vector<std::string>& csv_metadata);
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
void write_trajectory(const std::string& path, const Trajectory& trajectory, TrajectoryFormat format,
                      const std::vector<std::string>& csv_metadata);
// One stamp a line, the companion of a KITTI pose file.
void write_kitti_times(const std::string& path, const Trajectory& trajectory);

// Format detected from the content when not given. For KITTI, stamps come from
// `kitti_times_path` (one time per line) when given, else from a `times.txt` beside the
// file, else the index * 0.1 s. Throws form::Error naming the file and the line.
// Quaternions / rotation blocks are re-normalized; stamps must strictly increase.
Trajectory read_trajectory(const std::string& path);
Trajectory read_trajectory(const std::string& path, TrajectoryFormat format,
                           const std::string& kitti_times_path = "");

// Format of a trajectory file from its first data line (comma -> CSV, 8 numbers -> TUM,
// 12 -> KITTI). Throws form::Error when it is none of them.
TrajectoryFormat detect_trajectory_format(const std::string& path);

// Top-level `key: value` pairs of an evalio CSV metadata header, in file order
// (values as written, nested blocks skipped). Empty for files without one.
std::vector<std::pair<std::string, std::string>> read_csv_metadata(const std::string& path);

// evalio's metadata blocks (yaml.safe_dump order: keys sorted).
std::vector<std::string> evalio_ground_truth_metadata(const std::string& sequence);
struct EvalioExperiment {
  std::string name, sequence, pipeline, pipeline_version;
  long sequence_length = 0;
  std::vector<std::pair<std::string, std::string>> pipeline_params;  // values as YAML scalars
  std::string status = "started";  // complete | fail | started
  double total_elapsed = -1.0;     // [s]; < 0 writes null
  double max_step_elapsed = -1.0;  // [s]; < 0 writes null
};
std::vector<std::string> evalio_experiment_metadata(const EvalioExperiment& experiment);

// Replaces the `#` header of an existing evalio CSV (evalio rewrites it when a run ends).
void rewrite_csv_metadata(const std::string& path, const std::vector<std::string>& csv_metadata);

// Stamp text helpers used by the readers/writers: "sec.nnnnnnnnn" (9 digits).
double parse_stamp(std::string_view text);  // throws form::Error on bad text
std::string format_stamp(double stamp);
// Shortest text that reads back as the same double (exact round trip).
std::string format_shortest(double value);

}  // namespace form::io
