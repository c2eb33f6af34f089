#include "form_io/pointcloud2.hpp"

#include <cmath>
#include <limits>

#include "form/error.hpp"
#include "form_io/byte_reader.hpp"

namespace form::io {
namespace {

constexpr int kMaxRing = 4096;          // no spinning LiDAR has this many scanlines
constexpr double kAbsoluteTime = 100.0;  // a per-point time above this [s] is a wall-clock stamp
constexpr double kNanosecondStamp = 1e14;  // ...and above this it is in ns (Livox-style)

double read_number(const std::uint8_t* p, std::uint8_t type, bool big) {
  switch (type) {
    case kInt8: return static_cast<double>(static_cast<std::int8_t>(*p));
    case kUint8: return static_cast<double>(*p);
    case kInt16: return static_cast<double>(load_value<std::int16_t>(p, big));
    case kUint16: return static_cast<double>(load_value<std::uint16_t>(p, big));
    case kInt32: return static_cast<double>(load_value<std::int32_t>(p, big));
    case kUint32: return static_cast<double>(load_value<std::uint32_t>(p, big));
    case kFloat32: return static_cast<double>(load_value<float>(p, big));
    case kFloat64: return load_value<double>(p, big);
    default: return 0.0;
  }
}

// Finds the first field named in `names`; checks it fits inside one point.
const Pc2Field* find_field(const PointCloud2& c, std::initializer_list<const char*> names, const std::string& origin) {
  for (const char* name : names) {
    for (const Pc2Field& f : c.fields) {
      if (f.name != name) continue;
      const std::size_t size = point_field_size(f.datatype);
      if (size == 0) {
        throw Error(origin + ": field " + f.name + " has unknown datatype " + std::to_string(f.datatype));
      }
      if (std::uint64_t{f.offset} + size > c.point_step) {
        throw Error(origin + ": field " + f.name + " at offset " + std::to_string(f.offset) +
                    " does not fit in point_step " + std::to_string(c.point_step));
      }
      return &f;
    }
  }
  return nullptr;
}

std::string field_list(const PointCloud2& c) {
  std::string s;
  for (const Pc2Field& f : c.fields) s += (s.empty() ? "" : ",") + f.name;
  return s.empty() ? "none" : s;
}

}  // namespace

std::size_t point_field_size(std::uint8_t datatype) {
  switch (datatype) {
    case kInt8: case kUint8: return 1;
    case kInt16: case kUint16: return 2;
    case kInt32: case kUint32: case kFloat32: return 4;
    case kFloat64: return 8;
    default: return 0;
  }
}

PointCloud2 decode_ros1_pointcloud2(const std::uint8_t* buffer, std::size_t size, const std::string& origin) {
  ByteReader r(buffer, size, origin + ": PointCloud2");
  PointCloud2 c;
  r.u32("header.seq");
  const std::uint32_t sec = r.u32("header.stamp");
  const std::uint32_t nsec = r.u32("header.stamp");
  c.stamp = sec + nsec * 1e-9;
  c.frame_id = std::string(r.prefixed32("header.frame_id"));
  c.height = r.u32("height");
  c.width = r.u32("width");
  const std::uint32_t n_fields = r.u32("fields length");
  if (n_fields > r.remaining() / 13) throw Error(r.what() + ": field count " + std::to_string(n_fields) + " exceeds message");
  c.fields.resize(n_fields);
  for (Pc2Field& f : c.fields) {
    f.name = std::string(r.prefixed32("field name"));
    f.offset = r.u32("field offset");
    f.datatype = r.u8("field datatype");
    f.count = r.u32("field count");
  }
  c.is_bigendian = r.u8("is_bigendian") != 0;
  c.point_step = r.u32("point_step");
  c.row_step = r.u32("row_step");
  const std::uint32_t n_data = r.u32("data length");
  c.data = r.here();
  c.data_size = n_data;
  r.skip(n_data, "data");
  c.is_dense = r.u8("is_dense") != 0;
  return c;
}

RawCloud to_raw_cloud(const PointCloud2& c, const std::string& origin) {
  RawCloud out;
  out.origin = origin;
  out.stamp = c.stamp;
  const std::uint64_t n = std::uint64_t{c.height} * c.width;
  if (n == 0) return out;
  if (c.point_step == 0) throw Error(origin + ": point_step is 0 for " + std::to_string(n) + " points");
  const Pc2Field* fx = find_field(c, {"x"}, origin);
  const Pc2Field* fy = find_field(c, {"y"}, origin);
  const Pc2Field* fz = find_field(c, {"z"}, origin);
  for (const Pc2Field* f : {fx, fy, fz}) {
    if (f == nullptr) throw Error(origin + ": PointCloud2 has no x/y/z field (fields: " + field_list(c) + ")");
    if (f->datatype != kFloat32 && f->datatype != kFloat64) {
      throw Error(origin + ": field " + f->name + " must be float32 or float64, got datatype " +
                  std::to_string(f->datatype));
    }
  }
  const Pc2Field* fring = find_field(c, {"ring", "row", "channel"}, origin);
  const Pc2Field* ftime = find_field(c, {"t", "time", "timestamp", "time_offset", "timeOffset"}, origin);

  const std::uint64_t packed_row = std::uint64_t{c.width} * c.point_step;
  const std::uint64_t row_step = (c.row_step == 0 && c.height == 1) ? packed_row : c.row_step;
  if (row_step < packed_row) {
    throw Error(origin + ": row_step " + std::to_string(c.row_step) + " < width*point_step " + std::to_string(packed_row));
  }
  // (height - 1) * row_step + packed_row <= data_size, tested without overflowing.
  const bool fits = packed_row <= c.data_size &&
                    (c.height == 1 || (c.height - 1) <= (c.data_size - packed_row) / row_step);
  if (!fits) {
    const double needed = (c.height - 1.0) * static_cast<double>(row_step) + static_cast<double>(packed_row);
    throw Error(origin + ": data holds " + std::to_string(c.data_size) + " bytes, " + std::to_string(c.height) + "x" +
                std::to_string(c.width) + " points need " + std::to_string(static_cast<std::uint64_t>(needed)));
  }

  const bool organized = c.height > 1;
  if (organized) {  // the grid itself is the scan: organize() reads it row-major
    out.rows = static_cast<int>(c.height);
    out.cols = static_cast<int>(c.width);
    fring = nullptr;
  }
  out.xyz.resize(n);
  if (fring) out.ring.resize(n);
  if (ftime) out.time.resize(n);
  const bool big = c.is_bigendian;
  std::size_t i = 0;
  for (std::uint32_t row = 0; row < c.height; ++row) {
    const std::uint8_t* line = c.data + row * row_step;
    for (std::uint32_t col = 0; col < c.width; ++col, ++i) {
      const std::uint8_t* p = line + std::uint64_t{col} * c.point_step;
      out.xyz[i] = Eigen::Vector3f(static_cast<float>(read_number(p + fx->offset, fx->datatype, big)),
                                   static_cast<float>(read_number(p + fy->offset, fy->datatype, big)),
                                   static_cast<float>(read_number(p + fz->offset, fz->datatype, big)));
      if (fring) {
        const double ring = read_number(p + fring->offset, fring->datatype, big);
        if (!(ring >= 0.0 && ring < kMaxRing)) {
          throw Error(origin + ": point " + std::to_string(i) + " has " + fring->name + " " + std::to_string(ring) +
                      " outside [0, " + std::to_string(kMaxRing) + ")");
        }
        out.ring[i] = static_cast<int>(ring);
      }
      if (ftime) {
        double t = read_number(p + ftime->offset, ftime->datatype, big);
        if (ftime->datatype != kFloat32 && ftime->datatype != kFloat64) t *= 1e-9;  // integer fields: ns
        out.time[i] = t;
      }
    }
  }

  if (ftime) {
    double t_min = std::numeric_limits<double>::infinity();
    for (double t : out.time) {
      if (std::isfinite(t) && t < t_min) t_min = t;
    }
    if (!std::isfinite(t_min)) {
      out.time.clear();  // no usable time: let organize() fall back to azimuth
      return out;
    }
    double scale = 1.0;
    if (t_min > kNanosecondStamp) scale = 1e-9;
    // Absolute stamps or times before the header stamp: the earliest point starts the sweep.
    const bool shift = t_min * scale > kAbsoluteTime || t_min < 0.0;
    if (shift) out.stamp = t_min * scale > kAbsoluteTime ? t_min * scale : c.stamp + t_min;
    for (double& t : out.time) {
      if (!std::isfinite(t)) t = 0.0;
      else if (shift) t = (t - t_min) * scale;
    }
  }
  return out;
}

}  // namespace form::io
