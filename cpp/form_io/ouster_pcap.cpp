// Ouster pcap decoding: lidar packets -> frames -> destaggered organized grids.
#include "form_io/ouster_pcap.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>

#include "form/error.hpp"
#include "form_io/azimuth.hpp"
#include "form_io/file_utils.hpp"
#include "form_io/kitti_reader.hpp"
#include "form_io/ouster_metadata.hpp"
#include "form_io/pcap_file.hpp"

namespace form::io {
namespace {

template <typename T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));  // packets are little endian, as is every host we build for
  return v;
}

class OusterPcapSource : public ScanSource {
 public:
  OusterPcapSource(const std::string& path, const SourceOptions& options, OusterMetadata meta)
      : path_(path), options_(options), meta_(std::move(meta)), file_(path) {
    if (options.rows > 0 && options.rows != meta_.rows) {
      throw form::Error(path + ": rows option " + std::to_string(options.rows) + " differs from the sensor's " + std::to_string(meta_.rows));
    }
    const size_t cells = static_cast<size_t>(meta_.rows) * static_cast<size_t>(meta_.cols);
    xyz_.assign(cells, Eigen::Vector3f::Zero());
    time_.assign(cells, 0.0);
    // Per-beam terms of the Ouster range-to-xyz formula (lidar frame, mm).
    for (int u = 0; u < meta_.rows; ++u) {
      const double phi = meta_.altitude_deg[static_cast<size_t>(u)] * kPi / 180.0;
      beam_cos_.push_back(std::cos(phi));
      beam_sin_.push_back(std::sin(phi));
      beam_az_.push_back(-meta_.azimuth_deg[static_cast<size_t>(u)] * kPi / 180.0);
    }
    rotation_ = meta_.lidar_to_sensor.topLeftCorner<3, 3>();
    translation_ = meta_.lidar_to_sensor.topRightCorner<3, 1>();
    poses_path_ = find_poses(path);
    if (!poses_path_.empty()) poses_ = read_kitti_poses(poses_path_);
    try {
      first_ = read_next();  // fails early on a bad capture; stamps the reference poses
    } catch (const EmptyScan&) {
      first_empty_ = std::current_exception();  // reported by the first next(), which may skip it
    }
  }

  std::optional<Frame> next() override {
    if (first_empty_) {
      std::exception_ptr e = first_empty_;
      first_empty_ = nullptr;
      std::rethrow_exception(e);
    }
    if (first_) {
      std::optional<Frame> f = std::move(first_);
      first_.reset();
      return f;
    }
    return read_next();
  }

  std::optional<std::vector<std::pair<double, form::Pose>>> ground_truth() const override {
    if (poses_.empty()) return std::nullopt;
    // One pose per frame (KITTI 3x4 file beside the capture), stamped at the frames' sweep starts.
    std::vector<std::pair<double, form::Pose>> gt;
    for (size_t i = 0; i < poses_.size(); ++i) gt.emplace_back(first_stamp_ + static_cast<double>(i) / meta_.rate_hz, poses_[i]);
    return gt;
  }

 private:
  static std::string find_poses(const std::string& pcap) {
    namespace fs = std::filesystem;
    const fs::path p(pcap);
    for (const std::string suffix : {"_poses_kitti.txt", "_poses.txt"}) {
      const fs::path candidate = p.parent_path() / (p.stem().string() + suffix);
      if (fs::is_regular_file(candidate)) return candidate.string();
    }
    return "";
  }

  std::optional<Frame> read_next() {
    UdpPacket p;
    while (file_.next(p)) {
      const bool lidar_port = p.dst_port == meta_.lidar_port;
      if (p.payload.size() != meta_.packet_size()) {
        if (lidar_port && !p.payload.empty()) {
          throw form::Error(path_ + " (packet " + std::to_string(p.number) + "): lidar packet of " +
                            std::to_string(p.payload.size()) + " bytes, but profile " + meta_.profile_name + " with " +
                            std::to_string(meta_.rows) + " beams needs " + std::to_string(meta_.packet_size()) +
                            " (wrong metadata " + meta_.path + "?)");
        }
        continue;
      }
      if (p.truncated) throw form::Error(path_ + " (packet " + std::to_string(p.number) + "): truncated lidar packet");
      std::optional<Frame> done;
      const int frame_id = packet_frame_id(p);
      std::exception_ptr empty;  // an empty frame is reported once this packet starts the next one
      if (have_frame_ && frame_id != frame_id_) {
        try {
          done = finish();
        } catch (const EmptyScan&) {
          empty = std::current_exception();
        }
      }
      if (!have_frame_) begin(frame_id, p);
      decode(p);
      if (empty) std::rethrow_exception(empty);
      if (done) return done;
    }
    if (have_frame_) {
      std::optional<Frame> last = finish();
      if (last) return last;
    }
    return std::nullopt;
  }

