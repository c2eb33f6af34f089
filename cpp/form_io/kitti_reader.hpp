#pragma once
// KITTI velodyne scans: NNNNNN.bin files of float32 (x, y, z, intensity) records, valid points
// only, stored scanline after scanline from the top laser (scanlines are recovered by
// organize() from the azimuth wraps). Optional times.txt (one sweep-start stamp per scan),
// poses.txt (KITTI 3x4 row-major poses, one per scan) and form_sim.txt (the sensor grid that
// `form simulate` writes: its beam table gives every point its row, even in a scanline that saw
// only sky).
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "form/lie.hpp"
#include "form_io/raw_cloud.hpp"

namespace form::io {

// One .bin file. Throws form::Error naming the file (unreadable, size not a multiple of 16 bytes).
RawCloud read_kitti_bin(const std::string& path);

// A KITTI poses file: 12 numbers a line. Throws form::Error naming the file and line.
std::vector<form::Pose> read_kitti_poses(const std::string& path);

// Where a KITTI scan folder keeps its parts: `path` may be the sequence folder (with velodyne/)
// or the velodyne/ folder itself; times.txt and poses.txt are looked up beside the .bin files
// and one level up. Missing parts are empty strings.
struct KittiLayout {
  std::string scans;  // folder with the .bin files
  std::string times;
  std::string poses;
  std::string sensor;  // form_sim.txt
};
KittiLayout find_kitti_layout(const std::string& path);

// The sensor grid of a form_sim.txt: `rows: N`, `cols: N`, `elevation_deg: [e0, e1, ...]`
// (row 0 first) and `distortion: true|false` lines; other keys are ignored. Throws form::Error
// naming the file and line when these are malformed or disagree (elevation count != rows).
struct SensorGrid {
  int rows = 0;
  int cols = 0;
  std::vector<double> elevation_rad;  // per row
  // false: every point was taken from the pose at the sweep start (`form simulate
  // --no-distortion`), so every point's time is 0; times from the azimuth would make the
  // pipeline distort the sweep it deskews.
  bool distortion = true;
};
SensorGrid read_sensor_grid(const std::string& path);

// Reads one .bin file and attaches the layout's sensor grid (rows, cols, beam_elevation) when
// it has one; plain read_kitti_bin otherwise.
std::function<RawCloud(const std::string&)> kitti_bin_reader(const KittiLayout& layout);

}  // namespace form::io
