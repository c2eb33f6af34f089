#pragma once
// Writes KITTI-odometry-style sequences:
//   DIR/velodyne/NNNNNN.bin  float32 little-endian (x, y, z, intensity) records, valid points
//                            only, scanline after scanline from the top row, each in column order
//   DIR/times.txt            sweep-start stamp of each scan [s], one a line
//   DIR/poses.txt            pose of each scan, 12 numbers a line: row-major 3x4 [R | t]
// Numbers are printed as the shortest decimal that reads back to the same double.
#include <fstream>
#include <string>
#include <vector>

#include "form/lie.hpp"
#include "form/scan.hpp"

namespace form::io {

// One .bin file. `intensity` is empty (all 0) or one value per cell of the scan.
// Throws form::Error naming the file when it cannot be written.
void write_kitti_bin(const std::string& path, const form::Scan& scan, const std::vector<float>& intensity = {});

// "r00 r01 r02 t0 r10 r11 r12 t1 r20 r21 r22 t2"
std::string format_kitti_pose(const form::Pose& pose);

class KittiSequenceWriter {
 public:
  // Creates DIR and DIR/velodyne (existing files there are overwritten scan by scan).
  explicit KittiSequenceWriter(const std::string& dir);
  // Appends scan number count(); the text files are flushed after each line.
  void write(const form::Scan& scan, double stamp, const form::Pose& pose);
  int count() const { return count_; }
  std::string bin_path(int index) const;

 private:
  std::string dir_;
  std::ofstream times_;
  std::ofstream poses_;
  int count_ = 0;
};

}  // namespace form::io
