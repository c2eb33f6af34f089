#pragma once
// ROS 2 bag reader: a bag folder with metadata.yaml naming its files (sqlite3 .db3 or
// .mcap), or one .db3 / metadata.yaml directly. Split bags are read file by file in the
// order metadata.yaml lists them; within a file messages come in timestamp order.
// zstd compression is undone: per message (compression_mode: message) on the fly, per
// file (compression_mode: file, NAME.db3.zstd) by inflating into the temp folder.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "form_io/bag_message.hpp"

namespace form::io {

// One sqlite3 .db3 file (tables topics and messages, as rosbag2_storage_default_plugins writes).
class Db3File {
 public:
  // Throws form::Error naming the file (`name`, default: path).
  explicit Db3File(const std::string& path, const std::string& name = "");
  ~Db3File();
  Db3File(const Db3File&) = delete;
  Db3File& operator=(const Db3File&) = delete;

  const std::string& path() const { return path_; }
  std::vector<BagTopic> topics() const;
  void select(const std::string& topic);
  bool next(BagMessage& message);
  std::size_t selected_count() const { return ids_.size(); }

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
  std::vector<std::int64_t> ids_;
  std::size_t cursor_ = 0;
  std::vector<std::uint8_t> buffer_;
};

class Ros2Bag {
 public:
  // `path`: bag folder, its metadata.yaml, or a single .db3 file.
  explicit Ros2Bag(const std::string& path);
  ~Ros2Bag();

  const std::string& path() const { return path_; }
  std::vector<BagTopic> topics() const;
  void select(const std::string& topic);
  bool next(BagMessage& message);
  std::size_t selected_count() const;

  struct Part;  // one storage file (defined in the .cpp)

 private:
  std::string path_;
  std::vector<std::unique_ptr<Part>> parts_;
  std::size_t part_ = 0;
  bool zstd_messages_ = false;
  std::vector<std::uint8_t> inflated_;
};

}  // namespace form::io
