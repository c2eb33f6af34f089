#include "datasets.hpp"

#include <fmt/core.h>
#include <tbb/parallel_for.h>

#include <filesystem>
#include <sstream>
#include <type_traits>

#include "form/error.hpp"
#include "form_io/scan_source.hpp"
#include "form_sim/simulator.hpp"

#ifndef FORM_SHARED_DIR
#define FORM_SHARED_DIR "/work/shared"
#endif

namespace form::bench {
namespace {

DatasetSpec sim(const std::string& name, const std::string& scene, const std::string& sensor,
                const std::string& motion, int cols) {
  DatasetSpec s;
  s.name = name;
  s.scene = scene;
  s.sensor = sensor;
  s.motion = motion;
  s.cols = cols;
  return s;
}

sim::SimOptions sim_options(const DatasetSpec& spec) {
  sim::SimOptions o;
  o.scene = spec.scene;
  o.sensor = spec.sensor;
  o.motion = spec.motion;
  o.duration = spec.duration_s;
  o.cols = spec.cols;
  o.seed = spec.seed;
  o.distortion = spec.distortion;
  o.moving_objects = spec.moving_objects;
  o.outlier_rate = spec.outlier_rate;
  o.clockwise = spec.clockwise;
  o.start_azimuth_deg = spec.start_azimuth_deg;
  o.rate_hz = spec.rate_hz;
  return o;
}

class SimFeed : public Feed {
 public:
  SimFeed(const DatasetSpec& spec, int max_scans) : sim_(sim_options(spec)) {
    n_ = sim_.num_scans();
    if (max_scans > 0 && max_scans < n_) n_ = max_scans;
    const sim::SensorModel& m = sim_.sensor();
    description_ = fmt::format("simulated {}/{}/{}, {}x{}, {} scans, seed {}{}", spec.scene, m.name, spec.motion,
                               m.rows, m.cols, n_, spec.seed, spec.distortion ? "" : ", no distortion");
    if (spec.moving_objects > 0) description_ += fmt::format(", {} moving objects", spec.moving_objects);
    if (spec.outlier_rate >= 0.0) description_ += fmt::format(", outlier rate {}", spec.outlier_rate);
    if (spec.clockwise || spec.start_azimuth_deg != 0.0)
      description_ += fmt::format(", {} from {} deg", spec.clockwise ? "clockwise" : "counter-clockwise",
                                  spec.start_azimuth_deg);
    if (spec.rate_hz != 10.0) description_ += fmt::format(", {} Hz", spec.rate_hz);
  }
  std::optional<BenchScan> next() override {
    if (next_ >= n_) return std::nullopt;
    return at(next_++);
  }
  std::optional<size_t> size() const override { return static_cast<size_t>(n_); }
  io::Trajectory ground_truth() const override {
    io::Trajectory gt;
    for (int i = 0; i < n_; ++i) {
      const double t = i / sim_.options().rate_hz;
      gt.push_back({t, sim_.pose_at(t)});
    }
    return gt;
  }
  std::string description() const override { return description_; }
  BenchScan at(int i) const {
    sim::SimScan s = sim_.scan(i);
    return {std::move(s.scan), s.stamp};
  }
  int count() const { return n_; }

 private:
  sim::Simulator sim_;
  int n_ = 0;
  int next_ = 0;
  std::string description_;
};

class SourceFeed : public Feed {
 public:
  SourceFeed(std::unique_ptr<io::ScanSource> source, int max_scans)
      : source_(std::move(source)), max_(max_scans) {}
  std::optional<BenchScan> next() override {
    if (max_ > 0 && read_ >= max_) return std::nullopt;
    std::optional<io::Frame> f = source_->next();
    if (!f) return std::nullopt;
    ++read_;
    return BenchScan{std::move(f->scan), f->stamp};
  }
  std::optional<size_t> size() const override {
    std::optional<size_t> n = source_->size_hint();
    if (n && max_ > 0 && static_cast<size_t>(max_) < *n) n = static_cast<size_t>(max_);
    return n;
  }
  io::Trajectory ground_truth() const override { return {}; }
  std::string description() const override {
    return max_ > 0 ? source_->description() + ", first " + std::to_string(max_) : source_->description();
  }

