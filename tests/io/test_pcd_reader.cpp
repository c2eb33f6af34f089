// PCD files written here in every encoding read back exactly; corrupt ones fail naming the file.
#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "form/error.hpp"
#include "form_io/lzf.hpp"
#include "form_io/pcd_reader.hpp"
#include "form_io/scan_source.hpp"
#include "io_test_utils.hpp"

namespace {

struct Pt {
  float x, y, z;
  std::uint16_t ring;
  float time;
  float normal[3];  // a COUNT 3 field the reader must skip
};

std::vector<Pt> sample_points(int n) {
  std::vector<Pt> pts;
  for (int i = 0; i < n; ++i) {
    const float a = 0.1f * static_cast<float>(i);
    pts.push_back({3.0f * std::cos(a), 3.0f * std::sin(a), 0.01f * static_cast<float>(i) - 0.5f,
                   static_cast<std::uint16_t>(i % 4), 1e-4f * static_cast<float>(i), {1.0f, 2.0f, 3.0f}});
  }
  return pts;
}

// Literal-only LZF, plus one back reference when a run of 8 equal bytes shows up: enough to
// produce a valid stream the decoder must handle.
std::vector<std::uint8_t> lzf_compress_simple(const std::vector<std::uint8_t>& in) {
  std::vector<std::uint8_t> out;
  size_t i = 0;
  while (i < in.size()) {
    if (i >= 1 && i + 8 <= in.size() && std::all_of(in.begin() + static_cast<long>(i), in.begin() + static_cast<long>(i + 8),
                                                    [&](std::uint8_t b) { return b == in[i - 1]; })) {
      out.push_back(static_cast<std::uint8_t>((6 << 5) | 0));  // length 6 + 2 = 8, distance 1
      out.push_back(0);
      i += 8;
      continue;
    }
    const size_t run = std::min<size_t>(32, in.size() - i);
    out.push_back(static_cast<std::uint8_t>(run - 1));
    out.insert(out.end(), in.begin() + static_cast<long>(i), in.begin() + static_cast<long>(i + run));
    i += run;
  }
  return out;
}

std::string pcd_header(size_t n, const std::string& data, size_t width = 0, size_t height = 1) {
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
    << "FIELDS x y z ring time normal\nSIZE 4 4 4 2 4 4\nTYPE F F F U F F\nCOUNT 1 1 1 1 1 3\n"
    << "WIDTH " << (width ? width : n) << "\nHEIGHT " << height << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n
    << "\nDATA " << data << "\n";
  return h.str();
}

void write_pcd(const std::string& path, const std::vector<Pt>& pts, const std::string& encoding, size_t width = 0,
               size_t height = 1) {
  std::string text = pcd_header(pts.size(), encoding, width, height);
  std::vector<std::uint8_t> bytes(text.begin(), text.end());
  auto append = [](std::vector<std::uint8_t>& b, const void* p, size_t n) {
    const auto* c = static_cast<const std::uint8_t*>(p);
    b.insert(b.end(), c, c + n);
  };
  if (encoding == "ascii") {
    std::ostringstream s;
    s.precision(9);
    for (const Pt& p : pts) {
      s << p.x << " " << p.y << " " << p.z << " " << p.ring << " " << p.time << " " << p.normal[0] << " " << p.normal[1]
        << " " << p.normal[2] << "\n";
    }
    const std::string body = s.str();
    bytes.insert(bytes.end(), body.begin(), body.end());
  } else if (encoding == "binary") {
    for (const Pt& p : pts) {
      append(bytes, &p.x, 12);
      append(bytes, &p.ring, 2);
      append(bytes, &p.time, 4);
      append(bytes, p.normal, 12);
    }
  } else {  // binary_compressed: each field for all points, then LZF
    std::vector<std::uint8_t> raw;
    for (const Pt& p : pts) append(raw, &p.x, 4);
    for (const Pt& p : pts) append(raw, &p.y, 4);
    for (const Pt& p : pts) append(raw, &p.z, 4);
    for (const Pt& p : pts) append(raw, &p.ring, 2);
    for (const Pt& p : pts) append(raw, &p.time, 4);
    for (const Pt& p : pts) append(raw, p.normal, 12);
    const std::vector<std::uint8_t> packed = lzf_compress_simple(raw);
    const std::uint32_t sizes[2] = {static_cast<std::uint32_t>(packed.size()), static_cast<std::uint32_t>(raw.size())};
    append(bytes, sizes, 8);
    bytes.insert(bytes.end(), packed.begin(), packed.end());
  }
  form_test::write_bytes(path, bytes);
}

TEST(PcdReader, EveryEncodingReadsBackExactly) {
  const form_test::TempDir dir("pcd");
  const std::vector<Pt> pts = sample_points(300);
  for (const std::string encoding : {"ascii", "binary", "binary_compressed"}) {
    SCOPED_TRACE(encoding);
    const std::string path = dir.path + "/" + encoding + ".pcd";
    write_pcd(path, pts, encoding);
    const form::io::RawCloud cloud = form::io::read_pcd(path);
    EXPECT_EQ(cloud.origin, path);
    EXPECT_EQ(cloud.rows, 0);
    ASSERT_EQ(cloud.xyz.size(), pts.size());
    ASSERT_EQ(cloud.ring.size(), pts.size());
    ASSERT_EQ(cloud.time.size(), pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      ASSERT_EQ(cloud.xyz[i], Eigen::Vector3f(pts[i].x, pts[i].y, pts[i].z)) << i;
      ASSERT_EQ(cloud.ring[i], pts[i].ring);
      ASSERT_FLOAT_EQ(static_cast<float>(cloud.time[i]), pts[i].time);
    }
  }
}

TEST(PcdReader, OrganizedFileKeepsItsGrid) {
  const form_test::TempDir dir("pcd_org");
  std::vector<Pt> pts = sample_points(32);
  for (auto& p : pts) p.ring = 0;
  pts[3].x = pts[3].y = pts[3].z = std::numeric_limits<float>::quiet_NaN();
  const std::string path = dir.path + "/org.pcd";
  // An organized cloud has no meaningful ring field here: write it with HEIGHT 4 and drop the
  // ring via a file without that field.
  std::string text =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 8\nHEIGHT 4\nPOINTS 32\nDATA binary\n";
  std::vector<std::uint8_t> bytes(text.begin(), text.end());
  for (const Pt& p : pts) {
    const auto* c = reinterpret_cast<const std::uint8_t*>(&p.x);
    bytes.insert(bytes.end(), c, c + 12);
  }
  form_test::write_bytes(path, bytes);
  const form::io::RawCloud cloud = form::io::read_pcd(path);
  EXPECT_EQ(cloud.rows, 4);
  EXPECT_EQ(cloud.cols, 8);
  const form::Scan scan = form::io::organize(cloud, {});
  EXPECT_EQ(scan.rows, 4);
  EXPECT_EQ(scan.cols, 8);
  EXPECT_FALSE(scan.is_valid(0, 3));
  EXPECT_EQ(scan.at(2, 5), Eigen::Vector3f(pts[21].x, pts[21].y, pts[21].z));
}

TEST(PcdReader, TimeFieldUnits) {
  const form_test::TempDir dir("pcd_time");
  // Ouster-style integer nanoseconds and Hesai-style absolute seconds.
  const std::string ns = dir.path + "/ns.pcd";
  form_test::write_text(ns, "VERSION 0.7\nFIELDS x y z t\nSIZE 4 4 4 4\nTYPE F F F U\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"
                            "1 0 0 0\n0 1 0 50000000\n");
  EXPECT_NEAR(form::io::read_pcd(ns).time[1], 0.05, 1e-12);
  const std::string abs = dir.path + "/abs.pcd";
  form_test::write_text(abs, "VERSION 0.7\nFIELDS x y z timestamp\nSIZE 4 4 4 8\nTYPE F F F F\nWIDTH 4\nHEIGHT 1\nPOINTS 4\n"
                             "DATA ascii\n1 0 0 1700000000.25\n0 1 0 1700000000.2\n-1 0 0 1700000000.3\n0 -1 0 1700000000.35\n");
  auto source = form::io::open_source(abs, {});
  const auto frame = source->next();
  ASSERT_TRUE(frame);
  EXPECT_NEAR(frame->stamp, 1700000000.2, 1e-6);  // the earliest point starts the sweep
  std::vector<float> t(frame->scan.times.begin(), frame->scan.times.end());
  std::sort(t.begin(), t.end());
  ASSERT_EQ(t.size(), 4u);
  EXPECT_NEAR(t[1], 0.05, 1e-5);
  EXPECT_NEAR(t[3], 0.15, 1e-5);
}

TEST(PcdReader, LzfBackReferences) {
  // "abcabcabcX": 3 literals, a match of 6 at distance 3, 1 literal.
  const std::vector<std::uint8_t> packed = {2, 'a', 'b', 'c', (4 << 5) | 0, 2, 0, 'X'};
  const auto out = form::io::lzf_decompress(packed.data(), packed.size(), 10, "t");
  EXPECT_EQ(std::string(out.begin(), out.end()), "abcabcabcX");
  EXPECT_THROW(form::io::lzf_decompress(packed.data(), packed.size(), 11, "t"), form::Error);
  const std::vector<std::uint8_t> before_start = {(1 << 5) | 0, 5};
  EXPECT_THROW(form::io::lzf_decompress(before_start.data(), before_start.size(), 3, "t"), form::Error);
}

TEST(PcdReader, FolderInNaturalOrderWithTimes) {
  const form_test::TempDir dir("pcd_folder");
  std::vector<Pt> pts = sample_points(200);
  for (int i : {10, 2, 1}) {
    for (auto& p : pts) p.z = static_cast<float>(i);
    write_pcd(dir.path + "/scan_" + std::to_string(i) + ".pcd", pts, "binary");
  }
  form_test::write_text(dir.path + "/times.txt", "5.0\n5.1\n5.2\n");
  EXPECT_EQ(form::io::detect_format(dir.path), "pcd");
  auto source = form::io::open_source(dir.path, {});
  EXPECT_EQ(source->size_hint().value_or(0), 3u);
  std::vector<float> z;
  std::vector<double> stamps;
  while (auto f = source->next()) {
    z.push_back(f->scan.points[static_cast<size_t>(f->scan.index(0, 0))].z());
    stamps.push_back(f->stamp);
  }
  EXPECT_EQ(z, (std::vector<float>{1, 2, 10}));
  EXPECT_EQ(stamps, (std::vector<double>{5.0, 5.1, 5.2}));
}

TEST(PcdReader, CorruptFilesNameTheFile) {
  const form_test::TempDir dir("pcd_bad");
  const std::vector<Pt> pts = sample_points(100);
  for (const std::string encoding : {"ascii", "binary", "binary_compressed"}) {
    const std::string good = dir.path + "/good_" + encoding + ".pcd";
    write_pcd(good, pts, encoding);
    const std::vector<std::uint8_t> bytes = form_test::read_bytes(good);
    // Truncated at several points: in the header, just after it, in the middle of the data.
    for (size_t keep : {size_t{40}, pcd_header(pts.size(), encoding).size() + 3, bytes.size() / 2, bytes.size() - 5}) {
      const std::string cut = dir.path + "/cut_" + encoding + "_" + std::to_string(keep) + ".pcd";
      form_test::write_bytes(cut, std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<long>(keep)));
      if (encoding == "ascii" && keep == bytes.size() - 5) continue;  // may still parse as a shorter last number
      form_test::expect_error_naming(cut, [&] { form::io::read_pcd(cut); });
    }
  }
  const std::string cases[][2] = {
      {"noxyz", "VERSION 0.7\nFIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n"},
      {"sizes", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n"},
      {"points", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 5\nDATA ascii\n1 2 3\n"},
      {"number", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 zz\n"},
      {"type", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n"},
      {"data", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA zipped\n"},
      {"huge", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 900000000\nHEIGHT 1\nPOINTS 900000000\nDATA binary\n"},
      {"garbage", "\x01\x02\x03 not a pcd at all"},
  };
  for (const auto& c : cases) {
    const std::string path = dir.path + "/" + c[0] + ".pcd";
    form_test::write_text(path, c[1]);
    form_test::expect_error_naming(path, [&] { form::io::read_pcd(path); });
  }
  form_test::expect_error_naming(dir.path + "/missing.pcd", [&] { form::io::read_pcd(dir.path + "/missing.pcd"); });
}

}  // namespace