  std::string description() const override {
    return "Ouster " + (meta_.prod_line.empty() ? std::string("lidar") : meta_.prod_line) + " pcap " + path_ + " (" +
           meta_.profile_name + ", " + std::to_string(meta_.rows) + " x " + std::to_string(meta_.cols) + ", " +
           meta_.lidar_mode + ", metadata " + meta_.path +
           (poses_.empty() ? std::string() : ", " + std::to_string(poses_.size()) + " reference poses") + ")";
  }

  size_t column_bytes() const {
    const size_t px = meta_.profile == OusterProfile::Legacy ? 12
                      : meta_.profile == OusterProfile::Single ? 12
                      : meta_.profile == OusterProfile::Dual ? 16 : 4;
    return (meta_.profile == OusterProfile::Legacy ? 20 : 12) + static_cast<size_t>(meta_.rows) * px;
  }
  size_t header_bytes() const { return meta_.profile == OusterProfile::Legacy ? 0 : 32; }

  int packet_frame_id(const UdpPacket& p) const {
    // Legacy packets repeat the frame id in each column header; newer ones keep it in the packet header.
    return meta_.profile == OusterProfile::Legacy ? load<std::uint16_t>(p.payload.data() + 10)
                                                  : load<std::uint16_t>(p.payload.data() + 2);
  }

  void begin(int frame_id, const UdpPacket& p) {
    have_frame_ = true;
    frame_id_ = frame_id;
    columns_ = 0;
    first_ts_ = std::numeric_limits<std::uint64_t>::max();
    first_packet_time_ = p.time;
    first_packet_ts_ = load<std::uint64_t>(p.payload.data() + header_bytes());
    std::fill(xyz_.begin(), xyz_.end(), Eigen::Vector3f::Zero());
    std::fill(time_.begin(), time_.end(), 0.0);
    column_ts_.assign(static_cast<size_t>(meta_.cols), 0);
    column_seen_.assign(static_cast<size_t>(meta_.cols), 0);
    origin_ = path_ + " (frame_id " + std::to_string(frame_id) + ")";
  }

  void decode(const UdpPacket& p) {
    const std::uint8_t* base = p.payload.data() + header_bytes();
    const size_t stride = column_bytes();
    const int W = meta_.cols;
    const double n = meta_.beam_origin_mm;
    for (int c = 0; c < meta_.columns_per_packet; ++c) {
      const std::uint8_t* col = base + static_cast<size_t>(c) * stride;
      const std::uint64_t ts = load<std::uint64_t>(col);
      const int m = load<std::uint16_t>(col + 8);
      const bool legacy = meta_.profile == OusterProfile::Legacy;
      const bool valid = legacy ? load<std::uint32_t>(col + stride - 4) == 0xffffffffu : (load<std::uint16_t>(col + 10) & 1) != 0;
      if (!valid) continue;
      if (m >= W) {
        throw form::Error(path_ + " (packet " + std::to_string(p.number) + "): measurement id " + std::to_string(m) +
                          " beyond " + std::to_string(W) + " columns");
      }
      if (column_seen_[static_cast<size_t>(m)]) continue;
      column_seen_[static_cast<size_t>(m)] = 1;
      column_ts_[static_cast<size_t>(m)] = ts;
      ++columns_;
      if (ts > 0) first_ts_ = std::min(first_ts_, ts);
      const std::uint8_t* px = col + (legacy ? 16 : 12);
      const double encoder = kTwoPi * (1.0 - static_cast<double>(m) / W);
      for (int u = 0; u < meta_.rows; ++u) {
        const double r = range_mm(px, u);
        if (r <= 0.0) continue;
        const double a = encoder + beam_az_[static_cast<size_t>(u)];
        const Eigen::Vector3d lidar((r - n) * std::cos(a) * beam_cos_[static_cast<size_t>(u)] + n * std::cos(encoder),
                                    (r - n) * std::sin(a) * beam_cos_[static_cast<size_t>(u)] + n * std::sin(encoder),
                                    (r - n) * beam_sin_[static_cast<size_t>(u)]);
        const Eigen::Vector3d sensor = (rotation_ * lidar + translation_) * 1e-3;
        // Destagger: shift each beam so one column holds one azimuth.
        const int v = ((m + meta_.pixel_shift[static_cast<size_t>(u)]) % W + W) % W;
        const size_t cell = static_cast<size_t>(u) * static_cast<size_t>(W) + static_cast<size_t>(v);
        xyz_[cell] = sensor.cast<float>();
        time_[cell] = static_cast<double>(m);  // resolved to seconds in finish()
      }
    }
  }

