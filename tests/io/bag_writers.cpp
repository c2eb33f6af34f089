// Test-only writers for synthetic bags (see bag_writers.hpp). Formats follow the ROS bag
// v2.0, CDR and MCAP specifications; nothing here is used by the library.
#include "io/bag_writers.hpp"

#include <bzlib.h>
#include <lz4frame.h>
#include <sqlite3.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>

#include "form_io/mcap_reader.hpp"

namespace fs = std::filesystem;

namespace form::test {
namespace {

// Little-endian byte builder; `align` pads relative to `origin` (CDR).
struct Bytes {
  std::vector<std::uint8_t> b;
  std::size_t origin = 0;
  template <typename T>
  void put(T v) {
    raw(&v, sizeof(T));
  }
  void u8(std::uint8_t v) { put(v); }
  void u16(std::uint16_t v) { put(v); }
  void u32(std::uint32_t v) { put(v); }
  void u64(std::uint64_t v) { put(v); }
  void raw(const void* p, std::size_t n) {
    if (n == 0) return;
    const std::size_t at = b.size();
    b.resize(at + n);
    std::memcpy(b.data() + at, p, n);
  }
  void raw(const std::vector<std::uint8_t>& v) { raw(v.data(), v.size()); }
  void str(const std::string& s) {  // u32 length + bytes (ROS 1, MCAP)
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s.data(), s.size());
  }
  void align(std::size_t n) {
    while ((b.size() - origin) % n != 0) b.push_back(0);
  }
  void cdr_u32(std::uint32_t v) {
    align(4);
    u32(v);
  }
  void cdr_str(const std::string& s) {  // length counts the NUL
    cdr_u32(static_cast<std::uint32_t>(s.size() + 1));
    raw(s.data(), s.size());
    u8(0);
  }
};

template <typename T>
void store(std::vector<std::uint8_t>& data, std::size_t at, T v) {
  std::memcpy(data.data() + at, &v, sizeof(T));
}

Eigen::Vector3f point_at(int grid_row, int col, int rows, int cols) {
  const double elev = (15.0 - 30.0 * grid_row / std::max(1, rows - 1)) * M_PI / 180.0;
  const double az = 2.0 * M_PI * (col + 0.5) / cols;
  const double r = 5.0 + 0.25 * grid_row + 0.01 * col;
  return Eigen::Vector3f(static_cast<float>(r * std::cos(elev) * std::cos(az)),
                         static_cast<float>(r * std::cos(elev) * std::sin(az)), static_cast<float>(r * std::sin(elev)));
}

io::PointField field(const char* name, std::uint32_t offset, std::uint8_t type) { return {name, offset, type, 1}; }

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

io::PointCloud2 Cloud::view() const {
  io::PointCloud2 c;
  c.stamp = stamp();
  c.frame_id = frame_id;
  c.height = height;
  c.width = width;
  c.fields = fields;
  c.is_bigendian = is_bigendian;
  c.point_step = point_step;
  c.row_step = row_step;
  c.data = data.data();
  c.data_size = data.size();
  c.is_dense = is_dense;
  return c;
}

Cloud make_cloud(Layout layout, int rows, int cols, std::uint32_t sec, std::uint32_t nsec, Expected* ex) {
  Cloud c;
  c.sec = sec;
  c.nsec = nsec;
  Expected e;
  const double header = c.stamp();
  std::vector<float> vtime;
  std::vector<double> htime;
  auto add = [&](int g, int col, const Eigen::Vector3f& p) {
    e.xyz.push_back(p);
    e.grid_row.push_back(g);
    e.grid_col.push_back(col);
  };
  if (layout == Layout::Ouster) {
    c.height = static_cast<std::uint32_t>(rows);
    c.width = static_cast<std::uint32_t>(cols);
    c.point_step = 48;
    c.fields = {field("x", 0, io::kFloat32),  field("y", 4, io::kFloat32),       field("z", 8, io::kFloat32),
                field("intensity", 16, io::kFloat32), field("t", 20, io::kUint32), field("reflectivity", 24, io::kUint16),
                field("ring", 26, io::kUint16), field("ambient", 28, io::kUint16), field("range", 32, io::kUint32)};
    c.row_step = c.width * c.point_step;
    c.data.assign(static_cast<std::size_t>(c.row_step) * c.height, 0);
    e.rows = rows;
    e.cols = cols;
    e.stamp = header;
    for (int g = 0; g < rows; ++g) {
      for (int col = 0; col < cols; ++col) {
        const std::size_t at = (static_cast<std::size_t>(g) * cols + col) * 48;
        const bool hit = (g * 5 + col) % 17 != 3;
        const Eigen::Vector3f p = hit ? point_at(g, col, rows, cols) : Eigen::Vector3f::Zero();
        const std::uint32_t t = static_cast<std::uint32_t>(col * (100000000u / cols));
        store(c.data, at, p.x());
        store(c.data, at + 4, p.y());
        store(c.data, at + 8, p.z());
        store(c.data, at + 16, 100.0f);
        store(c.data, at + 20, t);
        store(c.data, at + 26, static_cast<std::uint16_t>(g));
        store(c.data, at + 32, static_cast<std::uint32_t>(p.norm() * 1000));
        add(g, col, p);
        e.time.push_back(t * 1e-9);
      }
    }
  } else if (layout == Layout::Velodyne || layout == Layout::Hesai) {
    const bool velo = layout == Layout::Velodyne;
    c.point_step = velo ? 22 : 48;
    if (velo) {
      c.fields = {field("x", 0, io::kFloat32), field("y", 4, io::kFloat32), field("z", 8, io::kFloat32),
                  field("intensity", 12, io::kFloat32), field("ring", 16, io::kUint16), field("time", 18, io::kFloat32)};
    } else {
      c.fields = {field("x", 0, io::kFloat32), field("y", 4, io::kFloat32), field("z", 8, io::kFloat32),
                  field("intensity", 16, io::kFloat32), field("timestamp", 24, io::kFloat64), field("ring", 32, io::kUint16)};
    }
    for (int col = 0; col < cols; ++col) {
      for (int k = 0; k < rows; ++k) {
        // VLP-16 fires lasers 0,8,1,9,... (ring = elevation order, 0 lowest) within a column.
        const int ring = velo ? (k % 2 == 0 ? k / 2 : rows / 2 + k / 2) : k;
        const int g = rows - 1 - ring;
        const bool dropped = velo ? (g * 7 + col * 3) % 11 == 5 : (g + 2 * col) % 13 == 7;
        if (dropped) continue;
        const Eigen::Vector3f p = point_at(g, col, rows, cols);
        const std::size_t at = c.data.size();
        c.data.resize(at + c.point_step, 0);
        store(c.data, at, p.x());
        store(c.data, at + 4, p.y());
        store(c.data, at + 8, p.z());
        if (velo) {
          const float t = -0.1f + static_cast<float>(col + 1) * (0.1f / static_cast<float>(cols)) + k * 2.304e-6f;
          store(c.data, at + 12, 50.0f);
          store(c.data, at + 16, static_cast<std::uint16_t>(ring));
          store(c.data, at + 18, t);
          vtime.push_back(t);
        } else {
          const double t = header + 5e-5 + col * (0.1 / cols) + k * 1e-6;
          store(c.data, at + 16, 60.0f);
          store(c.data, at + 24, t);
          store(c.data, at + 32, static_cast<std::uint16_t>(ring));
          htime.push_back(t);
        }
        add(g, col, p);
        e.ring.push_back(ring);
      }
    }
    c.width = static_cast<std::uint32_t>(e.xyz.size());
    c.row_step = c.width * c.point_step;
    c.is_dense = true;
    if (velo) {
      const double t0 = *std::min_element(vtime.begin(), vtime.end());
      e.stamp = header + t0;
      for (float t : vtime) e.time.push_back(static_cast<double>(t) - t0);
    } else {
      const double t0 = *std::min_element(htime.begin(), htime.end());
      e.stamp = t0;
      for (double t : htime) e.time.push_back(t - t0);
    }
  } else {
    c.point_step = 16;
    c.fields = {field("x", 0, io::kFloat32), field("y", 4, io::kFloat32), field("z", 8, io::kFloat32)};
    for (int g = 0; g < rows; ++g) {
      for (int col = 0; col < cols; ++col) {
        const Eigen::Vector3f p = point_at(g, col, rows, cols);
        const std::size_t at = c.data.size();
        c.data.resize(at + 16, 0);
        store(c.data, at, p.x());
        store(c.data, at + 4, p.y());
        store(c.data, at + 8, p.z());
        add(g, col, p);
      }
    }
    c.width = static_cast<std::uint32_t>(e.xyz.size());
    c.row_step = c.width * c.point_step;
    e.stamp = header;
  }
  if (ex) *ex = e;
  return c;
}

std::vector<std::uint8_t> encode_ros1(const Cloud& c) {
  Bytes b;
  b.u32(0);  // seq
  b.u32(c.sec);
  b.u32(c.nsec);
  b.str(c.frame_id);
  b.u32(c.height);
  b.u32(c.width);
  b.u32(static_cast<std::uint32_t>(c.fields.size()));
  for (const auto& f : c.fields) {
    b.str(f.name);
    b.u32(f.offset);
    b.u8(f.datatype);
    b.u32(f.count);
  }
  b.u8(c.is_bigendian);
  b.u32(c.point_step);
  b.u32(c.row_step);
  b.u32(static_cast<std::uint32_t>(c.data.size()));
  b.raw(c.data);
  b.u8(c.is_dense);
  return b.b;
}

std::vector<std::uint8_t> encode_cdr(const Cloud& c) {
  Bytes b;
  b.raw("\x00\x01\x00\x00", 4);
  b.origin = 4;
  b.cdr_u32(c.sec);
  b.cdr_u32(c.nsec);
  b.cdr_str(c.frame_id);
  b.cdr_u32(c.height);
  b.cdr_u32(c.width);
  b.cdr_u32(static_cast<std::uint32_t>(c.fields.size()));
  for (const auto& f : c.fields) {
    b.cdr_str(f.name);
    b.cdr_u32(f.offset);
    b.u8(f.datatype);
    b.cdr_u32(f.count);
  }
  b.u8(c.is_bigendian);
  b.cdr_u32(c.point_step);
  b.cdr_u32(c.row_step);
  b.cdr_u32(static_cast<std::uint32_t>(c.data.size()));
  b.raw(c.data);
  b.u8(c.is_dense);
  return b.b;
}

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

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

std::string temp_dir(const std::string& name) {
  const fs::path dir = fs::path(FORM_BINARY_DIR) / "test_tmp" / "bags" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

}  // namespace form::test

namespace form::test {

::testing::AssertionResult same_cloud(const io::RawCloud& got, const Expected& want) {
  if (got.xyz.size() != want.xyz.size())
    return ::testing::AssertionFailure() << got.xyz.size() << " points, expected " << want.xyz.size();
  for (std::size_t i = 0; i < want.xyz.size(); ++i)
    if (got.xyz[i] != want.xyz[i]) return ::testing::AssertionFailure() << "point " << i << " differs";
  if (got.ring != want.ring) return ::testing::AssertionFailure() << "rings differ";
  if (got.time.size() != want.time.size()) return ::testing::AssertionFailure() << "time count differs";
  for (std::size_t i = 0; i < want.time.size(); ++i)
    if (std::abs(got.time[i] - want.time[i]) > 1e-9)
      return ::testing::AssertionFailure() << "time " << i << ": " << got.time[i] << " vs " << want.time[i];
  if (got.rows != want.rows || got.cols != want.cols)
    return ::testing::AssertionFailure() << "grid " << got.rows << "x" << got.cols << " vs " << want.rows << "x" << want.cols;
  if (std::abs(got.stamp - want.stamp) > 1e-9)
    return ::testing::AssertionFailure() << "stamp " << got.stamp << " vs " << want.stamp;
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult same_frame(const io::Frame& got, const Expected& want, bool exact_cells) {
  const Scan& s = got.scan;
  if (std::abs(got.stamp - want.stamp) > 1e-6)
    return ::testing::AssertionFailure() << "stamp " << got.stamp << " vs " << want.stamp;
  int expected_valid = 0;
  for (std::size_t i = 0; i < want.xyz.size(); ++i) {
    if (want.xyz[i].isZero()) continue;
    ++expected_valid;
    const int row = want.grid_row[i];
    if (row >= s.rows) return ::testing::AssertionFailure() << "scan has " << s.rows << " rows";
    int found = -1;
    for (int c = 0; c < s.cols; ++c)
      if (s.is_valid(row, c) && s.at(row, c) == want.xyz[i]) found = c;
    if (found < 0) return ::testing::AssertionFailure() << "point " << i << " not in row " << row;
    if (exact_cells && found != want.grid_col[i])
      return ::testing::AssertionFailure() << "point " << i << " in column " << found << ", expected " << want.grid_col[i];
    if (!want.time.empty()) {
      if (!s.has_times()) return ::testing::AssertionFailure() << "scan has no times";
      const float t = s.times[static_cast<std::size_t>(s.index(row, found))];
      if (std::abs(t - want.time[i]) > 1e-6)
        return ::testing::AssertionFailure() << "point " << i << " time " << t << " vs " << want.time[i];
    }
  }
  if (count_valid(s) != expected_valid)
    return ::testing::AssertionFailure() << count_valid(s) << " valid cells, expected " << expected_valid;
  return ::testing::AssertionSuccess();
}

TestTopic cloud_topic(const std::string& name, Layout layout, int rows, int cols, int n, bool cdr,
                      std::vector<Expected>* expected) {
  TestTopic t;
  t.name = name;
  t.type = cdr ? "sensor_msgs/msg/PointCloud2" : "sensor_msgs/PointCloud2";
  for (int k = 0; k < n; ++k) {
    const std::uint32_t sec = 1700000000u;
    const std::uint32_t nsec = 250000000u + 100000000u * static_cast<std::uint32_t>(k);
    Expected e;
    const Cloud c = make_cloud(layout, rows, cols, sec, nsec, &e);
    // Recorded slightly after the header stamp, as a driver publishes then a recorder logs.
    t.messages.push_back({std::uint64_t{sec} * 1000000000ull + nsec + 120000000ull, cdr ? encode_cdr(c) : encode_ros1(c)});
    if (expected) expected->push_back(e);
  }
  return t;
}

}  // namespace form::test
