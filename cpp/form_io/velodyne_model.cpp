#include "form_io/velodyne_model.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "form/error.hpp"

namespace form::io {
namespace {

// Per-laser times inside a block follow the manuals: VLP-16 fires 16 lasers 2.304 us apart,
// twice per block (55.296 us sequences); VLP-32C fires laser pairs 2.304 us apart; HDL-32E fires
// each laser 1.152 us apart; HDL-64E fires an upper and a lower laser at once.
constexpr double kVlp16Elevation[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
constexpr double kVlp16ZOffsetMm[16] = {11.2, -0.7, 9.7, -2.2, 8.1, -3.7, 6.6, -5.1,
                                       5.1, -6.6, 3.7, -8.1, 2.2, -9.7, 0.7, -11.2};
constexpr double kVlp32cElevation[32] = {-25,    -1,     -1.667, -15.639, -11.31, 0,      -0.667, -8.843,
                                         -7.254, 0.333,  -0.333, -6.148,  -5.333, 1.333,  0.667,  -4,
                                         -4.667, 1.667,  1,      -3.667,  -3.333, 3.333,  2.333,  -2.667,
                                         -3,     7,      4.667,  -2.333,  -2,     15,     10.333, -1.333};
constexpr double kVlp32cAzimuth[32] = {1.4, -4.2, 1.4, -1.4, 1.4, -1.4, 4.2, -1.4, 1.4, -4.2, 1.4,
                                       -1.4, 4.2, -1.4, 4.2, -1.4, 1.4, -4.2, 1.4, -4.2, 4.2, -1.4,
                                       1.4, -1.4, 1.4, -1.4, 1.4, -4.2, 4.2, -1.4, 1.4, -1.4};

}  // namespace

VelodyneBeams velodyne_beams(VelodyneModel model) {
  VelodyneBeams b;
  b.model = model;
  switch (model) {
    case VelodyneModel::Vlp16:
    case VelodyneModel::PuckHiRes: {
      const bool hires = model == VelodyneModel::PuckHiRes;
      b.name = hires ? "VLP-16 Hi-Res" : "VLP-16";
      b.lasers = 16;
      for (int i = 0; i < 16; ++i) {
        b.elevation_deg.push_back(hires ? kVlp16Elevation[i] * 2.0 / 3.0 : kVlp16Elevation[i]);
        b.z_offset_m.push_back(hires ? 0.0 : kVlp16ZOffsetMm[i] * 1e-3);
      }
      b.firings_per_block = 2;
      b.block_us = 110.592;
      break;
    }
    case VelodyneModel::Vlp32c:
      b.name = "VLP-32C";
      b.lasers = 32;
      b.elevation_deg.assign(std::begin(kVlp32cElevation), std::end(kVlp32cElevation));
      b.azimuth_offset_deg.assign(std::begin(kVlp32cAzimuth), std::end(kVlp32cAzimuth));
      b.block_us = 55.296;
      break;
    case VelodyneModel::Hdl32e:
      b.name = "HDL-32E";
      b.lasers = 32;
      // Interleaved: even ids from -30.67 deg up, odd ids from -9.33 deg up, 4/3 deg apart.
      for (int i = 0; i < 32; ++i) b.elevation_deg.push_back((i % 2 == 0 ? -30.67 : -9.33) + (i / 2) * (4.0 / 3.0));
      b.block_us = 46.08;
      break;
    case VelodyneModel::Hdl64e:
      b.name = "HDL-64E";
      b.lasers = 64;
      // Nominal: the upper block spans +2 .. -8.33 deg (1/3 deg), the lower -8.83 .. -24.33 deg
      // (1/2 deg). Real units need their calibration file for exact angles.
      for (int i = 0; i < 32; ++i) b.elevation_deg.push_back(2.0 - i / 3.0);
      for (int i = 0; i < 32; ++i) b.elevation_deg.push_back(-8.83 - i * 0.5);
      b.block_us = 48.0;  // replaced by the measured packet spacing / 6
      break;
  }
  if (b.azimuth_offset_deg.empty()) b.azimuth_offset_deg.assign(static_cast<size_t>(b.lasers), 0.0);
  if (b.z_offset_m.empty()) b.z_offset_m.assign(static_cast<size_t>(b.lasers), 0.0);
  std::vector<int> order(static_cast<size_t>(b.lasers));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int c) {
    return b.elevation_deg[static_cast<size_t>(a)] > b.elevation_deg[static_cast<size_t>(c)];
  });
  b.row.assign(static_cast<size_t>(b.lasers), 0);
  for (int r = 0; r < b.lasers; ++r) b.row[static_cast<size_t>(order[static_cast<size_t>(r)])] = r;
  return b;
}

