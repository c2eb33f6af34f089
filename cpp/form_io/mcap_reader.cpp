#include "form_io/mcap_reader.hpp"

#include <algorithm>
#include <set>
#include <array>
#include <cstring>

#include "form/error.hpp"

namespace form::io {
namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Op : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05,
  kChunk = 0x06, kMessageIndex = 0x07, kDataEnd = 0x0F
};
constexpr std::size_t kMessageFixed = 2 + 4 + 8 + 8;  // channel, sequence, log and publish time

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}

Codec parse_codec(std::string_view name, const std::string& where) {
  if (name.empty()) return Codec::None;
  if (name == "lz4") return Codec::Lz4Frame;
  if (name == "zstd") return Codec::Zstd;
  throw Error(where + ": bad chunk compression '" + std::string(name) + "' (expected '', lz4 or zstd)");
}

}  // namespace

std::uint32_t crc32(const std::uint8_t* data, std::size_t size) {
  static constexpr std::array<std::uint32_t, 256> table = make_crc_table();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) c = table[(c ^ data[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

McapReader::McapReader(const std::string& path, const std::string& name) : file_(path, name) { index_file(); }

void McapReader::handle_record(std::uint8_t op, ByteReader& r, std::int64_t chunk, std::uint64_t offset,
                               bool add_messages, const std::string& where) {
  if (op == kSchema) {
    const std::uint16_t id = r.u16("schema id");
    schemas_[id] = std::string(r.prefixed32("schema name"));
  } else if (op == kChannel) {
    const std::uint16_t id = r.u16("channel id");
    const std::uint16_t schema = r.u16("channel schema id");
    Channel c;
    c.topic = std::string(r.prefixed32("channel topic"));
    c.encoding = std::string(r.prefixed32("channel message encoding"));
    channels_[id] = {schema, c};
  } else if (op == kMessage && add_messages) {
    Entry e;
    e.channel = r.u16("message channel id");
    r.u32("message sequence");
    e.time_ns = r.u64("message log time");
    r.u64("message publish time");
    e.chunk = chunk;
    e.offset = offset;
    e.order = entries_.size();
    entries_.push_back(e);
  }
  (void)where;
}

void McapReader::index_file() {
  const std::string& path = file_.path();
  std::vector<std::uint8_t> buf;
  if (file_.size() < 8) throw Error(path + ": not an MCAP file (too short for the magic)");
  file_.read_at(0, 8, buf, "magic");
  if (std::memcmp(buf.data(), kMagic, 5) != 0) throw Error(path + ": not an MCAP file (bad magic)");
  if (buf[5] != '0') throw Error(path + ": unsupported MCAP major version '" + std::string(1, static_cast<char>(buf[5])) + "'");
  std::uint64_t pos = 8;
  bool footer = false;
  while (!footer) {
    if (pos >= file_.size()) throw Error(path + ": truncated: no footer record (file ends at offset " + std::to_string(pos) + ")");
    const std::string where = path + ": record at offset " + std::to_string(pos);
    file_.read_at(pos, 9, buf, "record opcode and length");
    const std::uint8_t op = buf[0];
    const std::uint64_t len = load_value<std::uint64_t>(buf.data() + 1, false);
    const std::uint64_t content = pos + 9;
    if (len > file_.size() - std::min(file_.size(), content)) {
      throw Error(path + ": truncated record at offset " + std::to_string(pos) + " (" + std::to_string(len) +
                  " bytes run past the end of the file)");
    }
    if (op == 0) throw Error(where + ": invalid opcode 0");
    if (op == kChunk) {
      // Only the fixed part and compression name are read; the payload stays on disk.
      file_.read_at(content, static_cast<std::size_t>(std::min<std::uint64_t>(len, 4096)), buf, "chunk header");
      ByteReader r(buf.data(), buf.size(), where);
      r.u64("chunk start time");
      r.u64("chunk end time");
      Chunk c;
      c.size = r.u64("chunk uncompressed size");
      c.crc = r.u32("chunk crc");
      c.codec = parse_codec(r.prefixed32("chunk compression"), where);
      c.records_len = r.u64("chunk records length");
      c.records_offset = content + r.pos();
      if (c.records_len > len - r.pos()) throw Error(where + ": chunk records length " + std::to_string(c.records_len) + " exceeds the record");
      chunks_.push_back(c);
    } else if (op == kMessageIndex) {
      file_.read_at(content, len, buf, "message index");
      ByteReader r(buf.data(), buf.size(), where);
      const std::uint16_t channel = r.u16("message index channel");
      const std::uint32_t bytes = r.u32("message index length");
      if (bytes % 16 != 0 || bytes > r.remaining()) throw Error(where + ": bad message index length " + std::to_string(bytes));
      if (chunks_.empty()) throw Error(where + ": message index before any chunk");
      for (std::uint32_t i = 0; i < bytes / 16; ++i) {
        Entry e;
        e.time_ns = r.u64("message index time");
        e.offset = r.u64("message index offset");
        e.channel = channel;
        e.chunk = static_cast<std::int64_t>(chunks_.size() - 1);
        e.order = entries_.size();
        entries_.push_back(e);
      }
      chunks_.back().indexed = true;
    } else if (op == kSchema || op == kChannel || op == kMessage) {
      const std::size_t n = op == kMessage ? kMessageFixed : static_cast<std::size_t>(len);
      if (n > len) throw Error(where + ": message record too short");
      file_.read_at(content, n, buf, "record");
      ByteReader r(buf.data(), buf.size(), where);
      handle_record(op, r, -1, pos, true, where);
    } else if (op == kFooter) {
      footer = true;
    }
    // Header, Data End, summary and attachment records carry nothing we need.
    pos = content + len;
  }
  std::vector<std::uint8_t> tail;
  if (pos + 8 > file_.size()) throw Error(path + ": truncated: no closing magic after the footer");
  file_.read_at(pos, 8, tail, "closing magic");
  if (std::memcmp(tail.data(), kMagic, 8) != 0) throw Error(path + ": bad closing magic after the footer");

  for (std::size_t i = 0; i < chunks_.size(); ++i)
    if (!chunks_[i].indexed) scan_chunk(i, true);
  // Ids used by messages but not yet defined; rescanned chunks define them.
  std::set<decltype(Entry::channel)> missing;
  for (const Entry& e : entries_)
    if (!channels_.count(e.channel)) missing.insert(e.channel);
  for (std::size_t i = 0; i < chunks_.size() && !missing.empty(); ++i) {
    if (chunks_[i].scanned) continue;
    scan_chunk(i, false);
    for (auto it = missing.begin(); it != missing.end();) it = channels_.count(*it) ? missing.erase(it) : std::next(it);
  }
  if (!missing.empty()) {
    throw Error(path + ": messages on channel " + std::to_string(*missing.begin()) + " that is never defined");
  }
}

void McapReader::scan_chunk(std::size_t index, bool add_messages) {
  chunks_[index].scanned = true;
  const std::vector<std::uint8_t>& data = chunk_data(index);
  const std::string where = file_.path() + ": chunk at offset " + std::to_string(chunks_[index].records_offset);
  ByteReader r(data.data(), data.size(), where);
  while (r.remaining() > 0) {
    const std::size_t start = r.pos();
    const std::uint8_t op = r.u8("record opcode");
    const std::uint64_t len = r.u64("record length");
    r.need(len, "record");
    ByteReader content(r.here(), static_cast<std::size_t>(len), where + ", record " + std::to_string(start));
    handle_record(op, content, static_cast<std::int64_t>(index), start, add_messages, content.what());
    r.skip(len);
  }
}

const std::vector<std::uint8_t>& McapReader::chunk_data(std::size_t index) {
  for (const auto& [i, data] : cache_)
    if (i == index) return data;
  const Chunk& c = chunks_[index];
  const std::string where = file_.path() + ": chunk at offset " + std::to_string(c.records_offset);
  file_.read_at(c.records_offset, c.records_len, scratch_, "chunk records");
  std::vector<std::uint8_t> data = decompress(c.codec, scratch_.data(), scratch_.size(), c.size, where);
  if (c.crc != 0 && crc32(data.data(), data.size()) != c.crc) throw Error(where + ": chunk CRC mismatch (corrupt data)");
  if (cache_.size() >= 2) cache_.erase(cache_.begin());
  cache_.emplace_back(index, std::move(data));
  return cache_.back().second;
}

std::vector<BagTopic> McapReader::topics() const {
  std::map<std::string, BagTopic> by_name;
  for (const auto& [id, sc] : channels_) {
    BagTopic& t = by_name[sc.second.topic];
    t.name = sc.second.topic;
    const auto s = schemas_.find(sc.first);
    t.type = s == schemas_.end() ? "" : s->second;
  }
  for (const Entry& e : entries_) by_name[channels_.at(e.channel).second.topic].count++;
  std::vector<BagTopic> out;
  for (auto& [name, t] : by_name) out.push_back(t);
  return out;
}

void McapReader::select(const std::string& topic) {
  selected_.clear();
  for (const Entry& e : entries_) {
    const Channel& c = channels_.at(e.channel).second;
    if (c.topic != topic) continue;
    if (c.encoding != "ros1" && c.encoding != "cdr") {
      throw Error(file_.path() + ": topic " + topic + " uses message encoding '" + c.encoding + "' (expected ros1 or cdr)");
    }
    selected_.push_back(e);
  }
  std::sort(selected_.begin(), selected_.end(), [](const Entry& a, const Entry& b) {
    return a.time_ns != b.time_ns ? a.time_ns < b.time_ns : a.order < b.order;
  });
  cursor_ = 0;
}

bool McapReader::next(BagMessage& message) {
  if (cursor_ >= selected_.size()) return false;
  const Entry& e = selected_[cursor_];
  message.origin = file_.path() + " message " + std::to_string(cursor_);
  ++cursor_;
  const std::uint8_t* record = nullptr;
  std::size_t available = 0;
  if (e.chunk < 0) {
    file_.read_at(e.offset + 1, 8, scratch_, "message record");
    const std::uint64_t len = load_value<std::uint64_t>(scratch_.data(), false);
    file_.read_at(e.offset, static_cast<std::size_t>(9 + len), scratch_, "message record");
    record = scratch_.data();
    available = scratch_.size();
  } else {
    const std::vector<std::uint8_t>& data = chunk_data(static_cast<std::size_t>(e.chunk));
    if (e.offset >= data.size()) throw Error(message.origin + ": message index offset " + std::to_string(e.offset) + " beyond the chunk");
    record = data.data() + e.offset;
    available = data.size() - e.offset;
  }
  ByteReader r(record, available, message.origin);
  if (r.u8("record opcode") != kMessage) throw Error(message.origin + ": index points at a non-message record");
  const std::uint64_t len = r.u64("record length");
  r.need(len, "message record");
  if (len < kMessageFixed) throw Error(message.origin + ": message record too short");
  if (load_value<std::uint16_t>(r.here(), false) != e.channel) throw Error(message.origin + ": message index channel mismatch");
  message.data = r.here() + kMessageFixed;
  message.size = static_cast<std::size_t>(len - kMessageFixed);
  message.time_ns = e.time_ns;
  message.encoding = channels_.at(e.channel).second.encoding == "ros1" ? MessageEncoding::Ros1 : MessageEncoding::Cdr;
  return true;
}

}  // namespace form::io
