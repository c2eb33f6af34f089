#pragma once
// MCAP reader (https://mcap.dev spec, major version 0): chunks uncompressed, lz4 (frame
// format) or zstd, messages encoded as "ros1" or "cdr". Opening walks the top-level
// records once, skipping chunk payloads where Message Index records follow them;
// chunks without message indexes are decompressed to find their messages. Chunk CRCs
// are verified when present.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "form_io/bag_message.hpp"
#include "form_io/byte_reader.hpp"
#include "form_io/decompress.hpp"

namespace form::io {

// CRC-32 (IEEE, as zlib and MCAP use).
std::uint32_t crc32(const std::uint8_t* data, std::size_t size);

class McapReader {
 public:
  // Throws form::Error naming the file on bad magic, a truncated or malformed record.
  // `name` (default: path) is what error messages call the file.
  explicit McapReader(const std::string& path, const std::string& name = "");

  const std::string& path() const { return file_.path(); }
  std::vector<BagTopic> topics() const;
  void select(const std::string& topic);
  // Next message of the selected topic, in log-time order; false at the end.
  bool next(BagMessage& message);
  std::size_t selected_count() const { return selected_.size(); }
  // Record time of the first selected message (max value when there is none).
  std::uint64_t first_time() const { return selected_.empty() ? ~std::uint64_t{0} : selected_.front().time_ns; }

 private:
  struct Channel {
    std::string topic, type, encoding;
  };
  struct Chunk {
    std::uint64_t records_offset = 0, records_len = 0, size = 0;
    std::uint32_t crc = 0;
    Codec codec = Codec::None;
    bool indexed = false;
    bool scanned = false;
  };
  struct Entry {
    std::uint64_t time_ns = 0;
    std::uint16_t channel = 0;
    std::int64_t chunk = -1;  // -1 = a message record outside chunks (offset in the file)
    std::uint64_t offset = 0;
    std::uint64_t order = 0;
  };

  void index_file();
  // Handles one schema/channel/message record; `chunk` < 0 for top-level records.
  void handle_record(std::uint8_t op, ByteReader& content, std::int64_t chunk, std::uint64_t offset, bool add_messages,
                     const std::string& where);
  void scan_chunk(std::size_t chunk, bool add_messages);
  const std::vector<std::uint8_t>& chunk_data(std::size_t chunk);

  BinaryFile file_;
  std::map<std::uint16_t, std::string> schemas_;  // id -> schema name
  std::map<std::uint16_t, std::pair<std::uint16_t, Channel>> channels_;  // id -> (schema id, channel)
  std::vector<Chunk> chunks_;
  std::vector<Entry> entries_;
  std::vector<Entry> selected_;
  std::size_t cursor_ = 0;
  std::vector<std::pair<std::size_t, std::vector<std::uint8_t>>> cache_;
  std::vector<std::uint8_t> scratch_;
};

}  // namespace form::io
