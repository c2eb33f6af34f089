#include "form_io/point_fields.hpp"

#include <cmath>

#include "form/error.hpp"
#include "form_io/byte_reader.hpp"

namespace form::io {

size_t field_size(FieldType type) {
  switch (type) {
    case FieldType::I8: case FieldType::U8: return 1;
    case FieldType::I16: case FieldType::U16: return 2;
    case FieldType::I32: case FieldType::U32: case FieldType::F32: return 4;
    case FieldType::I64: case FieldType::U64: case FieldType::F64: return 8;
  }
  return 0;
}

bool is_integer(FieldType type) { return type != FieldType::F32 && type != FieldType::F64; }

double load_field(const std::uint8_t* p, FieldType type, bool big_endian) {
  switch (type) {
    case FieldType::I8: return static_cast<double>(load_value<std::int8_t>(p, big_endian));
    case FieldType::U8: return static_cast<double>(load_value<std::uint8_t>(p, big_endian));
    case FieldType::I16: return static_cast<double>(load_value<std::int16_t>(p, big_endian));
    case FieldType::U16: return static_cast<double>(load_value<std::uint16_t>(p, big_endian));
    case FieldType::I32: return static_cast<double>(load_value<std::int32_t>(p, big_endian));
    case FieldType::U32: return static_cast<double>(load_value<std::uint32_t>(p, big_endian));
    case FieldType::I64: return static_cast<double>(load_value<std::int64_t>(p, big_endian));
    case FieldType::U64: return static_cast<double>(load_value<std::uint64_t>(p, big_endian));
    case FieldType::F32: return static_cast<double>(load_value<float>(p, big_endian));
    case FieldType::F64: return load_value<double>(p, big_endian);
  }
  return 0.0;
}

FieldRoles find_roles(const std::vector<PointField>& fields, const std::string& origin) {
  FieldRoles roles;
  int time_rank = 100;  // prefer relative time names over absolute ones when several exist
  for (size_t i = 0; i < fields.size(); ++i) {
    const std::string& n = fields[i].name;
    const int idx = static_cast<int>(i);
    if (n == "x") roles.x = idx;
    else if (n == "y") roles.y = idx;
    else if (n == "z") roles.z = idx;
    else if (roles.ring < 0 && (n == "ring" || n == "row" || n == "channel")) roles.ring = idx;
    else {
      static const char* const names[] = {"t", "time", "time_offset", "timeOffset", "stamp", "timestamp"};
      for (int rank = 0; rank < 6; ++rank) {
        if (n == names[rank] && rank < time_rank) {
          time_rank = rank;
          roles.time = idx;
          roles.time_scale = is_integer(fields[i].type) ? 1e-9 : 1.0;
        }
      }
    }
  }
  if (roles.x < 0 || roles.y < 0 || roles.z < 0) throw form::Error(origin + ": no x, y, z fields");
  return roles;
}

size_t assign_offsets(std::vector<PointField>& fields) {
  size_t offset = 0;
  for (auto& f : fields) {
    f.offset = offset;
    offset += field_size(f.type) * static_cast<size_t>(f.count);
  }
  return offset;
}

size_t assign_value_indices(std::vector<PointField>& fields) {
  size_t first = 0;
  for (auto& f : fields) {
    f.first = first;
    first += static_cast<size_t>(f.count);
  }
  return first;
}

void reserve_cloud(RawCloud& cloud, const FieldRoles& roles, size_t n) {
  cloud.xyz.reserve(n);
  if (roles.ring >= 0) cloud.ring.reserve(n);
  if (roles.time >= 0) cloud.time.reserve(n);
}

namespace {
int ring_value(double v) { return std::isfinite(v) && v >= 0 && v < 1e6 ? static_cast<int>(v) : -1; }
}  // namespace

void append_binary_point(RawCloud& cloud, const std::vector<PointField>& fields, const FieldRoles& roles,
                         const std::uint8_t* record, bool big_endian) {
  auto value = [&](int role) {
    const PointField& f = fields[static_cast<size_t>(role)];
    return load_field(record + f.offset, f.type, big_endian);
  };
  cloud.xyz.emplace_back(static_cast<float>(value(roles.x)), static_cast<float>(value(roles.y)),
                         static_cast<float>(value(roles.z)));
  if (roles.ring >= 0) cloud.ring.push_back(ring_value(value(roles.ring)));
  if (roles.time >= 0) cloud.time.push_back(value(roles.time) * roles.time_scale);
}

void append_value_point(RawCloud& cloud, const std::vector<PointField>& fields, const FieldRoles& roles,
                        const std::vector<double>& values) {
  auto value = [&](int role) { return values[fields[static_cast<size_t>(role)].first]; };
  cloud.xyz.emplace_back(static_cast<float>(value(roles.x)), static_cast<float>(value(roles.y)),
                         static_cast<float>(value(roles.z)));
  if (roles.ring >= 0) cloud.ring.push_back(ring_value(value(roles.ring)));
  if (roles.time >= 0) cloud.time.push_back(value(roles.time) * roles.time_scale);
}

}  // namespace form::io
