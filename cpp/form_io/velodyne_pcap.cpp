// Velodyne pcap decoding: data packets -> rotations -> Frames (see velodyne_pcap.hpp).
#include "form_io/velodyne_pcap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "form/error.hpp"
#include "form_io/azimuth.hpp"
#include "form_io/column_binning.hpp"
#include "form_io/pcap_file.hpp"
#include "form_io/velodyne_model.hpp"

namespace form::io {
namespace {

constexpr size_t kPacketSize = 1206;

std::uint16_t le16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

bool is_data_packet(const UdpPacket& p) {
  if (p.payload.size() != kPacketSize && !(p.truncated && p.dst_port == 2368)) return false;
  return p.dst_port == 2368 || (p.payload.size() > 1 && p.payload[0] == 0xff && (p.payload[1] == 0xee || p.payload[1] == 0xdd));
}

std::string packet_name(const std::string& path, const UdpPacket& p) { return path + " (packet " + std::to_string(p.number) + ")"; }

void check_packet(const std::string& path, const UdpPacket& p) {
  if (p.truncated || p.payload.size() != kPacketSize) {
    throw form::Error(packet_name(path, p) + ": truncated Velodyne data packet (" + std::to_string(p.payload.size()) + " of 1206 bytes)");
  }
  for (int b = 0; b < 12; ++b) {
    const std::uint8_t* blk = p.payload.data() + 100 * b;
    if (blk[0] != 0xff || (blk[1] != 0xee && blk[1] != 0xdd)) {
      throw form::Error(packet_name(path, p) + ": block " + std::to_string(b) + " has no 0xFFEE/0xFFDD flag: corrupt Velodyne packet");
    }
    if (le16(blk + 2) > 36000) {  // 36000 (= 360.00 deg) does occur
      throw form::Error(packet_name(path, p) + ": block " + std::to_string(b) + " azimuth " + std::to_string(le16(blk + 2)) + " out of range");
    }
  }
}

// Model, return mode and timing from the first data packets.
struct Survey {
  VelodyneModel model = VelodyneModel::Vlp16;
  VelodyneReturn mode = VelodyneReturn::Strongest;
  double packet_spacing_us = 0.0;
};

Survey survey(const std::string& path) {
  PcapFile file(path);
  UdpPacket p;
  Survey s;
  std::uint8_t factory = 0;
  bool lower = false, found = false;
  std::uint32_t last_ts = 0;
  double spacing = std::numeric_limits<double>::infinity();
  int seen = 0;
  while (seen < 64 && file.next(p)) {
    if (!is_data_packet(p)) continue;
    check_packet(path, p);
    const std::uint32_t ts = le32(p.payload.data() + 1200);
    if (found && ts > last_ts) spacing = std::min(spacing, static_cast<double>(ts - last_ts));
    for (int b = 0; b < 12; ++b) lower = lower || p.payload[100 * b + 1] == 0xdd;
    s.mode = velodyne_return_mode(p.payload[1204]);
    factory = p.payload[1205];
    last_ts = ts;
    found = true;
    ++seen;
  }
  if (!found) throw form::Error(path + ": no Velodyne data packets (1206-byte UDP on port 2368)");
  s.packet_spacing_us = std::isfinite(spacing) ? spacing : 0.0;
  s.model = detect_velodyne_model(factory, s.packet_spacing_us, s.mode == VelodyneReturn::Dual, lower, path);
  return s;
}

class VelodynePcapSource : public ScanSource {
 public:
  VelodynePcapSource(const std::string& path, const SourceOptions& options)
      : path_(path), options_(options), file_(path) {
    const Survey s = survey(path);
    mode_ = s.mode;
    beams_ = velodyne_beams(s.model);
    if (s.model == VelodyneModel::Hdl64e && s.packet_spacing_us > 0) beams_.block_us = s.packet_spacing_us / 6.0;
    cols_ = options.cols;
  }

  std::optional<Frame> next() override {
    while (true) {
      if (done_ && pending_.empty()) return std::nullopt;
      if (!pending_.empty()) {
        Rotation r = std::move(pending_.front());
        pending_.erase(pending_.begin());
        if (r.covered_deg() < 180.0) continue;  // partial rotation at the start or end
        return emit(std::move(r));
      }
      UdpPacket p;
      if (!file_.next(p)) {
        done_ = true;
        if (!current_.azimuth.empty()) pending_.push_back(std::move(current_));
        current_ = Rotation{};
        continue;
      }
      if (is_data_packet(p)) decode(p);
    }
  }

  std::string description() const override {
    const char* mode = mode_ == VelodyneReturn::Dual ? (options_.last_return ? "dual, last return" : "dual, strongest return")
                       : mode_ == VelodyneReturn::Last ? "last return" : "strongest return";
    return "Velodyne " + beams_.name + " pcap " + path_ + " (" + std::to_string(beams_.lasers) + " lasers, " + mode +
           (cols_ > 0 ? ", " + std::to_string(beams_.lasers) + " x " + std::to_string(cols_) : std::string()) + ")";
  }

 private:
  struct Rotation {
    RawCloud cloud;
    std::vector<double> azimuth;  // firing azimuth per point [deg, 0..360), gives its column
    std::vector<double> time_us;  // device time per point (unwrapped over hours)
    double first_us = 0.0;        // device time of the first firing
    double pcap_base = 0.0;       // capture time minus device time [s]
    double min_az = 360.0, max_az = 0.0;
    double covered_deg() const { return azimuth.empty() ? 0.0 : max_az - min_az; }
  };

