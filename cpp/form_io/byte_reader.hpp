#pragma once
// Bounds-checked little/big-endian reading of binary buffers and files. Every
// read checks the remaining length first, so corrupt lengths become a
// form::Error naming the file and offset instead of an out-of-range access.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "form/error.hpp"

namespace form::io {

// Reads a POD value stored with the given byte order.
template <typename T>
T load_value(const std::uint8_t* p, bool big_endian) {
  std::uint8_t bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if (big_endian) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  }
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

// A cursor over a byte buffer it does not own. `what` prefixes error messages.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size, std::string what, bool big_endian = false)
      : data_(data), size_(size), what_(std::move(what)), big_endian_(big_endian) {}

  std::size_t pos() const { return pos_; }
  std::size_t size() const { return size_; }
  std::size_t remaining() const { return size_ - pos_; }
  const std::uint8_t* data() const { return data_; }
  const std::uint8_t* here() const { return data_ + pos_; }
  void set_big_endian(bool big) { big_endian_ = big; }

  void need(std::size_t n, const char* field) const {
    if (n > remaining()) {
      throw Error(what_ + ": truncated " + field + " at offset " + std::to_string(pos_) + " (need " +
                  std::to_string(n) + " bytes, " + std::to_string(remaining()) + " left)");
    }
  }
  void seek(std::size_t pos) {
    if (pos > size_) throw Error(what_ + ": offset " + std::to_string(pos) + " beyond end (" + std::to_string(size_) + ")");
    pos_ = pos;
  }
  void skip(std::size_t n, const char* field = "data") {
    need(n, field);
    pos_ += n;
  }
  // CDR alignment: pads the cursor to a multiple of n relative to `origin`.
  void align(std::size_t n, std::size_t origin) {
    const std::size_t rel = pos_ - origin;
    const std::size_t pad = (n - rel % n) % n;
    skip(pad, "alignment padding");
  }

  template <typename T>
  T read(const char* field) {
    need(sizeof(T), field);
    T v = load_value<T>(data_ + pos_, big_endian_);
    pos_ += sizeof(T);
    return v;
  }
  std::uint8_t u8(const char* f) { return read<std::uint8_t>(f); }
  std::uint16_t u16(const char* f) { return read<std::uint16_t>(f); }
  std::uint32_t u32(const char* f) { return read<std::uint32_t>(f); }
  std::uint64_t u64(const char* f) { return read<std::uint64_t>(f); }
  std::int32_t i32(const char* f) { return read<std::int32_t>(f); }

  // n raw bytes as a view into the buffer.
  std::string_view bytes(std::size_t n, const char* field) {
    need(n, field);
    std::string_view v(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return v;
  }
  // u32 length-prefixed bytes (ROS 1 strings/arrays, MCAP strings).
  std::string_view prefixed32(const char* field) { return bytes(u32(field), field); }

  const std::string& what() const { return what_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  std::string what_;
  bool big_endian_;
};

// Random-access reads from a file with the same bounded-error style.
class BinaryFile {
 public:
  // `name` (default: path) is what error messages and path() call the file.
  explicit BinaryFile(const std::string& path, const std::string& name = "") : path_(name.empty() ? path : name) {
    if (std::filesystem::is_directory(path)) throw Error(path_ + ": is a folder, expected a file");
    in_.open(path, std::ios::binary);
    if (!in_) throw Error(path_ + ": cannot open file");
    in_.seekg(0, std::ios::end);
    size_ = static_cast<std::uint64_t>(in_.tellg());
  }
  const std::string& path() const { return path_; }
  std::uint64_t size() const { return size_; }

  // Reads exactly n bytes at offset, or throws "truncated <what> at offset N".
  void read_at(std::uint64_t offset, std::size_t n, std::vector<std::uint8_t>& out, const char* what) {
    if (offset > size_ || n > size_ - offset) {
      throw Error(path_ + ": truncated " + std::string(what) + " at offset " + std::to_string(offset) + " (need " +
                  std::to_string(n) + " bytes, file has " + std::to_string(offset > size_ ? 0 : size_ - offset) +
                  " left)");
    }
    out.resize(n);
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(offset));
    if (n > 0 && !in_.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(n))) {
      throw Error(path_ + ": read error at offset " + std::to_string(offset));
    }
  }

 private:
  std::string path_;
  std::ifstream in_;
  std::uint64_t size_ = 0;
};

}  // namespace form::io
