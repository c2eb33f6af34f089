#pragma once
// Velodyne sensor models: nominal beam tables (manual values, no calibration file) and firing
// timing, for decoding 1206-byte data packets (12 blocks of: 0xFFEE/0xFFDD flag, azimuth in
// 0.01 degree, 32 x (uint16 distance in 2 mm, uint8 intensity); then a uint32 microsecond
// timestamp and the return-mode and model factory bytes).
#include <cstdint>
#include <string>
#include <vector>

namespace form::io {

enum class VelodyneModel { Vlp16, PuckHiRes, Vlp32c, Hdl32e, Hdl64e };

struct VelodyneBeams {
  VelodyneModel model = VelodyneModel::Vlp16;
  std::string name;
  int lasers = 16;
  std::vector<double> elevation_deg;       // by laser id
  std::vector<double> azimuth_offset_deg;  // by laser id (VLP-32C staggers its beams)
  std::vector<double> z_offset_m;          // by laser id (VLP-16 vertical correction)
  std::vector<int> row;                    // laser id -> row, row 0 = highest beam
  int firings_per_block = 1;               // VLP-16 fires twice per block
  double block_us = 55.296;                // time between two consecutive firing blocks [us]
};

VelodyneBeams velodyne_beams(VelodyneModel model);

// Laser id of channel `channel` (0..31) of a block with flag `upper` (0xFFEE) or lower (0xFFDD).
int velodyne_laser(const VelodyneBeams& beams, int channel, bool upper);
// Time of channel `channel` after its block starts [us], and the start of its firing group.
double velodyne_channel_time_us(const VelodyneBeams& beams, int channel);
double velodyne_firing_time_us(const VelodyneBeams& beams, int channel);

// Factory byte 1204: return mode.
enum class VelodyneReturn { Strongest, Last, Dual, Unknown };
VelodyneReturn velodyne_return_mode(std::uint8_t byte);

// Chooses the model from the factory byte (1205) and the smallest spacing between packet
// timestamps [us] (firmware on some VLP-16s reports the HDL-32E byte, the timing tells them
// apart). `lower_blocks` = a 0xFFDD block was seen (HDL-64E). Throws form::Error (prefixed by
// `what`) when neither identifies a supported model.
VelodyneModel detect_velodyne_model(std::uint8_t factory_byte, double packet_spacing_us, bool dual,
                                    bool lower_blocks, const std::string& what);

}  // namespace form::io
