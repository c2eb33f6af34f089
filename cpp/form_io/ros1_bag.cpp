#include "form_io/ros1_bag.hpp"

#include <algorithm>
#include <cstring>
#include <set>
#include <string_view>

#include "form/error.hpp"

namespace form::io {
namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr std::size_t kMagicLen = sizeof(kMagic) - 1;
constexpr std::uint32_t kMaxHeader = 1u << 20;  // record headers are tens of bytes

enum Op : std::uint8_t { kMessage = 2, kBagHeader = 3, kIndex = 4, kChunk = 5, kChunkInfo = 6, kConnection = 7 };

// A record header: repeated <u32 len><name>=<value>.
struct Fields {
  std::vector<std::pair<std::string_view, std::string_view>> items;
  std::string where;

  std::string_view get(std::string_view name) const {
    for (const auto& [k, v] : items)
      if (k == name) return v;
    throw Error(where + ": record header has no '" + std::string(name) + "' field");
  }
  bool has(std::string_view name) const {
    return std::any_of(items.begin(), items.end(), [&](const auto& kv) { return kv.first == name; });
  }
  template <typename T>
  T number(std::string_view name) const {
    const std::string_view v = get(name);
    if (v.size() != sizeof(T)) {
      throw Error(where + ": field '" + std::string(name) + "' has " + std::to_string(v.size()) + " bytes, expected " +
                  std::to_string(sizeof(T)));
    }
    return load_value<T>(reinterpret_cast<const std::uint8_t*>(v.data()), false);
  }
  std::uint64_t time_ns(std::string_view name) const {
    const std::uint64_t t = number<std::uint64_t>(name);
    return (t & 0xffffffffu) * 1000000000ull + (t >> 32);  // u32 sec, then u32 nsec
  }
};

Fields parse_fields(const std::uint8_t* data, std::size_t size, std::string where) {
  Fields f;
  f.where = std::move(where);
  ByteReader r(data, size, f.where);
  while (r.remaining() > 0) {
    const std::string_view item = r.prefixed32("header field");
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos) throw Error(f.where + ": header field without '='");
    f.items.emplace_back(item.substr(0, eq), item.substr(eq + 1));
  }
  return f;
}

Codec parse_codec(std::string_view name, const std::string& where) {
  if (name == "none") return Codec::None;
  if (name == "bz2") return Codec::Bz2;
  if (name == "lz4") return Codec::Lz4Frame;
  throw Error(where + ": bad chunk compression '" + std::string(name) + "' (expected none, bz2 or lz4)");
}

std::string at(const std::string& path, std::uint64_t offset) { return path + ": record at offset " + std::to_string(offset); }

}  // namespace

Ros1Bag::Ros1Bag(const std::string& path) : file_(path) { index_file(); }

