#pragma once
// What the bag readers (ROS 1, ROS 2 sqlite3, MCAP) hand to the scan sources.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace form::io {

enum class MessageEncoding { Ros1, Cdr };

struct BagTopic {
  std::string name;
  std::string type;  // e.g. sensor_msgs/PointCloud2 or sensor_msgs/msg/PointCloud2
  std::uint64_t count = 0;
};

struct BagMessage {
  std::uint64_t time_ns = 0;  // record (receive) time
  const std::uint8_t* data = nullptr;  // serialized message; valid until the reader's next call
  std::size_t size = 0;
  MessageEncoding encoding = MessageEncoding::Ros1;
  std::string origin;  // "FILE message N" for error messages
};

// True for sensor_msgs/PointCloud2 in its ROS 1 and ROS 2 spellings.
inline bool is_pointcloud2_type(const std::string& type) {
  return type == "sensor_msgs/PointCloud2" || type == "sensor_msgs/msg/PointCloud2";
}

// The topic to read: `wanted` when given (a leading '/' may differ; it must be a
// PointCloud2 topic), else the bag's only PointCloud2 topic (or the only one with messages). Throws form::Error naming
// `file` and listing the topics found when there is none, or several to choose from.
std::string choose_pointcloud_topic(const std::vector<BagTopic>& topics, const std::string& wanted,
                                    const std::string& file);

}  // namespace form::io
