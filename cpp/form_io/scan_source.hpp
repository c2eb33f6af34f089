#pragma once
// A stream of organized scans read from a file or folder, whatever its format. `form run` uses it.
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "form/error.hpp"
#include "form/lie.hpp"
#include "form/scan.hpp"
#include "form_io/organize.hpp"
#include "form_io/raw_cloud.hpp"

namespace form::io {

struct Frame {
  form::Scan scan;
  double stamp = 0.0;  // sweep start [s]
  int index = 0;       // 0-based scan number in the source
  std::string origin;  // file (and packet/message) it came from
};

// A sweep that was read fine but holds no usable point (0 points, or all NaN / zero / out of the
// range limits). The source has already moved past it, so a caller may skip the scan and go on
// reading (`form run` does, with a warning); what() names the file or message. Every other
// form::Error from a source (truncated or corrupt data) means the stream cannot go on.
class EmptyScan : public form::Error {
 public:
  EmptyScan(const std::string& what, int index, std::string origin)
      : form::Error(what), index(index), origin(std::move(origin)) {}
  int index;           // scan number in the source
  std::string origin;  // file (and packet/message)
};

struct SourceOptions {
  std::string format = "auto";  // auto, kitti, pcd, ply, velodyne, ouster, rosbag, ros2, mcap
  std::string topic;            // bag topic (empty = the only / first PointCloud2 topic)
  std::string metadata;         // Ouster sensor JSON (empty = beside the pcap)
  int rows = 0;                 // 0 = infer
  int cols = 0;                 // 0 = infer
  double rate_hz = 0.0;         // 0 = infer, else 10 Hz
  bool last_return = false;     // dual-return sensors: last instead of strongest
  double min_range = 0.0;       // [m], 0 = no limit
  double max_range = 0.0;       // [m], 0 = no limit
};

class ScanSource {
 public:
  virtual ~ScanSource() = default;
  // The next scan; nullopt at the end. Throws form::Error on corrupt data.
  virtual std::optional<Frame> next() = 0;
  // e.g. "KITTI folder /x (154 scans, 64 x 2048)"
  virtual std::string description() const = 0;
  // Number of scans, when known up front.
  virtual std::optional<size_t> size_hint() const { return std::nullopt; }
  // Reference poses (stamp [s], pose) shipped with the data, if any.
  virtual std::optional<std::vector<std::pair<double, form::Pose>>> ground_truth() const { return std::nullopt; }
};

// Opens `path` as `options.format` ("auto" = detect_format). Throws form::Error.
std::unique_ptr<ScanSource> open_source(const std::string& path, const SourceOptions& options);

// Format name of a file or folder from its extension / content. Throws form::Error listing the
// supported formats when nothing matches.
std::string detect_format(const std::string& path);

// Organize options from source options (rate 0 -> `default_rate`).
OrganizeOptions organize_options(const SourceOptions& options, double default_rate = 10.0);

// normalize_times + organize, as a Frame stamped at the sweep start. Readers (including the bag
// readers) use it to turn each decoded sweep into a Frame. Throws EmptyScan when the sweep has
// no usable point, form::Error on inconsistent data.
Frame make_frame(RawCloud cloud, const OrganizeOptions& options, int index);

// Scanlines organize() recovers from `cloud` with `options`; -1 when the cloud carries its rows
// (ring field, organized layout or beam table), 0 when it has no usable point. Sources use the
// most over a few sweeps as the row count: one sweep's top beam may have seen only sky.
int recovered_scanlines(RawCloud cloud, const OrganizeOptions& options);

// The row count for the most scanlines `found` in those sweeps: the next beam count rotating
// sensors are built with (16, 32, 40, 64, 80, 128) when it is at most a third more, else
// `found`. A beam that returned nothing in every sampled sweep (the top beams under open sky
// at the start of a recording) still needs its row when it returns later: with one row too
// few, that sweep's scanlines would be split by elevation into too few rows, two beams in one.
int likely_beam_count(int found);

}  // namespace form::io
