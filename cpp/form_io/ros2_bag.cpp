#include "form_io/ros2_bag.hpp"

#include <sqlite3.h>
#include <yaml-cpp/yaml.h>
#include <zstd.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "form/error.hpp"
#include "form_io/decompress.hpp"
#include "form_io/mcap_reader.hpp"

namespace fs = std::filesystem;

namespace form::io {

// ---------------------------------------------------------------- Db3File

struct Db3File::Impl {
  sqlite3* db = nullptr;
  sqlite3_stmt* fetch = nullptr;  // SELECT timestamp, data FROM messages WHERE id = ?
  std::map<std::string, std::int64_t> topic_ids;
  std::vector<BagTopic> topics;
};

namespace {

[[noreturn]] void sql_error(const std::string& path, sqlite3* db, const std::string& doing) {
  throw Error(path + ": sqlite3 " + doing + " failed: " + (db ? sqlite3_errmsg(db) : "out of memory"));
}

// Runs `sql`, calling row(stmt) per result row.
template <typename F>
void query(const std::string& path, sqlite3* db, const char* sql, F&& row, std::int64_t bind = -1) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &st, nullptr) != SQLITE_OK) {
    sqlite3_finalize(st);
    sql_error(path, db, std::string("query '") + sql + "'");
  }
  if (bind >= 0) sqlite3_bind_int64(st, 1, bind);
  int rc;
  while ((rc = sqlite3_step(st)) == SQLITE_ROW) row(st);
  sqlite3_finalize(st);
  if (rc != SQLITE_DONE) sql_error(path, db, std::string("query '") + sql + "'");
}

// sqlite reads missing pages of a cut file as zeros; the header's page count catches it.
void check_not_truncated(const std::string& path, const std::string& name) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[100] = {};
  if (!in.read(reinterpret_cast<char*>(h), sizeof(h))) return;  // sqlite reports short files itself
  if (std::memcmp(h, "SQLite format 3", 16) != 0) return;
  auto be32 = [&](int at) { return (std::uint32_t{h[at]} << 24) | (std::uint32_t{h[at + 1]} << 16) | (std::uint32_t{h[at + 2]} << 8) | h[at + 3]; };
  const std::uint32_t page = h[16] == 0 && h[17] == 1 ? 65536u : (std::uint32_t{h[16]} << 8) | h[17];
  const std::uint32_t pages = be32(28);
  if (pages == 0 || be32(24) != be32(92) || fs::exists(path + "-wal")) return;  // size field not valid
  const std::uint64_t want = std::uint64_t{pages} * page, have = fs::file_size(path);
  if (have < want) {
    throw Error(name + ": truncated sqlite3 file (" + std::to_string(have) + " bytes, header says " + std::to_string(pages) +
                " pages of " + std::to_string(page) + " = " + std::to_string(want) + ")");
  }
}

std::string column_text(sqlite3_stmt* st, int i) {
  const unsigned char* t = sqlite3_column_text(st, i);
  return t ? reinterpret_cast<const char*>(t) : "";
}

}  // namespace