  double range_mm(const std::uint8_t* px, int u) const {
    switch (meta_.profile) {
      case OusterProfile::Legacy: return load<std::uint32_t>(px + 12 * u) & 0xfffffu;
      case OusterProfile::Single: return load<std::uint32_t>(px + 12 * u) & 0x7ffffu;
      case OusterProfile::Dual: {
        const double first = load<std::uint32_t>(px + 16 * u) & 0x7ffffu;    // strongest return
        const double second = load<std::uint32_t>(px + 16 * u + 4) & 0x7ffffu;
        return options_.last_return ? std::max(first, second) : first;  // "last" = the farther echo
      }
      case OusterProfile::LowBandwidth: return (load<std::uint16_t>(px + 4 * u) & 0x7fffu) * 8.0;  // 8 mm units
    }
    return 0.0;
  }

  std::optional<Frame> finish() {
    have_frame_ = false;
    // Partial frames (capture started or stopped mid-rotation) are skipped.
    if (columns_ * 2 < meta_.cols) return std::nullopt;
    const bool stamped = first_ts_ != std::numeric_limits<std::uint64_t>::max();
    const double period = 1.0 / meta_.rate_hz;
    RawCloud cloud;
    cloud.rows = meta_.rows;
    cloud.cols = meta_.cols;
    cloud.origin = origin_;
    cloud.xyz = xyz_;
    cloud.time.resize(time_.size());
    for (size_t i = 0; i < time_.size(); ++i) {
      const size_t m = static_cast<size_t>(time_[i]);
      cloud.time[i] = stamped && column_ts_[m] >= first_ts_ ? static_cast<double>(column_ts_[m] - first_ts_) * 1e-9
                                                             : static_cast<double>(m) / meta_.cols * period;
    }
    cloud.stamp = first_packet_time_ - (stamped && first_packet_ts_ >= first_ts_ ? (first_packet_ts_ - first_ts_) * 1e-9 : 0.0);
    OrganizeOptions o = organize_options(options_, meta_.rate_hz);
    o.rows = meta_.rows;
    o.cols = meta_.cols;
    Frame frame = make_frame(std::move(cloud), o, index_++);
    if (frame.index == 0) first_stamp_ = frame.stamp;
    return frame;
  }

  std::string path_;
  SourceOptions options_;
  OusterMetadata meta_;
  PcapFile file_;
  std::vector<double> beam_cos_, beam_sin_, beam_az_;
  Eigen::Matrix3d rotation_;
  Eigen::Vector3d translation_;
  std::vector<Eigen::Vector3f> xyz_;
  std::vector<double> time_;
  std::vector<std::uint64_t> column_ts_;
  std::vector<std::uint8_t> column_seen_;
  bool have_frame_ = false;
  int frame_id_ = 0, columns_ = 0, index_ = 0;
  std::uint64_t first_ts_ = 0, first_packet_ts_ = 0;
  double first_packet_time_ = 0.0;
  std::string origin_;
  std::string poses_path_;
  std::vector<form::Pose> poses_;
  std::optional<Frame> first_;
  double first_stamp_ = 0.0;
  std::exception_ptr first_empty_;
};

}  // namespace

std::string find_ouster_metadata(const std::string& pcap_path) {
  namespace fs = std::filesystem;
  const fs::path pcap(pcap_path);
  const std::string stem = pcap.stem().string();
  fs::path folder = pcap.parent_path();
  if (folder.empty()) folder = ".";
  std::string best;
  size_t best_len = 0;
  for (const std::string& json : list_files(folder.string(), ".json")) {
    const std::string name = fs::path(json).stem().string();
    size_t k = 0;
    while (k < name.size() && k < stem.size() && name[k] == stem[k]) ++k;
    if (k > best_len) {
      best_len = k;
      best = json;
    }
  }
  return best_len >= 4 ? best : std::string();
}

std::unique_ptr<ScanSource> open_ouster_pcap(const std::string& path, const SourceOptions& options) {
  const std::string metadata = options.metadata.empty() ? find_ouster_metadata(path) : options.metadata;
  if (metadata.empty()) {
    throw form::Error(path + ": no Ouster metadata .json beside the capture (pass it with --metadata)");
  }
  return std::make_unique<OusterPcapSource>(path, options, read_ouster_metadata(metadata));
}

}  // namespace form::io