void Ros1Bag::index_file() {
  const std::string& path = file_.path();
  std::vector<std::uint8_t> buf, body;  // header bytes stay alive while `body` is read
  if (file_.size() < kMagicLen) throw Error(path + ": not a ROS 1 bag (file too short for the '#ROSBAG V2.0' line)");
  file_.read_at(0, kMagicLen, buf, "magic");
  if (std::memcmp(buf.data(), kMagic, kMagicLen) != 0) {
    if (std::memcmp(buf.data(), "#ROSBAG V", 9) == 0) throw Error(path + ": unsupported ROS bag version (only V2.0)");
    throw Error(path + ": not a ROS 1 bag (no '#ROSBAG V2.0' line)");
  }
  std::uint64_t pos = kMagicLen, order = 0;
  std::uint64_t index_pos = 0;
  std::uint32_t chunk_count = 0, chunk_infos = 0;
  bool seen_header = false;
  while (pos < file_.size()) {
    const std::string where = at(path, pos);
    file_.read_at(pos, 4, buf, "record header length");
    const std::uint32_t header_len = load_value<std::uint32_t>(buf.data(), false);
    if (header_len > kMaxHeader) throw Error(where + ": implausible header length " + std::to_string(header_len));
    file_.read_at(pos + 4, header_len + 4, buf, "record header");
    const std::uint32_t data_len = load_value<std::uint32_t>(buf.data() + header_len, false);
    const std::uint64_t data_pos = pos + 8 + header_len;
    if (data_len > file_.size() - std::min(file_.size(), data_pos)) {
      throw Error(path + ": truncated record at offset " + std::to_string(pos) + " (data of " + std::to_string(data_len) +
                  " bytes runs past the end of the file)");
    }
    const Fields h = parse_fields(buf.data(), header_len, where);
    const std::string_view op = h.get("op");
    if (op.size() != 1) throw Error(where + ": bad 'op' field");
    switch (static_cast<std::uint8_t>(op[0])) {
      case kBagHeader:
        index_pos = h.number<std::uint64_t>("index_pos");
        chunk_count = h.number<std::uint32_t>("chunk_count");
        seen_header = true;
        break;
      case kChunk: {
        Chunk c;
        c.data_offset = data_pos;
        c.data_len = data_len;
        c.size = h.number<std::uint32_t>("size");
        c.codec = parse_codec(h.get("compression"), where);
        chunks_.push_back(c);
        break;
      }
      case kIndex: {
        if (h.number<std::uint32_t>("ver") != 1) throw Error(where + ": unsupported index record version");
        const std::uint32_t conn = h.number<std::uint32_t>("conn");
        const std::uint32_t count = h.number<std::uint32_t>("count");
        if (std::uint64_t{count} * 12 != data_len) throw Error(where + ": index count " + std::to_string(count) + " does not match its data");
        if (chunks_.empty()) throw Error(where + ": index record before any chunk");
        file_.read_at(data_pos, data_len, body, "index data");
        for (std::uint32_t i = 0; i < count; ++i) {
          const std::uint8_t* e = body.data() + 12 * i;
          Entry en;
          en.time_ns = load_value<std::uint32_t>(e, false) * 1000000000ull + load_value<std::uint32_t>(e + 4, false);
          en.offset = load_value<std::uint32_t>(e + 8, false);
          en.conn = conn;
          en.chunk = static_cast<std::int64_t>(chunks_.size() - 1);
          en.order = order++;
          entries_.push_back(en);
        }
        chunks_.back().indexed = true;
        break;
      }
      case kConnection: {
        const std::uint32_t conn = h.number<std::uint32_t>("conn");
        file_.read_at(data_pos, data_len, body, "connection data");
        const Fields d = parse_fields(body.data(), data_len, where);
        connections_[conn] = Connection{std::string(h.get("topic")), std::string(d.get("type"))};
        break;
      }
      case kMessage: {
        Entry en;
        en.conn = h.number<std::uint32_t>("conn");
        en.time_ns = h.time_ns("time");
        en.offset = pos;
        en.order = order++;
        entries_.push_back(en);
        break;
      }
      case kChunkInfo: ++chunk_infos; break;
      default: throw Error(where + ": unknown record op " + std::to_string(static_cast<int>(op[0])));
    }
    pos = data_pos + data_len;
  }
  if (!seen_header) throw Error(path + ": no bag header record");
  if (index_pos > file_.size()) {
    throw Error(path + ": truncated: bag header points at index offset " + std::to_string(index_pos) +
                " beyond the file size " + std::to_string(file_.size()));
  }
  // An indexed bag ends with one chunk-info record per chunk; fewer means a cut file.
  if (index_pos != 0 && (chunks_.size() != chunk_count || chunk_infos != chunk_count)) {
    throw Error(path + ": truncated or inconsistent: bag header promises " + std::to_string(chunk_count) + " chunks, found " +
                std::to_string(chunks_.size()) + " chunks and " + std::to_string(chunk_infos) + " chunk-info records");
  }
  // Chunks without index records (unindexed bag): find their messages by decompressing.
  for (std::size_t i = 0; i < chunks_.size(); ++i) {
    if (!chunks_[i].indexed) scan_chunk(i, true);
  }
  // Connection records outside chunks are missing when the bag was not closed properly.
  // Ids used by messages but not yet defined; rescanned chunks define them.
  std::set<decltype(Entry::conn)> missing;
  for (const Entry& e : entries_)
    if (!connections_.count(e.conn)) missing.insert(e.conn);
  for (std::size_t i = 0; i < chunks_.size() && !missing.empty(); ++i) {
    if (chunks_[i].scanned) continue;
    scan_chunk(i, false);
    for (auto it = missing.begin(); it != missing.end();) it = connections_.count(*it) ? missing.erase(it) : std::next(it);
  }
  if (!missing.empty()) {
    throw Error(path + ": messages on connection " + std::to_string(*missing.begin()) + " that is never defined");
  }
}

