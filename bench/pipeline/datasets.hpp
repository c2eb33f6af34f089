#pragma once
// The pipeline benchmark's datasets: the real KITTI sample and simulated sequences of
// 16 to 128-beam sensors (with exact ground truth). A dataset is a sequential feed of
// scans; load_all() drains it into memory so that timing excludes I/O and simulation.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "form/scan.hpp"
#include "form_io/trajectory_io.hpp"

namespace form::bench {

struct BenchScan {
  form::Scan scan;
  double stamp = 0.0;
};

struct DatasetSpec {
  std::string name;         // e.g. "sim-vlp16"
  std::string description;  // one line, for the table
  // Simulated datasets: simulator options. Real ones: the path and grid width.
  bool simulated = true;
  std::string scene, sensor, motion;
  double duration_s = 10.0;
  int cols = 0;  // 0 = the sensor's default
  std::uint64_t seed = 1;
  bool distortion = true;     // each column fired at its own time
  int moving_objects = 0;     // moving clutter
  double outlier_rate = -1.0; // < 0 = the sensor's default
  bool clockwise = false;     // head rotation seen from above
  double start_azimuth_deg = 0.0;
  double rate_hz = 10.0;       // sweeps per second
  std::string path;
};

// Every dataset name the benchmark knows, in the default order.
std::vector<DatasetSpec> known_datasets();
// "kitti,sim-vlp16" -> specs; "all" = every known dataset. Besides the known names, a
// simulated spec "sim:SCENE/SENSOR/MOTION[:OPTION]..." (10 s by default) and a known simulated
// name with options ("sim-hdl64:nodistortion"). Options: "15s" (duration), "nodistortion",
// "cw" (clockwise head), "start=DEG" (first column's azimuth), "objects=N", "outliers=P",
// "seed=N", "cols=N", "hz=N" (sweeps per second; 5 Hz doubles each sweep's motion); a real
// dataset takes only "cols=N" ("kitti:cols=2048"). Throws form::Error on an unknown name or
// option.
std::vector<DatasetSpec> parse_datasets(const std::string& list);
// One entry of that list.
DatasetSpec parse_dataset(const std::string& name);
// The opt-in long sequence (cost over sequence length): `scans` scans of a simulated VLP-16 car drive.
DatasetSpec long_dataset(int scans);

// A sequential feed over a dataset. Simulated feeds generate scans on demand.
class Feed {
 public:
  virtual ~Feed() = default;
  virtual std::optional<BenchScan> next() = 0;
  virtual std::optional<size_t> size() const = 0;
  // Ground truth at each scan's stamp (empty for the KITTI sample, which has none).
  virtual io::Trajectory ground_truth() const = 0;
  virtual std::string description() const = 0;
};

// nullptr (with `why` set) when the data is absent, e.g. the KITTI folder on another machine.
// `max_scans` > 0 caps the number of scans.
std::unique_ptr<Feed> open_feed(const DatasetSpec& spec, int max_scans, std::string* why);

struct LoadedDataset {
  std::vector<BenchScan> scans;
  io::Trajectory ground_truth;
  std::string description;
  double input_mib = 0.0;  // memory held by the scans
};

// Reads every scan of the feed into memory (simulated scans are generated in parallel).
LoadedDataset load_all(const DatasetSpec& spec, Feed& feed);

double scan_bytes(const form::Scan& scan);

}  // namespace form::bench
