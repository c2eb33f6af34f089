#include "form_io/ply_reader.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "form/error.hpp"
#include "form_io/file_utils.hpp"
#include "form_io/point_fields.hpp"

namespace form::io {
namespace {

struct PlyElement {
  std::string name;
  size_t count = 0;
  std::vector<PointField> properties;
  bool has_list = false;
};

FieldType ply_type(const std::string& t, const std::string& path) {
  if (t == "char" || t == "int8") return FieldType::I8;
  if (t == "uchar" || t == "uint8") return FieldType::U8;
  if (t == "short" || t == "int16") return FieldType::I16;
  if (t == "ushort" || t == "uint16") return FieldType::U16;
  if (t == "int" || t == "int32") return FieldType::I32;
  if (t == "uint" || t == "uint32") return FieldType::U32;
  if (t == "float" || t == "float32") return FieldType::F32;
  if (t == "double" || t == "float64") return FieldType::F64;
  throw form::Error(path + ": unsupported PLY property type '" + t + "'");
}

// Splits the next whitespace-separated token off the ascii body.
bool next_token(const char*& p, const char* end, std::string& token) {
  while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) ++p;
  const char* start = p;
  while (p < end && !(*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) ++p;
  token.assign(start, p);
  return start != p;
}

}  // namespace

RawCloud read_ply(const std::string& path) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  size_t pos = 0;
  auto next_line = [&]() {
    size_t end = pos;
    while (end < bytes.size() && bytes[end] != '\n') ++end;
    if (end - pos > 4096) throw form::Error(path + ": not a PLY file (header line too long)");
    std::string line(reinterpret_cast<const char*>(bytes.data() + pos), end - pos);
    pos = end < bytes.size() ? end + 1 : end;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return line;
  };
  if (bytes.size() < 4 || next_line() != "ply") throw form::Error(path + ": not a PLY file (no 'ply' magic line)");
  std::string format;
  std::vector<PlyElement> elements;
  bool header_done = false;
  while (pos < bytes.size()) {
    const std::string line = next_line();
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "end_header") {
      header_done = true;
      break;
    }
    if (key == "format") {
      ss >> format;
    } else if (key == "element") {
      PlyElement e;
      long long count = -1;
      ss >> e.name >> count;
      if (!ss || count < 0 || count > 1000000000LL) throw form::Error(path + ": bad PLY element line '" + line + "'");
      e.count = static_cast<size_t>(count);
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) throw form::Error(path + ": PLY property before any element");
      std::string type, name;
      ss >> type;
      if (type == "list") {
        elements.back().has_list = true;
        continue;
      }
      ss >> name;
      if (!ss) throw form::Error(path + ": bad PLY property line '" + line + "'");
      PointField f;
      f.name = name;
      f.type = ply_type(type, path);
      elements.back().properties.push_back(f);
    } else if (key != "comment" && key != "obj_info" && !key.empty()) {
      throw form::Error(path + ": unexpected PLY header line '" + line.substr(0, 60) + "'");
    }
  }
  if (!header_done) throw form::Error(path + ": PLY header has no end_header");
  const bool ascii = format == "ascii";
  const bool big = format == "binary_big_endian";
  if (!ascii && !big && format != "binary_little_endian") {
    throw form::Error(path + ": unsupported PLY format '" + format + "'");
  }
  auto vertex = std::find_if(elements.begin(), elements.end(), [](const PlyElement& e) { return e.name == "vertex"; });
  if (vertex == elements.end()) throw form::Error(path + ": PLY file has no vertex element");
  if (vertex->has_list) throw form::Error(path + ": PLY vertex element with list properties is not supported");
  std::vector<PointField> fields = vertex->properties;
  const FieldRoles roles = find_roles(fields, path);
  const size_t record = assign_offsets(fields);
  const size_t values_per_point = assign_value_indices(fields);

  RawCloud cloud;
  cloud.origin = path;
  const char* text = reinterpret_cast<const char*>(bytes.data());
  const char* p = text + pos;
  const char* end = text + bytes.size();
  std::string token;
  // Skip the elements stored before the vertices (only fixed-size ones can be skipped).
  for (auto e = elements.begin(); e != vertex; ++e) {
    if (e->has_list) throw form::Error(path + ": PLY element '" + e->name + "' with lists before the vertices is not supported");
    std::vector<PointField> props = e->properties;
    if (ascii) {
      const size_t skip = assign_value_indices(props) * e->count;
      for (size_t k = 0; k < skip; ++k) {
        if (!next_token(p, end, token)) throw form::Error(path + ": truncated PLY element '" + e->name + "'");
      }
    } else {
      const size_t skip = assign_offsets(props) * e->count;
      if (static_cast<size_t>(end - p) < skip) throw form::Error(path + ": truncated PLY element '" + e->name + "'");
      p += skip;
    }
  }
  const size_t n = vertex->count;
  if (ascii) {
    reserve_cloud(cloud, roles, std::min(n, static_cast<size_t>(end - p) / 2));
    std::vector<double> values(values_per_point);
    for (size_t i = 0; i < n; ++i) {
      for (size_t v = 0; v < values_per_point; ++v) {
        if (!next_token(p, end, token)) {
          throw form::Error(path + ": PLY ascii data ends at vertex " + std::to_string(i) + " of " + std::to_string(n));
        }
        char* stop = nullptr;
        values[v] = std::strtod(token.c_str(), &stop);
        if (*stop != '\0') throw form::Error(path + ": bad number '" + token + "' at vertex " + std::to_string(i));
      }
      append_value_point(cloud, fields, roles, values);
    }
  } else {
    const size_t available = static_cast<size_t>(end - p);
    if (available / record < n) {
      throw form::Error(path + ": truncated PLY binary data (" + std::to_string(available) + " bytes, need " +
                        std::to_string(record * n) + " for " + std::to_string(n) + " vertices)");
    }
    reserve_cloud(cloud, roles, n);
    const auto* base = reinterpret_cast<const std::uint8_t*>(p);
    for (size_t i = 0; i < n; ++i) append_binary_point(cloud, fields, roles, base + i * record, big);
  }
  return cloud;
}

}  // namespace form::io
