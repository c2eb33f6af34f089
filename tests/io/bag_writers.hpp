#pragma once
// Test-only writers: synthetic PointCloud2 sweeps in each driver's field layout, their
// ROS 1 / CDR serializations, and small ROS 1 bags, ROS 2 sqlite3 bags and MCAP files.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "form/scan.hpp"
#include "form_io/pointcloud2.hpp"
#include "form_io/scan_source.hpp"

namespace form::test {

// A PointCloud2 that owns its data.
struct Cloud {
  std::uint32_t sec = 0, nsec = 0;
  std::string frame_id = "lidar";
  std::uint32_t height = 1, width = 0;
  std::vector<io::Pc2Field> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0, row_step = 0;
  std::vector<std::uint8_t> data;
  bool is_dense = false;

  double stamp() const { return sec + nsec * 1e-9; }
  io::PointCloud2 view() const;  // non-owning decoded form, for to_raw_cloud
};

// What a reader must recover from a cloud (RawCloud fields).
struct Expected {
  std::vector<Eigen::Vector3f> xyz;
  std::vector<int> ring;      // empty for organized / xyz-only clouds
  std::vector<double> time;   // empty when the layout has no time field
  int rows = 0, cols = 0;     // set for organized clouds
  double stamp = 0.0;         // sweep start
  std::vector<int> grid_row;  // per point: row in the organized scan (row 0 = top beam)
  std::vector<int> grid_col;  // per point: column in the organized scan
};

enum class Layout { Ouster, Velodyne, Hesai, Xyz, OusterColumnMajor, VelodyneXyz };

// One sweep of a rows x cols sensor in `layout`, header stamp sec.nsec (for Velodyne the
// header is the sweep end, as that driver stamps it). Fills `expected`.
//  Ouster: organized (height = rows), 48-byte points, t u32 ns @20, ring u16 @26; every
//          cell present, no-return cells all zero.
//  Velodyne: unorganized, column-major in the VLP-16 firing order 0,8,1,9,..., 22-byte
//          points, ring u16 @16 (0 = lowest beam), time f32 @18 relative to the sweep end;
//          dropped returns are omitted.
//  Hesai: unorganized column-major, 48-byte points, timestamp f64 absolute @24, ring u16 @32.
//  Xyz: unorganized row-major, x, y, z only (16-byte points).
//  OusterColumnMajor: Ouster fields in one row (height 1), column by column, ring u8 @26.
Cloud make_cloud(Layout layout, int rows, int cols, std::uint32_t sec, std::uint32_t nsec, Expected* expected);

// A real sweep (an organized scan: row 0 = top beam, columns in firing order, per-point times
// after the sweep start at `stamp`) in `layout`, as that driver would publish it: Ouster
// organized with t [ns] from the sweep start; Velodyne column-major in the interleaved firing
// order with time [s] relative to the sweep end (header = stamp + period, dropped returns
// omitted); Hesai with absolute timestamps; Xyz row-major without times or rings;
// OusterColumnMajor column by column in one row; VelodyneXyz in the Velodyne storage order with
// x, y, z, intensity only (a cloud saved without its ring and time fields), stamped at the
// sweep start. Ring numbers as in make_cloud; make_cloud has no VelodyneXyz.
Cloud sweep_cloud(Layout layout, const form::Scan& scan, double stamp, double period);

// Serializations of a Cloud as ROS 1 and as CDR (little-endian, with encapsulation header).
std::vector<std::uint8_t> encode_ros1(const Cloud& cloud);
std::vector<std::uint8_t> encode_cdr(const Cloud& cloud);

struct TestMessage {
  std::uint64_t time_ns = 0;
  std::vector<std::uint8_t> data;
};
struct TestTopic {
  std::string name, type;  // type e.g. sensor_msgs/PointCloud2 or sensor_msgs/msg/PointCloud2
  std::vector<TestMessage> messages;
};

// ROS 1 bag v2.0; compression "none", "bz2" or "lz4"; messages of all topics written in
// the given order, `per_chunk` messages per chunk. `indexed` = false leaves out the index
// records and the trailing connection/chunk-info section (like an interrupted recording).
void write_ros1_bag(const std::string& path, const std::vector<TestTopic>& topics, const std::string& compression,
                    int per_chunk = 2, bool indexed = true);

// MCAP with chunks compressed "", "lz4" or "zstd"; message_encoding "ros1" or "cdr".
// `indexed` = false leaves out message indexes and the summary.
void write_mcap(const std::string& path, const std::vector<TestTopic>& topics, const std::string& compression,
                const std::string& encoding = "cdr", int per_chunk = 2, bool indexed = true);

// ROS 2 bag folder `dir` (created) with metadata.yaml and bag_0.db3; `zstd_messages`
// compresses each message (compression_mode: message).
void write_ros2_bag(const std::string& dir, const std::vector<TestTopic>& topics, bool zstd_messages = false);

// Bytes of a file, and writing them back (for truncation / corruption tests).
std::vector<std::uint8_t> read_bytes(const std::string& path);
void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes);

// A fresh empty folder under the build tree for one test.
std::string temp_dir(const std::string& name);

// Checks a decoded cloud against what make_cloud promised, exactly (points, rings, times,
// stamp to 1 ns).
::testing::AssertionResult same_cloud(const io::RawCloud& got, const Expected& want);

// Checks an organized frame: stamp, every expected non-zero point in its row (and, for
// organized layouts, its exact cell) with its time, and no other valid cells.
::testing::AssertionResult same_frame(const io::Frame& got, const Expected& want, bool exact_cells);

// A topic of `n` sweeps in `layout`, stamped 0.1 s apart from 1700000000.25 s, encoded
// with `cdr` or ROS 1; expected results appended to `expected` when given.
TestTopic cloud_topic(const std::string& name, Layout layout, int rows, int cols, int n, bool cdr,
                      std::vector<Expected>* expected = nullptr);

}  // namespace form::test
