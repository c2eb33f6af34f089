#pragma once
// Per-point fields of PCD / PLY files: types, which field plays which role, and decoding one
// record (binary or ascii) into a RawCloud.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "form_io/raw_cloud.hpp"

namespace form::io {

enum class FieldType { I8, U8, I16, U16, I32, U32, I64, U64, F32, F64 };

size_t field_size(FieldType type);
bool is_integer(FieldType type);

struct PointField {
  std::string name;
  FieldType type = FieldType::F32;
  int count = 1;      // values per point (PCD COUNT)
  size_t offset = 0;  // byte offset in a binary record
  size_t first = 0;   // index of its first value in an ascii record
};

// Where x, y, z, the ring and the time live among the fields. Time names follow the drivers:
// t / time / stamp / time_offset / timeOffset / timestamp; integers are nanoseconds, floats
// seconds (absolute stamps are recognised later by normalize_times). Rings: ring / row / channel.
struct FieldRoles {
  int x = -1, y = -1, z = -1, ring = -1, time = -1;
  double time_scale = 1.0;  // seconds per stored unit
};

// Throws form::Error (prefixed with `origin`) when x, y or z is missing.
FieldRoles find_roles(const std::vector<PointField>& fields, const std::string& origin);

// Total bytes per binary record; assigns offsets in order.
size_t assign_offsets(std::vector<PointField>& fields);
// Total values per ascii record; assigns value indices in order.
size_t assign_value_indices(std::vector<PointField>& fields);

// Reserves the per-point vectors the roles call for.
void reserve_cloud(RawCloud& cloud, const FieldRoles& roles, size_t n);

// Appends one point from a binary record (`record` holds at least assign_offsets() bytes).
void append_binary_point(RawCloud& cloud, const std::vector<PointField>& fields, const FieldRoles& roles,
                         const std::uint8_t* record, bool big_endian);

// Appends one point from the parsed values of an ascii record.
void append_value_point(RawCloud& cloud, const std::vector<PointField>& fields, const FieldRoles& roles,
                        const std::vector<double>& values);

// One value of type `type` at `p`.
double load_field(const std::uint8_t* p, FieldType type, bool big_endian);

}  // namespace form::io
