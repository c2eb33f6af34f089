// Test-only writers for synthetic bags (see bag_writers.hpp). Formats follow the ROS bag
// v2.0, CDR and MCAP specifications; nothing here is used by the library.
#include "io/bag_writers.hpp"

#include <bzlib.h>
#include <lz4frame.h>
#include <sqlite3.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>

#include "form_io/mcap_reader.hpp"
#include "io/byte_builder.hpp"

namespace fs = std::filesystem;

namespace form::test {
namespace {

std::vector<std::uint8_t> compress(const std::string& codec, const std::vector<std::uint8_t>& in) {
  if (codec == "none" || codec.empty()) return in;
  std::vector<std::uint8_t> out;
  if (codec == "bz2") {
    unsigned n = static_cast<unsigned>(in.size() + in.size() / 100 + 700);
    out.resize(n);
    if (BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(out.data()), &n,
                                 const_cast<char*>(reinterpret_cast<const char*>(in.data())),
                                 static_cast<unsigned>(in.size()), 9, 0, 30) != BZ_OK)
      throw std::runtime_error("bz2 compression failed");
    out.resize(n);
  } else if (codec == "lz4") {
    out.resize(LZ4F_compressFrameBound(in.size(), nullptr));
    const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr);
    if (LZ4F_isError(n)) throw std::runtime_error("lz4 compression failed");
    out.resize(n);
  } else if (codec == "zstd") {
    out.resize(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 3);
    if (ZSTD_isError(n)) throw std::runtime_error("zstd compression failed");
    out.resize(n);
  } else {
    throw std::runtime_error("unknown codec " + codec);
  }
  return out;
}

// Messages of all topics in write order: message i of every topic, then i + 1.
struct Flat {
  std::size_t topic, index;
};
std::vector<Flat> interleave(const std::vector<TestTopic>& topics) {
  std::vector<Flat> out;
  std::size_t most = 0;
  for (const auto& t : topics) most = std::max(most, t.messages.size());
  for (std::size_t i = 0; i < most; ++i)
    for (std::size_t t = 0; t < topics.size(); ++t)
      if (i < topics[t].messages.size()) out.push_back({t, i});
  return out;
}

}  // namespace

// ---------------------------------------------------------------- ROS 1 bag

namespace {

using HeaderFields = std::vector<std::pair<std::string, std::vector<std::uint8_t>>>;

template <typename T>
std::vector<std::uint8_t> val(T v) {
  std::vector<std::uint8_t> out(sizeof(T));
  std::memcpy(out.data(), &v, sizeof(T));
  return out;
}
std::vector<std::uint8_t> val(const std::string& s) { return {s.begin(), s.end()}; }
std::vector<std::uint8_t> time_val(std::uint64_t ns) {
  Bytes b;
  b.u32(static_cast<std::uint32_t>(ns / 1000000000ull));
  b.u32(static_cast<std::uint32_t>(ns % 1000000000ull));
  return b.b;
}

void ros1_record(Bytes& out, const HeaderFields& header, const std::vector<std::uint8_t>& data) {
  Bytes h;
  for (const auto& [name, value] : header) {
    h.u32(static_cast<std::uint32_t>(name.size() + 1 + value.size()));
    h.raw(name.data(), name.size());
    h.u8('=');
    h.raw(value);
  }
  out.u32(static_cast<std::uint32_t>(h.b.size()));
  out.raw(h.b);
  out.u32(static_cast<std::uint32_t>(data.size()));
  out.raw(data);
}

void ros1_connection(Bytes& out, std::uint32_t conn, const TestTopic& t) {
  Bytes d;
  ros1_record(d, {{"topic", val(t.name)}, {"type", val(t.type)}, {"md5sum", val(std::string("1158d486dd51d683ce2f1be655c3c181"))},
                  {"message_definition", val(std::string("# synthetic"))}},
              {});
  // Connection data is a bare header (no data-length part): drop the trailing u32 and the prefix.
  std::vector<std::uint8_t> fields(d.b.begin() + 4, d.b.end() - 4);
  ros1_record(out, {{"op", {7}}, {"conn", val(conn)}, {"topic", val(t.name)}}, fields);
}

}  // namespace

