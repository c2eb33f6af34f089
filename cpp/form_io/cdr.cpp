#include "form_io/cdr.hpp"

#include "form/error.hpp"
#include "form_io/byte_reader.hpp"

namespace form::io {
namespace {

// Reads CDR primitives with alignment relative to the byte after the encapsulation header.
class CdrReader {
 public:
  CdrReader(ByteReader& r, std::size_t origin) : r_(r), origin_(origin) {}
  std::uint8_t u8(const char* f) { return r_.u8(f); }
  std::uint32_t u32(const char* f) {
    r_.align(4, origin_);
    return r_.u32(f);
  }
  std::int32_t i32(const char* f) {
    r_.align(4, origin_);
    return r_.i32(f);
  }
  std::string string(const char* f) {
    const std::uint32_t n = u32(f);
    std::string_view s = r_.bytes(n, f);
    if (!s.empty() && s.back() == '\0') s.remove_suffix(1);  // CDR counts the NUL
    return std::string(s);
  }
  ByteReader& raw() { return r_; }

 private:
  ByteReader& r_;
  std::size_t origin_;
};

}  // namespace

PointCloud2 decode_cdr_pointcloud2(const std::uint8_t* buffer, std::size_t size, const std::string& origin) {
  ByteReader r(buffer, size, origin + ": CDR PointCloud2");
  r.need(4, "CDR encapsulation header");
  const std::uint8_t kind = buffer[1];
  if (buffer[0] != 0 || (kind != 0 && kind != 1)) {
    throw Error(r.what() + ": unsupported CDR encapsulation " + std::to_string(buffer[0]) + "," + std::to_string(kind) +
                " (expected plain CDR 0,0 or 0,1)");
  }
  r.skip(4);
  r.set_big_endian(kind == 0);
  CdrReader c(r, 4);
  PointCloud2 m;
  const std::int32_t sec = c.i32("header.stamp.sec");
  const std::uint32_t nsec = c.u32("header.stamp.nanosec");
  m.stamp = sec + nsec * 1e-9;
  m.frame_id = c.string("header.frame_id");
  m.height = c.u32("height");
  m.width = c.u32("width");
  const std::uint32_t n_fields = c.u32("fields length");
  if (n_fields > r.remaining() / 13) throw Error(r.what() + ": field count " + std::to_string(n_fields) + " exceeds message");
  m.fields.resize(n_fields);
  for (Pc2Field& f : m.fields) {
    f.name = c.string("field name");
    f.offset = c.u32("field offset");
    f.datatype = c.u8("field datatype");
    f.count = c.u32("field count");
  }
  m.is_bigendian = c.u8("is_bigendian") != 0;
  m.point_step = c.u32("point_step");
  m.row_step = c.u32("row_step");
  const std::uint32_t n_data = c.u32("data length");
  m.data = r.here();
  m.data_size = n_data;
  r.skip(n_data, "data");
  m.is_dense = c.u8("is_dense") != 0;
  return m;
}

}  // namespace form::io