  void decode(const UdpPacket& p) {
    check_packet(path_, p);
    const std::uint8_t* data = p.payload.data();
    double ts = static_cast<double>(le32(data + 1200));
    // Device time counts microseconds past the hour: unwrap it.
    if (have_ts_ && ts + hour_offset_ < last_ts_ - 1800e6) hour_offset_ += 3600e6;
    ts += hour_offset_;
    have_ts_ = true;
    last_ts_ = ts;
    const bool dual = mode_ == VelodyneReturn::Dual;
    const bool hdl64 = beams_.model == VelodyneModel::Hdl64e;
    // Blocks of one firing share an azimuth: dual mode pairs them, HDL-64E pairs upper and lower.
    const int group = (dual ? 2 : 1) * (hdl64 ? 2 : 1);
    for (int b = 0; b < 12; ++b) {
      const std::uint8_t* blk = data + 100 * b;
      if (dual && !hdl64) {
        const bool last_block = b % 2 == 0;  // even blocks hold the last return, odd the strongest
        if (last_block != options_.last_return) continue;
      }
      const double az = std::fmod(le16(blk + 2) / 100.0, 360.0);
      // Azimuth advance to the next firing; the last firings reuse the previous advance.
      const int nb = b + group < 12 ? b + group : b - group;
      double delta = (std::fmod(le16(data + 100 * nb + 2) / 100.0, 360.0) - az) * (nb > b ? 1.0 : -1.0);
      if (delta < 0) delta += 360.0;
      if (delta > 5.0) delta = 0.0;  // a gap in the data, not rotation
      const double block_us = ts + (b / group) * beams_.block_us;
      const bool upper = blk[1] == 0xee;
      for (int ch = 0; ch < 32; ++ch) {
        const double fire_us = velodyne_firing_time_us(beams_, ch);
        const double fire_az = std::fmod(az + delta * fire_us / beams_.block_us, 360.0);
        // A new rotation starts where the firing azimuth wraps past 0.
        if (have_az_ && fire_az < last_az_ - 180.0) start_rotation();
        have_az_ = true;
        last_az_ = fire_az;
        const std::uint8_t* m = blk + 4 + 3 * ch;
        const double range = le16(m) * 0.002;
        if (range <= 0.0) continue;  // no return
        const int laser = velodyne_laser(beams_, ch, upper);
        const double t_us = block_us + velodyne_channel_time_us(beams_, ch);
        const double alpha = (az + delta * velodyne_channel_time_us(beams_, ch) / beams_.block_us +
                              beams_.azimuth_offset_deg[static_cast<size_t>(laser)]) * kPi / 180.0;
        const double omega = beams_.elevation_deg[static_cast<size_t>(laser)] * kPi / 180.0;
        // Velodyne azimuth turns clockwise from +x (forward): y = -sin.
        const Eigen::Vector3f xyz(static_cast<float>(range * std::cos(omega) * std::cos(alpha)),
                                  static_cast<float>(-range * std::cos(omega) * std::sin(alpha)),
                                  static_cast<float>(range * std::sin(omega) + beams_.z_offset_m[static_cast<size_t>(laser)]));
        Rotation& r = current_;
        if (r.azimuth.empty()) {
          r.first_us = t_us;
          r.pcap_base = p.time - ts * 1e-6;
          r.cloud.origin = packet_name(path_, p);
        }
        r.cloud.xyz.push_back(xyz);
        r.cloud.ring.push_back(beams_.row[static_cast<size_t>(laser)]);
        r.time_us.push_back(t_us);
        r.azimuth.push_back(fire_az);
        r.min_az = std::min(r.min_az, fire_az);
        r.max_az = std::max(r.max_az, fire_az);
      }
    }
  }

  void start_rotation() {
    if (!current_.azimuth.empty()) pending_.push_back(std::move(current_));
    current_ = Rotation{};
  }

  Frame emit(Rotation r) {
    // Each laser's firings by azimuth (clockwise from +x, from 0 where the rotation starts).
    std::vector<double> az(r.azimuth.size());
    std::vector<std::vector<size_t>> per_laser(static_cast<size_t>(beams_.lasers));
    for (size_t i = 0; i < r.azimuth.size(); ++i) {
      az[i] = r.azimuth[i] * kPi / 180.0;
      per_laser[static_cast<size_t>(r.cloud.ring[i])].push_back(i);
    }
    const Spin spin;  // azimuths already run forward from 0
    if (cols_ <= 0) cols_ = columns_from_azimuth_step(az, per_laser, spin);
    if (cols_ <= 0) cols_ = 1800;  // too few returns to tell: the VLP-16's 10 Hz grid
    std::vector<int> column(r.azimuth.size(), 0);
    bin_columns(az, per_laser, spin, cols_, column);
    RawCloud& c = r.cloud;
    c.rows = beams_.lasers;
    c.cols = cols_;
    c.stamp = r.pcap_base + r.first_us * 1e-6;
    c.column = std::move(column);
    c.time.resize(r.azimuth.size());
    for (size_t i = 0; i < r.azimuth.size(); ++i) {
      c.time[i] = (r.time_us[i] - r.first_us) * 1e-6;
    }
    OrganizeOptions o = organize_options(options_, 10.0);
    o.cols = cols_;
    return make_frame(std::move(c), o, index_++);
  }

  std::string path_;
  SourceOptions options_;
  PcapFile file_;
  VelodyneBeams beams_;
  VelodyneReturn mode_ = VelodyneReturn::Strongest;
  int cols_ = 0;
  Rotation current_;
  std::vector<Rotation> pending_;
  bool done_ = false, have_ts_ = false, have_az_ = false;
  double last_ts_ = 0.0, hour_offset_ = 0.0, last_az_ = 0.0;
  int index_ = 0;
};

}  // namespace

std::unique_ptr<ScanSource> open_velodyne_pcap(const std::string& path, const SourceOptions& options) {
  return std::make_unique<VelodynePcapSource>(path, options);
}

}  // namespace form::io