void write_ros1_bag(const std::string& path, const std::vector<TestTopic>& topics, const std::string& compression,
                    int per_chunk, bool indexed) {
  Bytes out;
  out.raw("#ROSBAG V2.0\n", 13);
  const std::size_t header_at = out.b.size();
  auto bag_header = [&](std::uint64_t index_pos, std::uint32_t conns, std::uint32_t chunks) {
    Bytes h;
    ros1_record(h, {{"op", {3}}, {"index_pos", val(index_pos)}, {"conn_count", val(conns)}, {"chunk_count", val(chunks)}}, {});
    // Pad the record to 4096 bytes with spaces in its data, as rosbag does.
    const std::size_t hlen = h.b.size() - 8;
    Bytes padded;
    ros1_record(padded, {{"op", {3}}, {"index_pos", val(index_pos)}, {"conn_count", val(conns)}, {"chunk_count", val(chunks)}},
                std::vector<std::uint8_t>(4096 - hlen - 8, ' '));
    return padded.b;
  };
  out.raw(bag_header(0, 0, 0));

  struct ChunkInfo {
    std::uint64_t pos, start, end;
    std::map<std::uint32_t, std::uint32_t> counts;
  };
  std::vector<ChunkInfo> infos;
  std::vector<bool> conn_written(topics.size(), false);
  const std::vector<Flat> flat = interleave(topics);
  for (std::size_t first = 0; first < flat.size(); first += static_cast<std::size_t>(per_chunk)) {
    Bytes chunk;
    ChunkInfo info{out.b.size(), ~0ull, 0, {}};
    std::map<std::uint32_t, std::vector<std::array<std::uint32_t, 3>>> index;
    for (std::size_t i = first; i < std::min(flat.size(), first + per_chunk); ++i) {
      const auto conn = static_cast<std::uint32_t>(flat[i].topic);
      const TestMessage& m = topics[flat[i].topic].messages[flat[i].index];
      if (!conn_written[conn]) {
        ros1_connection(chunk, conn, topics[conn]);
        conn_written[conn] = true;
      }
      index[conn].push_back({static_cast<std::uint32_t>(m.time_ns / 1000000000ull),
                             static_cast<std::uint32_t>(m.time_ns % 1000000000ull),
                             static_cast<std::uint32_t>(chunk.b.size())});
      ros1_record(chunk, {{"op", {2}}, {"conn", val(conn)}, {"time", time_val(m.time_ns)}}, m.data);
      info.start = std::min(info.start, m.time_ns);
      info.end = std::max(info.end, m.time_ns);
      info.counts[conn]++;
    }
    ros1_record(out, {{"op", {5}}, {"compression", val(compression)}, {"size", val(static_cast<std::uint32_t>(chunk.b.size()))}},
                compress(compression, chunk.b));
    if (indexed) {
      for (const auto& [conn, entries] : index) {
        Bytes d;
        for (const auto& e : entries) {
          d.u32(e[0]);
          d.u32(e[1]);
          d.u32(e[2]);
        }
        ros1_record(out, {{"op", {4}}, {"ver", val(std::uint32_t{1})}, {"conn", val(conn)},
                          {"count", val(static_cast<std::uint32_t>(entries.size()))}},
                    d.b);
      }
    }
    infos.push_back(info);
  }
  if (indexed) {
    const std::uint64_t index_pos = out.b.size();
    for (std::size_t t = 0; t < topics.size(); ++t) ros1_connection(out, static_cast<std::uint32_t>(t), topics[t]);
    for (const ChunkInfo& ci : infos) {
      Bytes d;
      for (const auto& [conn, n] : ci.counts) {
        d.u32(conn);
        d.u32(n);
      }
      ros1_record(out, {{"op", {6}}, {"ver", val(std::uint32_t{1})}, {"chunk_pos", val(ci.pos)}, {"start_time", time_val(ci.start)},
                        {"end_time", time_val(ci.end)}, {"count", val(static_cast<std::uint32_t>(ci.counts.size()))}},
                  d.b);
    }
    const auto h = bag_header(index_pos, static_cast<std::uint32_t>(topics.size()), static_cast<std::uint32_t>(infos.size()));
    std::copy(h.begin(), h.end(), out.b.begin() + static_cast<std::ptrdiff_t>(header_at));
  }
  write_bytes(path, out.b);
}