void Ros1Bag::scan_chunk(std::size_t index, bool add_messages) {
  Chunk& c = chunks_[index];
  c.scanned = true;
  const std::vector<std::uint8_t>& data = chunk_data(index);
  const std::string where = file_.path() + ": chunk at offset " + std::to_string(c.data_offset);
  ByteReader r(data.data(), data.size(), where);
  std::uint64_t order = entries_.size();
  while (r.remaining() > 0) {
    const std::size_t start = r.pos();
    const std::string_view header = r.prefixed32("record header");
    const std::string_view body = r.prefixed32("record data");
    const Fields h = parse_fields(reinterpret_cast<const std::uint8_t*>(header.data()), header.size(),
                                  where + ", record " + std::to_string(start));
    const std::string_view op = h.get("op");
    if (op.size() != 1) throw Error(h.where + ": bad 'op' field");
    if (op[0] == kConnection) {
      const Fields d = parse_fields(reinterpret_cast<const std::uint8_t*>(body.data()), body.size(), h.where);
      connections_[h.number<std::uint32_t>("conn")] = Connection{std::string(h.get("topic")), std::string(d.get("type"))};
    } else if (op[0] == kMessage && add_messages) {
      Entry en;
      en.conn = h.number<std::uint32_t>("conn");
      en.time_ns = h.time_ns("time");
      en.chunk = static_cast<std::int64_t>(index);
      en.offset = start;
      en.order = order++;
      entries_.push_back(en);
    }
  }
}

const std::vector<std::uint8_t>& Ros1Bag::chunk_data(std::size_t index) {
  for (const auto& [i, data] : cache_)
    if (i == index) return data;
  const Chunk& c = chunks_[index];
  file_.read_at(c.data_offset, c.data_len, scratch_, "chunk data");
  const std::string where = file_.path() + ": chunk at offset " + std::to_string(c.data_offset);
  std::vector<std::uint8_t> data = decompress(c.codec, scratch_.data(), scratch_.size(), c.size, where);
  if (cache_.size() >= 2) cache_.erase(cache_.begin());
  cache_.emplace_back(index, std::move(data));
  return cache_.back().second;
}

std::vector<BagTopic> Ros1Bag::topics() const {
  std::map<std::string, BagTopic> by_name;
  for (const auto& [id, c] : connections_) {
    BagTopic& t = by_name[c.topic];
    t.name = c.topic;
    t.type = c.type;
  }
  for (const Entry& e : entries_) by_name[connections_.at(e.conn).topic].count++;
  std::vector<BagTopic> out;
  for (auto& [name, t] : by_name) out.push_back(t);
  return out;
}

void Ros1Bag::select(const std::string& topic) {
  selected_.clear();
  for (const Entry& e : entries_)
    if (connections_.at(e.conn).topic == topic) selected_.push_back(e);
  std::sort(selected_.begin(), selected_.end(), [](const Entry& a, const Entry& b) {
    return a.time_ns != b.time_ns ? a.time_ns < b.time_ns : a.order < b.order;
  });
  cursor_ = 0;
}

bool Ros1Bag::next(BagMessage& message) {
  if (cursor_ >= selected_.size()) return false;
  const Entry& e = selected_[cursor_];
  message.origin = file_.path() + " message " + std::to_string(cursor_);
  ++cursor_;
  std::string_view header, body;
  if (e.chunk < 0) {  // a message record at file level: re-read it whole
    file_.read_at(e.offset, 4, scratch_, "message record");
    const std::uint32_t header_len = load_value<std::uint32_t>(scratch_.data(), false);
    file_.read_at(e.offset + 4 + header_len, 4, scratch_, "message record");
    const std::uint32_t data_len = load_value<std::uint32_t>(scratch_.data(), false);
    file_.read_at(e.offset + 8 + header_len, data_len, scratch_, "message data");
    message.data = scratch_.data();
    message.size = scratch_.size();
  } else {
    const std::vector<std::uint8_t>& data = chunk_data(static_cast<std::size_t>(e.chunk));
    const std::string where = file_.path() + ": chunk at offset " + std::to_string(chunks_[e.chunk].data_offset);
    ByteReader r(data.data(), data.size(), where);
    r.seek(e.offset > data.size() ? data.size() + 1 : e.offset);
    header = r.prefixed32("message record header");
    const Fields h = parse_fields(reinterpret_cast<const std::uint8_t*>(header.data()), header.size(),
                                  where + ", record " + std::to_string(e.offset));
    if (h.get("op").size() != 1 || h.get("op")[0] != kMessage) throw Error(h.where + ": index points at a non-message record");
    body = r.prefixed32("message data");
    message.data = reinterpret_cast<const std::uint8_t*>(body.data());
    message.size = body.size();
  }
  message.time_ns = e.time_ns;
  message.encoding = MessageEncoding::Ros1;
  return true;
}

}  // namespace form::io
