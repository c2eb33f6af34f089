#pragma once
// Little-endian byte building for the test writers (test-only).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace form::test {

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

}  // namespace form::test
