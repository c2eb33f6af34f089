#include "form_io/pcd_reader.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <vector>

#include "form/error.hpp"
#include "form_io/file_utils.hpp"
#include "form_io/lzf.hpp"
#include "form_io/point_fields.hpp"

namespace form::io {
namespace {

struct PcdHeader {
  std::vector<PointField> fields;
  size_t width = 0, height = 1, points = 0;
  bool has_points = false;
  std::string data;
  size_t data_offset = 0;  // first byte after the DATA line
};

FieldType pcd_type(char type, int size, const std::string& path) {
  if (type == 'F' && size == 4) return FieldType::F32;
  if (type == 'F' && size == 8) return FieldType::F64;
  if (type == 'I' && size == 1) return FieldType::I8;
  if (type == 'I' && size == 2) return FieldType::I16;
  if (type == 'I' && size == 4) return FieldType::I32;
  if (type == 'I' && size == 8) return FieldType::I64;
  if (type == 'U' && size == 1) return FieldType::U8;
  if (type == 'U' && size == 2) return FieldType::U16;
  if (type == 'U' && size == 4) return FieldType::U32;
  if (type == 'U' && size == 8) return FieldType::U64;
  throw form::Error(path + ": unsupported PCD field type " + std::string(1, type) + std::to_string(size));
}

size_t parse_count(const std::string& word, const std::string& path, const char* key) {
  char* end = nullptr;
  const long long v = std::strtoll(word.c_str(), &end, 10);
  if (word.empty() || *end != '\0' || v < 0 || v > 1000000000LL) {
    throw form::Error(path + ": bad PCD " + key + " value '" + word + "'");
  }
  return static_cast<size_t>(v);
}

PcdHeader parse_header(const std::vector<std::uint8_t>& bytes, const std::string& path) {
  PcdHeader h;
  std::vector<std::string> names, types;
  std::vector<int> sizes, counts;
  size_t pos = 0;
  while (pos < bytes.size() && h.data.empty()) {
    size_t end = pos;
    while (end < bytes.size() && bytes[end] != '\n') ++end;
    if (end - pos > 4096) throw form::Error(path + ": not a PCD file (header line too long)");
    std::string line(reinterpret_cast<const char*>(bytes.data() + pos), end - pos);
    pos = end < bytes.size() ? end + 1 : end;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string key, word;
    ss >> key;
    std::vector<std::string> words;
    while (ss >> word) words.push_back(word);
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") names = words;
    else if (key == "SIZE") for (auto& w : words) sizes.push_back(static_cast<int>(parse_count(w, path, "SIZE")));
    else if (key == "TYPE") types = words;
    else if (key == "COUNT") for (auto& w : words) counts.push_back(static_cast<int>(parse_count(w, path, "COUNT")));
    else if (key == "WIDTH" && words.size() == 1) h.width = parse_count(words[0], path, "WIDTH");
    else if (key == "HEIGHT" && words.size() == 1) h.height = parse_count(words[0], path, "HEIGHT");
    else if (key == "POINTS" && words.size() == 1) {
      h.points = parse_count(words[0], path, "POINTS");
      h.has_points = true;
    } else if (key == "DATA" && words.size() == 1) {
      h.data = words[0];
      h.data_offset = pos;
    } else {
      throw form::Error(path + ": not a PCD file (unexpected header line '" + line.substr(0, 60) + "')");
    }
  }
  if (h.data.empty()) throw form::Error(path + ": not a PCD file (no DATA line)");
  if (names.empty()) throw form::Error(path + ": PCD header has no FIELDS");
  if (counts.empty()) counts.assign(names.size(), 1);
  if (sizes.size() != names.size() || types.size() != names.size() || counts.size() != names.size()) {
    throw form::Error(path + ": PCD header FIELDS, SIZE, TYPE and COUNT disagree in length");
  }
  for (size_t i = 0; i < names.size(); ++i) {
    if (types[i].size() != 1) throw form::Error(path + ": bad PCD TYPE '" + types[i] + "'");
    if (counts[i] < 1) throw form::Error(path + ": PCD COUNT must be positive");
    PointField f;
    f.name = names[i];
    f.type = pcd_type(types[i][0], sizes[i], path);
    f.count = counts[i];
    h.fields.push_back(f);
  }
  if (!h.has_points) h.points = h.width * h.height;
  if (h.width * h.height != h.points) {
    throw form::Error(path + ": PCD WIDTH x HEIGHT (" + std::to_string(h.width) + " x " + std::to_string(h.height) +
                      ") differs from POINTS " + std::to_string(h.points));
  }
  return h;
}

void read_ascii(const std::vector<std::uint8_t>& bytes, const PcdHeader& h, const std::vector<PointField>& fields,
                const FieldRoles& roles, size_t values_per_point, RawCloud& cloud, const std::string& path) {
  std::vector<double> values(values_per_point);
  const char* p = reinterpret_cast<const char*>(bytes.data()) + h.data_offset;
  const char* end = reinterpret_cast<const char*>(bytes.data()) + bytes.size();
  std::string token;
  for (size_t i = 0; i < h.points; ++i) {
    for (size_t v = 0; v < values_per_point; ++v) {
      while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) ++p;
      const char* start = p;
      while (p < end && !(*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) ++p;
      if (start == p) {
        throw form::Error(path + ": PCD ascii data ends at point " + std::to_string(i) + " of " + std::to_string(h.points));
      }
      token.assign(start, p);
      char* stop = nullptr;
      values[v] = std::strtod(token.c_str(), &stop);
      if (*stop != '\0') throw form::Error(path + ": bad number '" + token + "' at point " + std::to_string(i));
    }
    append_value_point(cloud, fields, roles, values);
  }
}

}  // namespace

RawCloud read_pcd(const std::string& path) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  const PcdHeader h = parse_header(bytes, path);
  std::vector<PointField> fields = h.fields;
  const FieldRoles roles = find_roles(fields, path);
  RawCloud cloud;
  cloud.origin = path;
  if (h.height > 1) {
    cloud.rows = static_cast<int>(h.height);
    cloud.cols = static_cast<int>(h.width);
  }
  const size_t record = assign_offsets(fields);
  const size_t values = assign_value_indices(fields);
  const size_t payload = bytes.size() - h.data_offset;
  if (h.data == "ascii") {
    reserve_cloud(cloud, roles, std::min(h.points, payload / 2));  // a value takes two characters at least
    read_ascii(bytes, h, fields, roles, values, cloud, path);
  } else if (h.data == "binary") {
    if (payload < record * h.points) {
      throw form::Error(path + ": truncated PCD binary data (" + std::to_string(payload) + " bytes, need " +
                        std::to_string(record * h.points) + " for " + std::to_string(h.points) + " points)");
    }
    reserve_cloud(cloud, roles, h.points);
    const std::uint8_t* base = bytes.data() + h.data_offset;
    for (size_t i = 0; i < h.points; ++i) append_binary_point(cloud, fields, roles, base + i * record, false);
  } else if (h.data == "binary_compressed") {
    if (payload < 8) throw form::Error(path + ": truncated PCD binary_compressed header");
    std::uint32_t packed = 0, unpacked = 0;
    std::memcpy(&packed, bytes.data() + h.data_offset, 4);
    std::memcpy(&unpacked, bytes.data() + h.data_offset + 4, 4);
    if (unpacked != record * h.points) {
      throw form::Error(path + ": PCD binary_compressed size " + std::to_string(unpacked) + " does not match " +
                        std::to_string(h.points) + " points of " + std::to_string(record) + " bytes");
    }
    if (packed > payload - 8) throw form::Error(path + ": truncated PCD binary_compressed data");
    // LZF expands at most ~100x; a larger claim is a corrupt header, not a reason to allocate.
    if (unpacked > 128ull * packed + 64) throw form::Error(path + ": implausible PCD binary_compressed sizes");
    reserve_cloud(cloud, roles, h.points);
    const std::vector<std::uint8_t> raw = lzf_decompress(bytes.data() + h.data_offset + 8, packed, unpacked, path);
    // Compressed PCD stores each field for all points, one field after another: regroup into records.
    std::vector<std::uint8_t> rec(record);
    std::vector<size_t> field_start(fields.size());
    size_t start = 0;
    for (size_t f = 0; f < fields.size(); ++f) {
      field_start[f] = start;
      start += field_size(fields[f].type) * static_cast<size_t>(fields[f].count) * h.points;
    }
    for (size_t i = 0; i < h.points; ++i) {
      for (size_t f = 0; f < fields.size(); ++f) {
        const size_t width = field_size(fields[f].type) * static_cast<size_t>(fields[f].count);
        std::memcpy(rec.data() + fields[f].offset, raw.data() + field_start[f] + i * width, width);
      }
      append_binary_point(cloud, fields, roles, rec.data(), false);
    }
  } else {
    throw form::Error(path + ": unsupported PCD DATA '" + h.data + "' (ascii, binary, binary_compressed)");
  }
  return cloud;
}

}  // namespace form::io