Db3File::Db3File(const std::string& path, const std::string& name)
    : path_(name.empty() ? path : name), impl_(std::make_unique<Impl>()) {
  if (!fs::is_regular_file(path)) throw Error(path_ + ": no such file");
  check_not_truncated(path, path_);
  if (sqlite3_open_v2(path.c_str(), &impl_->db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string msg = impl_->db ? sqlite3_errmsg(impl_->db) : "out of memory";
    sqlite3_close(impl_->db);
    impl_->db = nullptr;
    throw Error(path_ + ": cannot open as sqlite3: " + msg);
  }
  try {
    std::map<std::int64_t, BagTopic> by_id;
    query(path_, impl_->db, "SELECT id, name, type FROM topics", [&](sqlite3_stmt* st) {
      BagTopic t;
      t.name = column_text(st, 1);
      t.type = column_text(st, 2);
      by_id[sqlite3_column_int64(st, 0)] = t;
    });
    query(path_, impl_->db, "SELECT topic_id, COUNT(*) FROM messages GROUP BY topic_id", [&](sqlite3_stmt* st) {
      const auto it = by_id.find(sqlite3_column_int64(st, 0));
      if (it != by_id.end()) it->second.count = static_cast<std::uint64_t>(sqlite3_column_int64(st, 1));
    });
    for (auto& [id, t] : by_id) {
      impl_->topic_ids[t.name] = id;
      impl_->topics.push_back(t);
    }
    if (sqlite3_prepare_v2(impl_->db, "SELECT timestamp, data FROM messages WHERE id = ?", -1, &impl_->fetch, nullptr) !=
        SQLITE_OK) {
      sql_error(path_, impl_->db, "prepare");
    }
  } catch (...) {
    sqlite3_finalize(impl_->fetch);
    sqlite3_close(impl_->db);
    throw;
  }
}

Db3File::~Db3File() {
  sqlite3_finalize(impl_->fetch);
  sqlite3_close(impl_->db);
}

std::vector<BagTopic> Db3File::topics() const { return impl_->topics; }

void Db3File::select(const std::string& topic) {
  ids_.clear();
  cursor_ = 0;
  const auto it = impl_->topic_ids.find(topic);
  if (it == impl_->topic_ids.end()) return;
  // Ids first (small), payloads one at a time in next(): memory stays one message.
  query(path_, impl_->db, "SELECT id FROM messages WHERE topic_id = ? ORDER BY timestamp, id",
        [&](sqlite3_stmt* st) { ids_.push_back(sqlite3_column_int64(st, 0)); }, it->second);
}

bool Db3File::next(BagMessage& message) {
  if (cursor_ >= ids_.size()) return false;
  message.origin = path_ + " message " + std::to_string(cursor_);
  sqlite3_stmt* st = impl_->fetch;
  sqlite3_reset(st);
  sqlite3_bind_int64(st, 1, ids_[cursor_]);
  ++cursor_;
  if (sqlite3_step(st) != SQLITE_ROW) sql_error(path_, impl_->db, "reading " + message.origin);
  message.time_ns = static_cast<std::uint64_t>(sqlite3_column_int64(st, 0));
  const void* blob = sqlite3_column_blob(st, 1);
  const int n = sqlite3_column_bytes(st, 1);
  const auto* p = static_cast<const std::uint8_t*>(blob);
  buffer_.assign(p, p + (blob ? n : 0));
  message.data = buffer_.data();
  message.size = buffer_.size();
  message.encoding = MessageEncoding::Cdr;
  return true;
}

// ---------------------------------------------------------------- Ros2Bag

struct Ros2Bag::Part {
  std::unique_ptr<Db3File> db3;
  std::unique_ptr<McapReader> mcap;
  fs::path temp;  // inflated copy of a file-compressed storage file, removed with the part
  ~Part() {
    db3.reset();
    mcap.reset();
    std::error_code ec;
    if (!temp.empty()) fs::remove(temp, ec);
  }
  std::vector<BagTopic> topics() const { return db3 ? db3->topics() : mcap->topics(); }
  void select(const std::string& t) { db3 ? db3->select(t) : mcap->select(t); }
  bool next(BagMessage& m) { return db3 ? db3->next(m) : mcap->next(m); }
  std::size_t count() const { return db3 ? db3->selected_count() : mcap->selected_count(); }
};

namespace {

// compression_mode: file stores each storage file as one zstd stream (NAME.db3.zstd);
// sqlite needs a real file, so it is inflated into the temp folder, streaming.
void inflate_zstd_file(const fs::path& from, const fs::path& to) {
  std::ifstream in(from, std::ios::binary);
  if (!in) throw Error(from.string() + ": cannot open file");
  std::ofstream out(to, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(to.string() + ": cannot create the decompressed copy of " + from.string());
  std::unique_ptr<ZSTD_DStream, decltype(&ZSTD_freeDStream)> z(ZSTD_createDStream(), ZSTD_freeDStream);
  ZSTD_initDStream(z.get());
  std::vector<char> ibuf(ZSTD_DStreamInSize()), obuf(ZSTD_DStreamOutSize());
  std::size_t last = 1;  // 0 once a frame is complete
  bool any = false;
  while (in) {
    in.read(ibuf.data(), static_cast<std::streamsize>(ibuf.size()));
    ZSTD_inBuffer input{ibuf.data(), static_cast<std::size_t>(in.gcount()), 0};
    any = any || input.size > 0;
    while (input.pos < input.size) {
      ZSTD_outBuffer output{obuf.data(), obuf.size(), 0};
      last = ZSTD_decompressStream(z.get(), &output, &input);
      if (ZSTD_isError(last)) throw Error(from.string() + ": corrupt zstd data (" + ZSTD_getErrorName(last) + ")");
      out.write(obuf.data(), static_cast<std::streamsize>(output.pos));
    }
  }
  if (!any || last != 0) throw Error(from.string() + ": truncated zstd stream");
  if (!out.flush()) throw Error(to.string() + ": write failed (disk full?)");
}

std::unique_ptr<Ros2Bag::Part> open_part(const fs::path& file) {
  auto part = std::make_unique<Ros2Bag::Part>();
  fs::path storage = file;
  if (file.extension() == ".zstd") {
    if (!fs::is_regular_file(file)) throw Error(file.string() + ": no such file");
    storage = file.stem();  // e.g. bag_0.db3
    part->temp = fs::temp_directory_path() /
                 ("form-" + std::to_string(reinterpret_cast<std::uintptr_t>(part.get())) + "-" + storage.filename().string());
    inflate_zstd_file(file, part->temp);
    storage = part->temp;
  }
  const std::string ext = storage.extension().string();
  if (ext == ".db3") part->db3 = std::make_unique<Db3File>(storage.string(), file.string());
  else if (ext == ".mcap") part->mcap = std::make_unique<McapReader>(storage.string(), file.string());
  else throw Error(file.string() + ": unknown ROS 2 storage file (expected .db3, .mcap or either + .zstd)");
  return part;
}

}  // namespace

Ros2Bag::Ros2Bag(const std::string& path) : path_(path) {
  fs::path p(path);
  std::vector<fs::path> files;
  fs::path yaml;
  if (fs::is_directory(p)) {
    if (fs::exists(p / "metadata.yaml")) yaml = p / "metadata.yaml";
    else {
      for (const auto& e : fs::directory_iterator(p))
        if (e.path().extension() == ".db3" || e.path().extension() == ".mcap") files.push_back(e.path());
      std::sort(files.begin(), files.end());
      if (files.empty()) throw Error(path + ": not a ROS 2 bag (no metadata.yaml, .db3 or .mcap files)");
    }
  } else if (p.extension() == ".yaml") {
    yaml = p;
  } else if (fs::is_regular_file(p)) {
    files.push_back(p);
  } else {
    throw Error(path + ": no such file or folder");
  }
  if (!yaml.empty()) {
    const std::string where = yaml.string();
    try {
      const YAML::Node root = YAML::LoadFile(where);
      const YAML::Node info = root["rosbag2_bagfile_information"];
      if (!info) throw Error(where + ": no rosbag2_bagfile_information section");
      const std::string mode = info["compression_mode"] ? info["compression_mode"].as<std::string>() : "";
      const std::string format = info["compression_format"] ? info["compression_format"].as<std::string>() : "";
      if (!mode.empty() && mode != "NONE") {
        if (format != "zstd") throw Error(where + ": unsupported compression_format '" + format + "'");
        if (mode == "MESSAGE" || mode == "message") zstd_messages_ = true;
        else if (mode != "FILE" && mode != "file") throw Error(where + ": unsupported compression_mode '" + mode + "'");
      }
      const YAML::Node rel = info["relative_file_paths"];
      if (!rel || !rel.IsSequence() || rel.size() == 0) throw Error(where + ": no relative_file_paths");
      for (const YAML::Node& f : rel) files.push_back(yaml.parent_path() / f.as<std::string>());
    } catch (const YAML::Exception& e) {
      throw Error(where + ": bad metadata.yaml: " + e.what());
    }
  }
  for (const fs::path& f : files) parts_.push_back(open_part(f));
}

Ros2Bag::~Ros2Bag() = default;

std::vector<BagTopic> Ros2Bag::topics() const {
  std::map<std::string, BagTopic> by_name;
  for (const auto& part : parts_) {
    for (const BagTopic& t : part->topics()) {
      BagTopic& m = by_name[t.name];
      m.name = t.name;
      if (m.type.empty()) m.type = t.type;
      m.count += t.count;
    }
  }
  std::vector<BagTopic> out;
  for (auto& [n, t] : by_name) out.push_back(t);
  return out;
}

void Ros2Bag::select(const std::string& topic) {
  for (auto& part : parts_) part->select(topic);
  part_ = 0;
}

std::size_t Ros2Bag::selected_count() const {
  std::size_t n = 0;
  for (const auto& part : parts_) n += part->count();
  return n;
}

bool Ros2Bag::next(BagMessage& message) {
  while (part_ < parts_.size()) {
    if (parts_[part_]->next(message)) {
      if (zstd_messages_) {
        const unsigned long long n = ZSTD_getFrameContentSize(message.data, message.size);
        if (n == ZSTD_CONTENTSIZE_ERROR || n == ZSTD_CONTENTSIZE_UNKNOWN) {
          throw Error(message.origin + ": not a zstd frame with a known size (compression_mode message)");
        }
        inflated_ = decompress(Codec::Zstd, message.data, message.size, static_cast<std::size_t>(n), message.origin);
        message.data = inflated_.data();
        message.size = inflated_.size();
      }
      return true;
    }
    ++part_;
  }
  return false;
}

}  // namespace form::io
