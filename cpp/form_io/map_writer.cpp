#include "form_io/map_writer.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>

#include "form/error.hpp"

namespace form::io {

void write_map_ply(const std::string& path, const std::vector<form::MapPoint>& points) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(path + ": cannot write map file");
  out << "ply\nformat binary_little_endian 1.0\ncomment written by form\n"
      << "element vertex " << points.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property int scan\nproperty uchar type\nend_header\n";
  // Little-endian hosts only (x86-64, arm64): the buffer is the in-memory layout.
  std::vector<char> buffer(points.size() * 17);
  char* p = buffer.data();
  for (const form::MapPoint& m : points) {
    const float xyz[3] = {static_cast<float>(m.position.x()), static_cast<float>(m.position.y()),
                          static_cast<float>(m.position.z())};
    const std::int32_t scan = m.scan;
    const std::uint8_t type = static_cast<std::uint8_t>(m.type);
    std::memcpy(p, xyz, 12);
    std::memcpy(p + 12, &scan, 4);
    std::memcpy(p + 16, &type, 1);
    p += 17;
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  if (!out) throw Error(path + ": write failed");
}

}  // namespace form::io
