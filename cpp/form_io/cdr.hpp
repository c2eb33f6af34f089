#pragma once
// CDR (ROS 2 / DDS classic CDR) decoding of sensor_msgs/msg/PointCloud2.
// Layout: 4-byte encapsulation header (0x00 0x01 = little-endian, 0x00 0x00 = big),
// then fields aligned to their own size measured from the end of that header;
// strings are u32 length (including the trailing NUL) + bytes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "form_io/pointcloud2.hpp"

namespace form::io {

// `data` of the result points into `buffer`. Throws form::Error prefixed with
// `origin` on a short buffer, an unknown encapsulation, or malformed lengths.
PointCloud2 decode_cdr_pointcloud2(const std::uint8_t* buffer, std::size_t size, const std::string& origin);

}  // namespace form::io