// ---------------------------------------------------------------- MCAP

namespace {

void mcap_record(Bytes& out, std::uint8_t op, const std::vector<std::uint8_t>& content) {
  out.u8(op);
  out.u64(content.size());
  out.raw(content);
}
std::vector<std::uint8_t> mcap_schema(std::uint16_t id, const std::string& name, const std::string& encoding) {
  Bytes b;
  b.u16(id);
  b.str(name);
  b.str(encoding == "ros1" ? "ros1msg" : "ros2msg");
  b.u32(0);  // no schema text
  return b.b;
}
std::vector<std::uint8_t> mcap_channel(std::uint16_t id, std::uint16_t schema, const std::string& topic, const std::string& encoding) {
  Bytes b;
  b.u16(id);
  b.u16(schema);
  b.str(topic);
  b.str(encoding);
  b.u32(0);  // empty metadata map
  return b.b;
}

}  // namespace

void write_mcap(const std::string& path, const std::vector<TestTopic>& topics, const std::string& compression,
                const std::string& encoding, int per_chunk, bool indexed) {
  static constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  Bytes out;
  out.raw(kMagic, 8);
  {
    Bytes h;
    h.str("ros2");
    h.str("form-test");
    mcap_record(out, 0x01, h.b);
  }
  std::vector<bool> declared(topics.size(), false);
  const std::vector<Flat> flat = interleave(topics);
  for (std::size_t first = 0; first < flat.size(); first += static_cast<std::size_t>(per_chunk)) {
    Bytes recs;
    std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> index;
    std::uint64_t start = ~0ull, end = 0;
    for (std::size_t i = first; i < std::min(flat.size(), first + per_chunk); ++i) {
      const auto ch = static_cast<std::uint16_t>(flat[i].topic + 1);
      const TestMessage& m = topics[flat[i].topic].messages[flat[i].index];
      if (!declared[flat[i].topic]) {  // schema and channel inside the chunk, as rosbag2 writes them
        mcap_record(recs, 0x03, mcap_schema(ch, topics[flat[i].topic].type, encoding));
        mcap_record(recs, 0x04, mcap_channel(ch, ch, topics[flat[i].topic].name, encoding));
        declared[flat[i].topic] = true;
      }
      index[ch].push_back({m.time_ns, recs.b.size()});
      Bytes msg;
      msg.u16(ch);
      msg.u32(static_cast<std::uint32_t>(flat[i].index));
      msg.u64(m.time_ns);
      msg.u64(m.time_ns);
      msg.raw(m.data);
      mcap_record(recs, 0x05, msg.b);
      start = std::min(start, m.time_ns);
      end = std::max(end, m.time_ns);
    }
    const std::vector<std::uint8_t> packed = compress(compression, recs.b);
    Bytes chunk;
    chunk.u64(start);
    chunk.u64(end);
    chunk.u64(recs.b.size());
    chunk.u32(io::crc32(recs.b.data(), recs.b.size()));
    chunk.str(compression);
    chunk.u64(packed.size());
    chunk.raw(packed);
    mcap_record(out, 0x06, chunk.b);
    if (indexed) {
      for (const auto& [ch, entries] : index) {
        Bytes mi;
        mi.u16(ch);
        mi.u32(static_cast<std::uint32_t>(entries.size() * 16));
        for (const auto& [t, off] : entries) {
          mi.u64(t);
          mi.u64(off);
        }
        mcap_record(out, 0x07, mi.b);
      }
    }
  }
  mcap_record(out, 0x0F, val(std::uint32_t{0}));  // data end, no CRC
  std::uint64_t summary_start = 0;
  if (indexed) {
    summary_start = out.b.size();
    for (std::size_t t = 0; t < topics.size(); ++t)
      mcap_record(out, 0x03, mcap_schema(static_cast<std::uint16_t>(t + 1), topics[t].type, encoding));
    for (std::size_t t = 0; t < topics.size(); ++t)
      mcap_record(out, 0x04, mcap_channel(static_cast<std::uint16_t>(t + 1), static_cast<std::uint16_t>(t + 1), topics[t].name, encoding));
  }
  Bytes footer;
  footer.u64(summary_start);
  footer.u64(0);
  footer.u32(0);
  mcap_record(out, 0x02, footer.b);
  out.raw(kMagic, 8);
  write_bytes(path, out.b);
}

