#pragma once
// sensor_msgs/PointCloud2: the decoded message and its conversion to a RawCloud.
// Wire decoding lives with each encoding: ROS 1 here, CDR (ROS 2) in cdr.hpp.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "form_io/raw_cloud.hpp"

namespace form::io {

// sensor_msgs/PointField datatypes.
enum PointFieldType : std::uint8_t { kInt8 = 1, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

struct Pc2Field {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  std::uint32_t count = 1;
};

struct PointCloud2 {
  double stamp = 0.0;  // header stamp [s]
  std::string frame_id;
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  std::vector<Pc2Field> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0;
  std::uint32_t row_step = 0;
  const std::uint8_t* data = nullptr;  // view into the serialized message; valid while it lives
  std::size_t data_size = 0;
  bool is_dense = false;
};

// Bytes of one element of a Pc2Field datatype; 0 for an unknown type.
std::size_t point_field_size(std::uint8_t datatype);

// Decodes a ROS 1 serialized sensor_msgs/PointCloud2. `data` of the result points into
// `buffer`. Throws form::Error prefixed with `origin` if the message is short or malformed.
PointCloud2 decode_ros1_pointcloud2(const std::uint8_t* buffer, std::size_t size, const std::string& origin);

// Converts a decoded cloud to a RawCloud:
//  * x, y, z (float32 or float64) are required;
//  * organized clouds (height > 1, e.g. the Ouster driver) give rows = height, cols = width
//    (row-major storage, ring fields ignored); unorganized ones take the ring from the first
//    of `ring`, `row`, `channel`;
//  * per-point time from the first of `t`, `time`, `timestamp`, `time_offset`, `timeOffset`:
//    integer fields are nanoseconds, float fields seconds. Values over 100 s are absolute
//    (Hesai `timestamp`): the stamp becomes the earliest point time. Relative times that
//    go negative (Velodyne, relative to the sweep end) move the stamp to the earliest
//    point. Either way `stamp` is the sweep start and `time` >= 0 relative to it.
// Throws form::Error prefixed with `origin` on a missing/unsupported field or a data
// block too short for height x width x point_step.
RawCloud to_raw_cloud(const PointCloud2& cloud, const std::string& origin);

}  // namespace form::io