int velodyne_laser(const VelodyneBeams& beams, int channel, bool upper) {
  if (beams.model == VelodyneModel::Vlp16 || beams.model == VelodyneModel::PuckHiRes) return channel % 16;
  if (beams.model == VelodyneModel::Hdl64e) return upper ? channel : channel + 32;
  return channel;
}

double velodyne_channel_time_us(const VelodyneBeams& beams, int channel) {
  switch (beams.model) {
    case VelodyneModel::Vlp16:
    case VelodyneModel::PuckHiRes: return (channel / 16) * 55.296 + (channel % 16) * 2.304;
    case VelodyneModel::Vlp32c: return (channel / 2) * 2.304;
    case VelodyneModel::Hdl32e: return channel * 1.152;
    case VelodyneModel::Hdl64e: return 0.0;
  }
  return 0.0;
}

double velodyne_firing_time_us(const VelodyneBeams& beams, int channel) {
  const bool vlp16 = beams.model == VelodyneModel::Vlp16 || beams.model == VelodyneModel::PuckHiRes;
  return vlp16 ? (channel / 16) * 55.296 : 0.0;
}

VelodyneReturn velodyne_return_mode(std::uint8_t byte) {
  if (byte == 0x37) return VelodyneReturn::Strongest;
  if (byte == 0x38) return VelodyneReturn::Last;
  if (byte == 0x39) return VelodyneReturn::Dual;
  return VelodyneReturn::Unknown;
}

VelodyneModel detect_velodyne_model(std::uint8_t factory_byte, double packet_spacing_us, bool dual,
                                    bool lower_blocks, const std::string& what) {
  if (lower_blocks) return VelodyneModel::Hdl64e;
  struct Candidate {
    VelodyneModel model;
    std::uint8_t byte;
  };
  const Candidate candidates[] = {{VelodyneModel::Vlp16, 0x22}, {VelodyneModel::PuckHiRes, 0x24},
                                  {VelodyneModel::Vlp32c, 0x28}, {VelodyneModel::Hdl32e, 0x21}};
  // A packet spans 12 blocks (6 distinct firings in dual mode).
  auto expected = [&](VelodyneModel m) { return velodyne_beams(m).block_us * (dual ? 6.0 : 12.0); };
  auto matches = [&](VelodyneModel m) {
    return packet_spacing_us > 0 && std::abs(packet_spacing_us - expected(m)) < 0.05 * expected(m);
  };
  for (const Candidate& c : candidates) {
    if (c.byte == factory_byte && (packet_spacing_us <= 0 || matches(c.model))) return c.model;
  }
  for (const Candidate& c : candidates) {  // the byte disagrees with the timing: trust the timing
    if (matches(c.model)) {
      // VLP-16 and its Hi-Res variant share the timing: only the byte separates them.
      if (c.model == VelodyneModel::Vlp16 && factory_byte == 0x24) return VelodyneModel::PuckHiRes;
      return c.model;
    }
  }
  throw form::Error(what + ": unknown Velodyne model (factory byte 0x" +
                    std::string(1, "0123456789abcdef"[factory_byte >> 4]) +
                    std::string(1, "0123456789abcdef"[factory_byte & 15]) + ", packets " +
                    std::to_string(static_cast<int>(packet_spacing_us)) +
                    " us apart); supported: VLP-16, VLP-16 Hi-Res, VLP-32C, HDL-32E, HDL-64E");
}

}  // namespace form::io
