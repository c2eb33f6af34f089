#include "form_eval/report_html_map.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "form/error.hpp"

namespace form::eval {
namespace {

// Byte size of a PLY scalar type name (both the classic and the sized spellings).
std::size_t type_size(const std::string& t) {
  static const std::map<std::string, std::size_t> kSizes = {
      {"char", 1},  {"uchar", 1},  {"int8", 1},   {"uint8", 1},   {"short", 2},  {"ushort", 2},
      {"int16", 2}, {"uint16", 2}, {"int", 4},    {"uint", 4},    {"int32", 4},  {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  const auto it = kSizes.find(t);
  return it == kSizes.end() ? 0 : it->second;
}

template <class T>
double load(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));  // little-endian host, as the writer assumes
  return static_cast<double>(v);
}

double read_scalar(const char* p, const std::string& t) {
  if (t == "float" || t == "float32") return load<float>(p);
  if (t == "double" || t == "float64") return load<double>(p);
  if (t == "char" || t == "int8") return load<std::int8_t>(p);
  if (t == "uchar" || t == "uint8") return load<std::uint8_t>(p);
  if (t == "short" || t == "int16") return load<std::int16_t>(p);
  if (t == "ushort" || t == "uint16") return load<std::uint16_t>(p);
  if (t == "int" || t == "int32") return load<std::int32_t>(p);
  return load<std::uint32_t>(p);
}

struct Property {
  std::string name, type;
  std::size_t offset = 0;
};

}  // namespace

std::vector<form::MapPoint> read_map_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open map file");
  std::string line;
  if (!std::getline(in, line) || line != "ply") throw Error(path + ": not a PLY file (no 'ply' first line)");
  std::vector<Property> props;
  std::size_t count = 0, stride = 0;
  bool in_vertex = false, seen_vertex = false, format_ok = false;
  while (true) {
    if (!std::getline(in, line)) throw Error(path + ": PLY header has no end_header");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "end_header") break;
    if (key == "format") {
      std::string fmt;
      words >> fmt;
      if (fmt != "binary_little_endian") throw Error(path + ": map PLY must be binary_little_endian, not '" + fmt + "'");
      format_ok = true;
    } else if (key == "element") {
      std::string name;
      words >> name;
      if (seen_vertex) break;  // later elements are not needed
      if (name != "vertex") throw Error(path + ": PLY element '" + name + "' before the vertices is not supported");
      if (!(words >> count)) throw Error(path + ": bad vertex count in '" + line + "'");
      in_vertex = seen_vertex = true;
    } else if (key == "property" && in_vertex) {
      Property p;
      words >> p.type >> p.name;
      if (p.type == "list") throw Error(path + ": list properties in the vertex element are not supported");
      const std::size_t size = type_size(p.type);
      if (size == 0) throw Error(path + ": unknown PLY type '" + p.type + "'");
      p.offset = stride;
      stride += size;
      props.push_back(p);
    }
  }
  if (!format_ok) throw Error(path + ": PLY header has no format line");
  // Finish the header when we stopped at a later element.
  while (line != "end_header" && std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
  }
  const Property *x = nullptr, *y = nullptr, *z = nullptr, *scan = nullptr, *type = nullptr;
  for (const Property& p : props) {
    if (p.name == "x") x = &p;
    if (p.name == "y") y = &p;
    if (p.name == "z") z = &p;
    if (p.name == "scan") scan = &p;
    if (p.name == "type") type = &p;
  }
  if (!x || !y || !z) throw Error(path + ": PLY vertices have no x, y, z");
  std::vector<char> buffer(count * stride);
  in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  if (static_cast<std::size_t>(in.gcount()) != buffer.size()) {
    throw Error(path + ": PLY file is cut short (" + std::to_string(count) + " vertices announced)");
  }
  std::vector<form::MapPoint> points(count);
  for (std::size_t i = 0; i < count; ++i) {
    const char* row = buffer.data() + i * stride;
    form::MapPoint& m = points[i];
    m.position = {read_scalar(row + x->offset, x->type), read_scalar(row + y->offset, y->type),
                  read_scalar(row + z->offset, z->type)};
    if (scan) m.scan = static_cast<int>(read_scalar(row + scan->offset, scan->type));
    if (type) m.type = read_scalar(row + type->offset, type->type) == 1.0 ? FeatureType::Point : FeatureType::Planar;
  }
  return points;
}

std::vector<form::MapPoint> subsample(const std::vector<form::MapPoint>& points, std::size_t max_points) {
  if (max_points == 0 || points.size() <= max_points) return points;
  const std::size_t k = (points.size() + max_points - 1) / max_points;
  std::vector<form::MapPoint> out;
  out.reserve(points.size() / k + 1);
  for (std::size_t i = 0; i < points.size(); i += k) out.push_back(points[i]);
  return out;
}

}  // namespace form::eval
