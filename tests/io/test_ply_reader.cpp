// PLY files written here (ascii, little and big endian) read back exactly; corrupt ones fail
// naming the file.
#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "form/error.hpp"
#include "form_io/ply_reader.hpp"
#include "form_io/scan_source.hpp"
#include "io_test_utils.hpp"

namespace {

struct Vertex {
  float x, y, z;
  std::uint16_t ring;
  double time;
};

std::vector<Vertex> sample(int n) {
  std::vector<Vertex> v;
  for (int i = 0; i < n; ++i) {
    const float a = 0.05f * static_cast<float>(i);
    v.push_back({4.0f * std::cos(a), 4.0f * std::sin(a), 0.5f - 0.002f * static_cast<float>(i),
                 static_cast<std::uint16_t>(i % 3), 1e-4 * i});
  }
  return v;
}

template <typename T>
void put(std::vector<std::uint8_t>& out, T value, bool big) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if (big) std::reverse(b, b + sizeof(T));
  out.insert(out.end(), b, b + sizeof(T));
}

// A "camera" element before the vertices and a face list after them, as real files have.
void write_ply(const std::string& path, const std::vector<Vertex>& v, const std::string& format) {
  std::ostringstream h;
  h << "ply\nformat " << format << " 1.0\ncomment written by the form tests\n"
    << "element camera 1\nproperty float view_x\nproperty uchar id\n"
    << "element vertex " << v.size() << "\nproperty float x\nproperty float y\nproperty float z\n"
    << "property ushort ring\nproperty double time\n"
    << "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string header = h.str();
  std::vector<std::uint8_t> bytes(header.begin(), header.end());
  if (format == "ascii") {
    std::ostringstream s;
    s.precision(17);
    s << "0.5 7\n";
    for (const Vertex& p : v) s << p.x << " " << p.y << " " << p.z << " " << p.ring << " " << p.time << "\n";
    s << "3 0 1 2\n";
    const std::string body = s.str();
    bytes.insert(bytes.end(), body.begin(), body.end());
  } else {
    const bool big = format == "binary_big_endian";
    put(bytes, 0.5f, big);
    put(bytes, std::uint8_t{7}, big);
    for (const Vertex& p : v) {
      put(bytes, p.x, big);
      put(bytes, p.y, big);
      put(bytes, p.z, big);
      put(bytes, p.ring, big);
      put(bytes, p.time, big);
    }
    put(bytes, std::uint8_t{3}, big);
    for (int k = 0; k < 3; ++k) put(bytes, k, big);
  }
  form_test::write_bytes(path, bytes);
}

TEST(PlyReader, EveryFormatReadsBackExactly) {
  const form_test::TempDir dir("ply");
  const std::vector<Vertex> v = sample(250);
  for (const std::string format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    SCOPED_TRACE(format);
    const std::string path = dir.path + "/" + format + ".ply";
    write_ply(path, v, format);
    EXPECT_EQ(form::io::detect_format(path), "ply");
    const form::io::RawCloud cloud = form::io::read_ply(path);
    ASSERT_EQ(cloud.xyz.size(), v.size());
    ASSERT_EQ(cloud.ring.size(), v.size());
    ASSERT_EQ(cloud.time.size(), v.size());
    for (size_t i = 0; i < v.size(); ++i) {
      ASSERT_EQ(cloud.xyz[i], Eigen::Vector3f(v[i].x, v[i].y, v[i].z)) << i;
      ASSERT_EQ(cloud.ring[i], v[i].ring);
      ASSERT_DOUBLE_EQ(cloud.time[i], v[i].time);
    }
  }
}

TEST(PlyReader, FolderBecomesScans) {
  const form_test::TempDir dir("ply_folder");
  for (int i = 0; i < 3; ++i) write_ply(dir.path + "/" + std::to_string(i) + ".ply", sample(300), "binary_little_endian");
  form::io::SourceOptions options;
  options.rate_hz = 20.0;
  auto source = form::io::open_source(dir.path, options);
  int n = 0;
  while (auto f = source->next()) {
    EXPECT_EQ(f->scan.rows, 3);
    EXPECT_EQ(f->scan.cols, 100);  // 300 points, 3 rings, all present: rank in ring
    EXPECT_NEAR(f->stamp, 0.05 * n, 1e-12);
    ++n;
  }
  EXPECT_EQ(n, 3);
  EXPECT_NE(source->description().find("PLY folder"), std::string::npos);
}

TEST(PlyReader, CorruptFilesNameTheFile) {
  const form_test::TempDir dir("ply_bad");
  for (const std::string format : {"ascii", "binary_little_endian"}) {
    const std::string good = dir.path + "/good_" + format + ".ply";
    write_ply(good, sample(100), format);
    const std::vector<std::uint8_t> bytes = form_test::read_bytes(good);
    for (size_t keep : {size_t{2}, size_t{60}, size_t{300}, bytes.size() / 2}) {
      const std::string cut = dir.path + "/cut_" + format + std::to_string(keep) + ".ply";
      form_test::write_bytes(cut, std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<long>(keep)));
      form_test::expect_error_naming(cut, [&] { form::io::read_ply(cut); });
    }
  }
  const std::string cases[][2] = {
      {"format", "ply\nformat binary_middle_endian 1.0\nelement vertex 1\nproperty float x\nend_header\n"},
      {"noxyz", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float a\nend_header\n1\n"},
      {"novertex", "ply\nformat ascii 1.0\nelement face 0\nend_header\n"},
      {"type", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n"},
      {"count", "ply\nformat ascii 1.0\nelement vertex -4\nproperty float x\nend_header\n"},
      {"number", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 q\n"},
      {"magic", "plx\nformat ascii 1.0\n"},
  };
  for (const auto& c : cases) {
    const std::string path = dir.path + "/" + c[0] + ".ply";
    form_test::write_text(path, c[1]);
    form_test::expect_error_naming(path, [&] { form::io::read_ply(path); });
  }
}

}  // namespace
