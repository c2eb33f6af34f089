#pragma once
// ROS 1 bag (format v2.0) reader: chunks uncompressed, bz2 or lz4 (frame format).
// Opening scans the record headers once (chunk payloads are skipped, using the index
// records that follow each chunk); chunks without index records — an unindexed bag
// from an interrupted recording — are decompressed to find their messages.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "form_io/bag_message.hpp"
#include "form_io/byte_reader.hpp"
#include "form_io/decompress.hpp"

namespace form::io {

class Ros1Bag {
 public:
  // Throws form::Error naming the file on a bad magic, a truncated or malformed record.
  explicit Ros1Bag(const std::string& path);

  const std::string& path() const { return file_.path(); }
  std::vector<BagTopic> topics() const;

  // Restricts iteration to `topic`, in record-time order, from the first message.
  void select(const std::string& topic);
  // Next message of the selected topic; false at the end. Throws form::Error on corrupt data.
  bool next(BagMessage& message);
  std::size_t selected_count() const { return selected_.size(); }
  // Record time of the first selected message (max value when there is none).
  std::uint64_t first_time() const { return selected_.empty() ? ~std::uint64_t{0} : selected_.front().time_ns; }

 private:
  struct Connection {
    std::string topic, type;
  };
  struct Chunk {
    std::uint64_t data_offset = 0, data_len = 0, size = 0;
    Codec codec = Codec::None;
    bool indexed = false;
    bool scanned = false;
  };
  struct Entry {
    std::uint64_t time_ns = 0;
    std::uint32_t conn = 0;
    std::int64_t chunk = -1;   // -1 = a message record outside any chunk
    std::uint64_t offset = 0;  // in the uncompressed chunk, or in the file
    std::uint64_t order = 0;   // file order, to keep equal times stable
  };

  void index_file();
  void scan_chunk(std::size_t chunk, bool add_messages);
  const std::vector<std::uint8_t>& chunk_data(std::size_t chunk);

  BinaryFile file_;
  std::map<std::uint32_t, Connection> connections_;
  std::vector<Chunk> chunks_;
  std::vector<Entry> entries_;
  std::vector<Entry> selected_;
  std::size_t cursor_ = 0;
  std::vector<std::pair<std::size_t, std::vector<std::uint8_t>>> cache_;  // last decompressed chunks
  std::vector<std::uint8_t> scratch_;
};

}  // namespace form::io
