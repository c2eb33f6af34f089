// Velodyne captures synthesised here, for the models and modes without a real fixture
// (VLP-32C, HDL-64E, dual return) and for the capture plumbing (Linux cooked link, IPv4
// fragments).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "form_io/pcap_file.hpp"
#include "form_io/scan_source.hpp"
#include "form_io/velodyne_model.hpp"
#include "io_test_utils.hpp"

namespace {

struct Capture {
  std::vector<std::uint8_t> bytes;
  explicit Capture(std::uint32_t link) {
    const std::uint32_t header[] = {0xa1b2c3d4u, 0x00040002u, 0, 0, 65535, link};
    bytes.resize(24);
    std::memcpy(bytes.data(), header, 24);
  }
  void record(double time, const std::vector<std::uint8_t>& frame) {
    const std::uint32_t h[] = {static_cast<std::uint32_t>(time), static_cast<std::uint32_t>(std::fmod(time, 1.0) * 1e6),
                               static_cast<std::uint32_t>(frame.size()), static_cast<std::uint32_t>(frame.size())};
    const auto* p = reinterpret_cast<const std::uint8_t*>(h);
    bytes.insert(bytes.end(), p, p + 16);
    bytes.insert(bytes.end(), frame.begin(), frame.end());
  }
};

void be16(std::vector<std::uint8_t>& v, size_t at, std::uint16_t x) {
  v[at] = static_cast<std::uint8_t>(x >> 8);
  v[at + 1] = static_cast<std::uint8_t>(x & 0xff);
}

// IPv4 + UDP around `payload`, split into fragments of at most `mtu` IP payload bytes.
std::vector<std::vector<std::uint8_t>> ip_udp(const std::vector<std::uint8_t>& payload, std::uint16_t port, size_t mtu,
                                              std::uint16_t id) {
  std::vector<std::uint8_t> udp(8 + payload.size());
  be16(udp, 0, 2368);
  be16(udp, 2, port);
  be16(udp, 4, static_cast<std::uint16_t>(udp.size()));
  std::memcpy(udp.data() + 8, payload.data(), payload.size());
  std::vector<std::vector<std::uint8_t>> out;
  for (size_t off = 0; off < udp.size(); off += mtu) {
    const size_t n = std::min(mtu, udp.size() - off);
    std::vector<std::uint8_t> ip(20 + n, 0);
    ip[0] = 0x45;
    be16(ip, 2, static_cast<std::uint16_t>(20 + n));
    be16(ip, 4, id);
    const bool more = off + n < udp.size();
    be16(ip, 6, static_cast<std::uint16_t>((more ? 0x2000 : 0) | (off / 8)));
    ip[8] = 64;
    ip[9] = 17;
    std::memcpy(ip.data() + 20, udp.data() + off, n);
    out.push_back(ip);
  }
  return out;
}

// One 1206-byte data packet: every return at `range` metres (2 mm units), blocks starting at
// `azimuth` (0.01 deg) and advancing `step` per firing.
std::vector<std::uint8_t> data_packet(int azimuth, int step, std::uint32_t micros, std::uint8_t mode, std::uint8_t model,
                                      bool hdl64, bool dual, double range, double second_range) {
  std::vector<std::uint8_t> p(1206, 0);
  for (int b = 0; b < 12; ++b) {
    const int firing = hdl64 && dual ? b / 4 : (hdl64 || dual) ? b / 2 : b;
    const int az = (azimuth + firing * step) % 36000;
    p[100 * b] = 0xff;
    p[100 * b + 1] = hdl64 && b % 2 == 1 ? 0xdd : 0xee;
    p[100 * b + 2] = static_cast<std::uint8_t>(az & 0xff);
    p[100 * b + 3] = static_cast<std::uint8_t>(az >> 8);
    const double r = dual && b % 2 == 1 ? second_range : range;  // odd blocks: strongest return
    const auto units = static_cast<std::uint16_t>(std::lround(r / 0.002));
    for (int ch = 0; ch < 32; ++ch) {
      p[100 * b + 4 + 3 * ch] = static_cast<std::uint8_t>(units & 0xff);
      p[100 * b + 5 + 3 * ch] = static_cast<std::uint8_t>(units >> 8);
      p[100 * b + 6 + 3 * ch] = 50;
    }
  }
  std::memcpy(p.data() + 1200, &micros, 4);
  p[1204] = mode;
  p[1205] = model;
  return p;
}

struct Spec {
  form::io::VelodyneModel model;
  std::uint8_t byte;
  bool dual;
  int rows;
};

// Writes packets for 10 deg + 2 turns + 100 deg and returns the capture path.
std::string write_capture(const form_test::TempDir& dir, const Spec& spec, const std::string& name, bool sll = false,
                          size_t mtu = 2000) {
  const auto beams = form::io::velodyne_beams(spec.model);
  const bool hdl64 = spec.model == form::io::VelodyneModel::Hdl64e;
  const double block_us = hdl64 ? 48.0 : beams.block_us;
  const int firings = hdl64 ? (spec.dual ? 3 : 6) : (spec.dual ? 6 : 12);
  const int step = 20;  // 0.2 deg per firing
  Capture cap(sll ? 113 : 1);
  int az = 35000;
  std::uint32_t micros = 1000;
  const int packets = 830 * 100 / (firings * step);
  for (int k = 0; k < packets; ++k) {
    const auto payload = data_packet(az, step, micros, spec.dual ? 0x39 : 0x37, spec.byte, hdl64, spec.dual, 10.0, 20.0);
    std::uint16_t id = static_cast<std::uint16_t>(k);
    for (auto& ip : ip_udp(payload, 2368, mtu, id)) {
      std::vector<std::uint8_t> frame(sll ? 16 : 14, 0);
      be16(frame, sll ? 14 : 12, 0x0800);
      frame.insert(frame.end(), ip.begin(), ip.end());
      cap.record(1000.0 + micros * 1e-6, frame);
    }
    az = (az + firings * step) % 36000;
    micros += static_cast<std::uint32_t>(std::lround(firings * block_us));
  }
  const std::string path = dir.path + "/" + name + ".pcap";
  form_test::write_bytes(path, cap.bytes);
  return path;
}

TEST(VelodyneSynthetic, ModelsAndModes) {
  const form_test::TempDir dir("velo_syn");
  const Spec specs[] = {{form::io::VelodyneModel::Vlp32c, 0x28, false, 32},
                        {form::io::VelodyneModel::Hdl64e, 0x00, false, 64},
                        {form::io::VelodyneModel::Vlp16, 0x22, true, 16},
                        {form::io::VelodyneModel::Hdl32e, 0x21, false, 32}};
  for (const Spec& spec : specs) {
    const auto beams = form::io::velodyne_beams(spec.model);
    SCOPED_TRACE(beams.name);
    const std::string path = write_capture(dir, spec, beams.name);
    for (bool last : {false, true}) {
      form::io::SourceOptions options;
      options.last_return = last;
      auto source = form::io::open_source(path, options);
      EXPECT_NE(source->description().find(beams.name), std::string::npos) << source->description();
      int frames = 0;
      while (auto f = source->next()) {
        ++frames;
        EXPECT_EQ(f->scan.rows, spec.rows);
        // 1800 blocks a turn; the VLP-16 fires twice a block: one column per firing
        EXPECT_EQ(f->scan.cols, spec.model == form::io::VelodyneModel::Vlp16 ? 3600 : 1800);
        // Dual mode: the last return is 10 m, the strongest 20 m; single mode is all 10 m.
        const double want = spec.dual && !last ? 20.0 : 10.0;
        int checked = 0;
        for (int i = 0; i < f->scan.size(); ++i) {
          if (!f->scan.valid[static_cast<size_t>(i)]) continue;
          const Eigen::Vector3f& p = f->scan.points[static_cast<size_t>(i)];
          EXPECT_NEAR(p.norm(), want, 0.02);
          ++checked;
        }
        EXPECT_GT(checked, spec.rows * 1700 * (spec.model == form::io::VelodyneModel::Vlp16 ? 2 : 1));
        // Rows are sorted by elevation: the top row points up the most.
        const auto el = [&](int row) {
          for (int c = 0; c < f->scan.cols; ++c) {
            if (f->scan.is_valid(row, c)) {
              const auto& p = f->scan.at(row, c);
              return std::asin(p.z() / p.norm());
            }
          }
          return 0.0f;
        };
        for (int r = 1; r < spec.rows; ++r) EXPECT_GT(el(r - 1), el(r) - 1e-3f) << "row " << r;
      }
      EXPECT_EQ(frames, 2);  // the 10 and 100 degree stubs at the ends are skipped
    }
  }
}

TEST(VelodyneSynthetic, CookedLinkAndFragments) {
  const form_test::TempDir dir("velo_frag");
  const Spec spec{form::io::VelodyneModel::Vlp16, 0x22, false, 16};
  const std::string plain = write_capture(dir, spec, "plain");
  const std::string cooked = write_capture(dir, spec, "cooked", true, 512);  // 3 fragments a packet
  auto count = [](const std::string& path) {
    form::io::PcapFile file(path);
    form::io::UdpPacket p;
    size_t n = 0;
    while (file.next(p)) {
      EXPECT_EQ(p.payload.size(), 1206u);
      EXPECT_EQ(p.dst_port, 2368);
      ++n;
    }
    return n;
  };
  EXPECT_EQ(count(plain), 345u);
  EXPECT_EQ(count(cooked), 345u);
  auto a = form::io::open_source(plain, {});
  auto b = form::io::open_source(cooked, {});
  const auto fa = a->next(), fb = b->next();
  ASSERT_TRUE(fa && fb);
  EXPECT_EQ(fa->scan.points, fb->scan.points);
}

}  // namespace