 private:
  std::unique_ptr<io::ScanSource> source_;
  int max_;
  int read_ = 0;
};

}  // namespace

std::vector<DatasetSpec> known_datasets() {
  DatasetSpec kitti;
  kitti.name = "kitti";
  kitti.simulated = false;
  kitti.path = std::string(FORM_SHARED_DIR) + "/data/kitti_raw_hdl64_154seq_first100/pcd";
  kitti.cols = 0;  // inferred: one column per firing (64 x 2000)
  kitti.description = "KITTI raw HDL-64E sample";
  std::vector<DatasetSpec> out = {kitti,
                                  sim("sim-vlp16", "urban", "vlp16", "car", 0),
                                  sim("sim-pandarxt32", "urban", "pandarxt32", "car", 0),
                                  sim("sim-hdl64", "urban", "hdl64", "car", 1024),
                                  sim("sim-hdl64-2048", "urban", "hdl64", "car", 2048),
                                  sim("sim-os0-128", "campus", "os0-128", "handheld", 0)};
  return out;
}

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(item);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

template <class T>
T number_option(const std::string& dataset, const std::string& option, const std::string& text) {
  size_t used = 0;
  T v{};
  try {
    if constexpr (std::is_floating_point_v<T>) {
      v = static_cast<T>(std::stod(text, &used));
    } else {
      if (!text.empty() && text[0] == '-') throw std::invalid_argument("negative");
      v = static_cast<T>(std::stoull(text, &used));
    }
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw form::Error("dataset '" + dataset + "': option '" + option + "' needs a number, got '" + text + "'");
  return v;
}

// Applies one ":OPTION" of a simulated spec.
void apply_option(DatasetSpec& d, const std::string& dataset, const std::string& option) {
  const size_t eq = option.find('=');
  const std::string key = option.substr(0, eq);
  const std::string value = eq == std::string::npos ? "" : option.substr(eq + 1);
  if (eq == std::string::npos && option.size() > 1 && option.back() == 's') {
    d.duration_s = number_option<double>(dataset, option, option.substr(0, option.size() - 1));
  } else if (option == "nodistortion") {
    d.distortion = false;
  } else if (option == "cw") {
    d.clockwise = true;
  } else if (key == "start" && eq != std::string::npos) {
    d.start_azimuth_deg = number_option<double>(dataset, option, value);
  } else if (key == "objects" && eq != std::string::npos) {
    d.moving_objects = number_option<int>(dataset, option, value);
  } else if (key == "outliers" && eq != std::string::npos) {
    d.outlier_rate = number_option<double>(dataset, option, value);
  } else if (key == "seed" && eq != std::string::npos) {
    d.seed = number_option<std::uint64_t>(dataset, option, value);
  } else if (key == "cols" && eq != std::string::npos) {
    d.cols = number_option<int>(dataset, option, value);
  } else if (key == "hz" && eq != std::string::npos) {
    d.rate_hz = number_option<double>(dataset, option, value);
    if (!(d.rate_hz > 0.0 && d.rate_hz <= 100.0))
      throw form::Error("dataset '" + dataset + "': hz must be in (0, 100], got '" + value + "'");
  } else {
    throw form::Error("dataset '" + dataset + "': unknown option '" + option +
                      "' (options: <seconds>s, nodistortion, cw, start=DEG, objects=N, outliers=P, seed=N, cols=N, hz=N)");
  }
}

}  // namespace

DatasetSpec parse_dataset(const std::string& name) {
  const bool spec = name.rfind("sim:", 0) == 0;
  std::vector<std::string> parts = split(spec ? name.substr(4) : name, ':');
  if (parts.empty() || parts[0].empty()) throw form::Error("dataset '" + name + "': no scene/sensor/motion");
  DatasetSpec d;
  if (spec) {
    const std::vector<std::string> ssm = split(parts[0], '/');
    if (ssm.size() != 3 || ssm[0].empty() || ssm[1].empty() || ssm[2].empty())
      throw form::Error("dataset '" + name + "': expected sim:SCENE/SENSOR/MOTION[:option...], e.g. sim:urban/vlp16/car:10s");
    d = sim(name, ssm[0], ssm[1], ssm[2], 0);
    const auto check = [&](const std::string& what, const std::string& v, const std::vector<std::string>& valid) {
      std::string list;
      for (const std::string& x : valid) {
        if (x == v) return;
        list += (list.empty() ? "" : ", ") + x;
      }
      throw form::Error("dataset '" + name + "': unknown " + what + " '" + v + "' (valid: " + list + ")");
    };
    check("scene", ssm[0], sim::scene_names());
    check("sensor", ssm[1], sim::sensor_names());
    check("motion", ssm[2], sim::motion_names());
  } else {
    bool found = false;
    for (const DatasetSpec& k : known_datasets()) {
      if (k.name == parts[0]) {
        d = k;
        found = true;
      }
    }
    if (!found) {
      std::string valid;
      for (const DatasetSpec& k : known_datasets()) valid += (valid.empty() ? "" : ", ") + k.name;
      throw form::Error("unknown dataset '" + parts[0] + "' (known: " + valid +
                        ", all, or sim:SCENE/SENSOR/MOTION[:option...])");
    }
    for (size_t i = 1; i < parts.size() && !d.simulated; ++i) {
      if (parts[i].rfind("cols=", 0) != 0)
        throw form::Error("dataset '" + name + "': real data take only cols=N (the other options are simulator options)");
    }
    d.name = name;
  }
  for (size_t i = 1; i < parts.size(); ++i) apply_option(d, name, parts[i]);
  return d;
}

std::vector<DatasetSpec> parse_datasets(const std::string& list) {
  if (list == "all") return known_datasets();
  std::vector<DatasetSpec> out;
  for (const std::string& name : split(list, ',')) {
    if (!name.empty()) out.push_back(parse_dataset(name));
  }
  if (out.empty()) throw form::Error("no dataset given");
  return out;
}

DatasetSpec long_dataset(int scans) {
  DatasetSpec s = sim("sim-long-vlp16", "urban", "vlp16", "car", 0);
  s.duration_s = scans / 10.0;
  return s;
}

std::unique_ptr<Feed> open_feed(const DatasetSpec& spec, int max_scans, std::string* why) {
  if (spec.simulated) return std::make_unique<SimFeed>(spec, max_scans);
  if (!std::filesystem::exists(spec.path)) {
    if (why != nullptr) *why = spec.path + " is absent";
    return nullptr;
  }
  io::SourceOptions options;
  options.cols = spec.cols;
  return std::make_unique<SourceFeed>(io::open_source(spec.path, options), max_scans);
}

double scan_bytes(const form::Scan& scan) {
  return static_cast<double>(scan.points.capacity() * sizeof(Eigen::Vector3f) + scan.times.capacity() * sizeof(float) +
                             scan.valid.capacity());
}

LoadedDataset load_all(const DatasetSpec& spec, Feed& feed) {
  LoadedDataset out;
  out.description = feed.description();
  out.ground_truth = feed.ground_truth();
  if (auto* s = dynamic_cast<SimFeed*>(&feed); s != nullptr) {
    out.scans.resize(static_cast<size_t>(s->count()));
    tbb::parallel_for(0, s->count(), [&](int i) { out.scans[static_cast<size_t>(i)] = s->at(i); });
  } else {
    while (std::optional<BenchScan> b = feed.next()) out.scans.push_back(std::move(*b));
  }
  if (out.scans.empty()) throw form::Error(spec.name + ": no scans");
  for (const BenchScan& b : out.scans) out.input_mib += scan_bytes(b.scan) / (1024.0 * 1024.0);
  return out;
}

}  // namespace form::bench