// ---------------------------------------------------------------- ROS 2 sqlite3 bag

void write_ros2_bag(const std::string& dir, const std::vector<TestTopic>& topics, bool zstd_messages) {
  fs::create_directories(dir);
  const std::string db_path = dir + "/bag_0.db3";
  fs::remove(db_path);
  sqlite3* db = nullptr;
  if (sqlite3_open(db_path.c_str(), &db) != SQLITE_OK) throw std::runtime_error("cannot create " + db_path);
  auto exec = [&](const char* sql) {
    if (sqlite3_exec(db, sql, nullptr, nullptr, nullptr) != SQLITE_OK) throw std::runtime_error(sqlite3_errmsg(db));
  };
  exec("PRAGMA synchronous=OFF; BEGIN;");  // one transaction: no fsync per insert
  exec("CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
       "INSERT INTO schema VALUES (3, 'humble');"
       "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,"
       " serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
       "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL,"
       " data BLOB NOT NULL);");
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", -1, &st, nullptr);
  for (std::size_t t = 0; t < topics.size(); ++t) {
    sqlite3_bind_int64(st, 1, static_cast<sqlite3_int64>(t + 1));
    sqlite3_bind_text(st, 2, topics[t].name.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 3, topics[t].type.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_step(st);
    sqlite3_reset(st);
  }
  sqlite3_finalize(st);
  sqlite3_prepare_v2(db, "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)", -1, &st, nullptr);
  std::uint64_t total = 0;
  for (const Flat& f : interleave(topics)) {
    const TestMessage& m = topics[f.topic].messages[f.index];
    const std::vector<std::uint8_t> data = zstd_messages ? compress("zstd", m.data) : m.data;
    sqlite3_bind_int64(st, 1, static_cast<sqlite3_int64>(f.topic + 1));
    sqlite3_bind_int64(st, 2, static_cast<sqlite3_int64>(m.time_ns));
    sqlite3_bind_blob(st, 3, data.data(), static_cast<int>(data.size()), SQLITE_TRANSIENT);
    sqlite3_step(st);
    sqlite3_reset(st);
    ++total;
  }
  sqlite3_finalize(st);
  exec("COMMIT;");
  sqlite3_close(db);

  std::ofstream y(dir + "/metadata.yaml");
  y << "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
    << "  duration:\n    nanoseconds: 0\n  starting_time:\n    nanoseconds_since_epoch: 0\n"
    << "  message_count: " << total << "\n  topics_with_message_count:\n";
  for (const TestTopic& t : topics) {
    y << "    - topic_metadata:\n        name: " << t.name << "\n        type: " << t.type
      << "\n        serialization_format: cdr\n        offered_qos_profiles: \"\"\n      message_count: "
      << t.messages.size() << "\n";
  }
  y << "  compression_format: \"" << (zstd_messages ? "zstd" : "") << "\"\n  compression_mode: \""
    << (zstd_messages ? "MESSAGE" : "") << "\"\n  relative_file_paths:\n    - bag_0.db3\n";
}

}  // namespace form::test
