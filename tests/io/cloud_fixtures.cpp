// Test-only synthetic PointCloud2 sweeps in each driver layout, their ROS 1 and CDR
// serializations, and the checks comparing reader output with them (see bag_writers.hpp).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "io/bag_writers.hpp"
#include "io/byte_builder.hpp"

namespace fs = std::filesystem;

namespace form::test {
namespace {

template <typename T>
void store(std::vector<std::uint8_t>& data, std::size_t at, T v) {
  std::memcpy(data.data() + at, &v, sizeof(T));
}

Eigen::Vector3f point_at(int grid_row, int col, int rows, int cols) {
  const double elev = (15.0 - 30.0 * grid_row / std::max(1, rows - 1)) * M_PI / 180.0;
  const double az = 2.0 * M_PI * (col + 0.5) / cols;
  const double r = 5.0 + 0.25 * grid_row + 0.01 * col;
  return Eigen::Vector3f(static_cast<float>(r * std::cos(elev) * std::cos(az)),
                         static_cast<float>(r * std::cos(elev) * std::sin(az)), static_cast<float>(r * std::sin(elev)));
}

io::Pc2Field field(const char* name, std::uint32_t offset, std::uint8_t type) { return {name, offset, type, 1}; }

// Field layouts of the drivers (offsets in bytes; see bag_writers.hpp).
std::vector<io::Pc2Field> ouster_fields(bool organized) {
  return {field("x", 0, io::kFloat32),  field("y", 4, io::kFloat32),       field("z", 8, io::kFloat32),
          field("intensity", 16, io::kFloat32), field("t", 20, io::kUint32), field("reflectivity", 24, io::kUint16),
          field("ring", 26, organized ? io::kUint16 : io::kUint8), field("ambient", 28, io::kUint16),
          field("range", 32, io::kUint32)};
}
std::vector<io::Pc2Field> velodyne_fields() {
  return {field("x", 0, io::kFloat32), field("y", 4, io::kFloat32), field("z", 8, io::kFloat32),
          field("intensity", 12, io::kFloat32), field("ring", 16, io::kUint16), field("time", 18, io::kFloat32)};
}
std::vector<io::Pc2Field> hesai_fields() {
  return {field("x", 0, io::kFloat32), field("y", 4, io::kFloat32), field("z", 8, io::kFloat32),
          field("intensity", 16, io::kFloat32), field("timestamp", 24, io::kFloat64), field("ring", 32, io::kUint16)};
}

}  // namespace

io::PointCloud2 Cloud::view() const {
  io::PointCloud2 c;
  c.stamp = stamp();
  c.frame_id = frame_id;
  c.height = height;
  c.width = width;
  c.fields = fields;
  c.is_bigendian = is_bigendian;
  c.point_step = point_step;
  c.row_step = row_step;
  c.data = data.data();
  c.data_size = data.size();
  c.is_dense = is_dense;
  return c;
}

Cloud make_cloud(Layout layout, int rows, int cols, std::uint32_t sec, std::uint32_t nsec, Expected* ex) {
  Cloud c;
  c.sec = sec;
  c.nsec = nsec;
  Expected e;
  const double header = c.stamp();
  std::vector<float> vtime;
  std::vector<double> htime;
  auto add = [&](int g, int col, const Eigen::Vector3f& p) {
    e.xyz.push_back(p);
    e.grid_row.push_back(g);
    e.grid_col.push_back(col);
  };
  if (layout == Layout::Ouster || layout == Layout::OusterColumnMajor) {
    const bool organized = layout == Layout::Ouster;
    c.height = organized ? static_cast<std::uint32_t>(rows) : 1u;
    c.width = static_cast<std::uint32_t>(organized ? cols : rows * cols);
    c.point_step = 48;
    c.fields = ouster_fields(organized);
    c.row_step = c.width * c.point_step;
    c.data.assign(static_cast<std::size_t>(c.row_step) * c.height, 0);
    e.rows = organized ? rows : 0;
    e.cols = organized ? cols : 0;
    e.stamp = header;
    for (int i = 0; i < rows * cols; ++i) {
      // Row-major grid, or column-major (all rings of a column, then the next column).
      const int g = organized ? i / cols : i % rows;
      const int col = organized ? i % cols : i / rows;
      const std::size_t at = static_cast<std::size_t>(i) * 48;
      const bool hit = (g * 5 + col) % 17 != 3;
      const Eigen::Vector3f p = hit ? point_at(g, col, rows, cols) : Eigen::Vector3f::Zero();
      const std::uint32_t t = static_cast<std::uint32_t>(col * (100000000u / cols));
      store(c.data, at, p.x());
      store(c.data, at + 4, p.y());
      store(c.data, at + 8, p.z());
      store(c.data, at + 16, 100.0f);
      store(c.data, at + 20, t);
      if (organized) store(c.data, at + 26, static_cast<std::uint16_t>(g));
      else store(c.data, at + 26, static_cast<std::uint8_t>(g));
      store(c.data, at + 32, static_cast<std::uint32_t>(p.norm() * 1000));
      add(g, col, p);
      if (!organized) e.ring.push_back(g);
      e.time.push_back(t * 1e-9);
    }
  } else if (layout == Layout::Velodyne || layout == Layout::Hesai) {
    const bool velo = layout == Layout::Velodyne;
    c.point_step = velo ? 22 : 48;
    if (velo) {
      c.fields = velodyne_fields();
    } else {
      c.fields = hesai_fields();
    }
    for (int col = 0; col < cols; ++col) {
      for (int k = 0; k < rows; ++k) {
        // VLP-16 fires lasers 0,8,1,9,... (ring = elevation order, 0 lowest) within a column.
        const int ring = velo ? (k % 2 == 0 ? k / 2 : rows / 2 + k / 2) : k;
        const int g = rows - 1 - ring;
        const bool dropped = velo ? (g * 7 + col * 3) % 11 == 5 : (g + 2 * col) % 13 == 7;
        if (dropped) continue;
        const Eigen::Vector3f p = point_at(g, col, rows, cols);
        const std::size_t at = c.data.size();
        c.data.resize(at + c.point_step, 0);
        store(c.data, at, p.x());
        store(c.data, at + 4, p.y());
        store(c.data, at + 8, p.z());
        if (velo) {
          const float t = -0.1f + static_cast<float>(col + 1) * (0.1f / static_cast<float>(cols)) + k * 2.304e-6f;
          store(c.data, at + 12, 50.0f);
          store(c.data, at + 16, static_cast<std::uint16_t>(ring));
          store(c.data, at + 18, t);
          vtime.push_back(t);
        } else {
          const double t = header + 5e-5 + col * (0.1 / cols) + k * 1e-6;
          store(c.data, at + 16, 60.0f);
          store(c.data, at + 24, t);
          store(c.data, at + 32, static_cast<std::uint16_t>(ring));
          htime.push_back(t);
        }
        add(g, col, p);
        e.ring.push_back(ring);
      }
    }
    c.width = static_cast<std::uint32_t>(e.xyz.size());
    c.row_step = c.width * c.point_step;
    c.is_dense = true;
    if (velo) {
      const double t0 = *std::min_element(vtime.begin(), vtime.end());
      e.stamp = header + t0;
      for (float t : vtime) e.time.push_back(static_cast<double>(t) - t0);
    } else {
      const double t0 = *std::min_element(htime.begin(), htime.end());
      e.stamp = t0;
      for (double t : htime) e.time.push_back(t - t0);
    }
  } else {
    c.point_step = 16;
    c.fields = {field("x", 0, io::kFloat32), field("y", 4, io::kFloat32), field("z", 8, io::kFloat32)};
    for (int g = 0; g < rows; ++g) {
      for (int col = 0; col < cols; ++col) {
        const Eigen::Vector3f p = point_at(g, col, rows, cols);
        const std::size_t at = c.data.size();
        c.data.resize(at + 16, 0);
        store(c.data, at, p.x());
        store(c.data, at + 4, p.y());
        store(c.data, at + 8, p.z());
        add(g, col, p);
      }
    }
    c.width = static_cast<std::uint32_t>(e.xyz.size());
    c.row_step = c.width * c.point_step;
    e.stamp = header;
  }
  if (ex) *ex = e;
  return c;
}

Cloud sweep_cloud(Layout layout, const form::Scan& scan, double stamp, double period) {
  const int rows = scan.rows, cols = scan.cols;
  const bool bare = layout == Layout::VelodyneXyz;
  const bool velo = layout == Layout::Velodyne || bare;
  const double header = layout == Layout::Velodyne ? stamp + period : stamp;
  Cloud c;
  c.sec = static_cast<std::uint32_t>(std::floor(header));
  c.nsec = static_cast<std::uint32_t>(std::llround((header - std::floor(header)) * 1e9));
  if (c.nsec >= 1000000000u) {
    ++c.sec;
    c.nsec -= 1000000000u;
  }
  auto cell = [&](int g, int col) { return static_cast<std::size_t>(g) * cols + col; };
  auto append = [&](std::size_t step) {
    const std::size_t at = c.data.size();
    c.data.resize(at + step, 0);
    return at;
  };
  if (layout == Layout::Ouster || layout == Layout::OusterColumnMajor) {
    const bool organized = layout == Layout::Ouster;
    c.height = organized ? static_cast<std::uint32_t>(rows) : 1u;
    c.width = static_cast<std::uint32_t>(organized ? cols : rows * cols);
    c.point_step = 48;
    c.fields = ouster_fields(organized);
    for (int i = 0; i < rows * cols; ++i) {
      const int g = organized ? i / cols : i % rows;
      const int col = organized ? i % cols : i / rows;
      const std::size_t at = append(48);
      const std::size_t k = cell(g, col);
      // The sensor reports the column's time for every cell, a return or not.
      const double t = scan.times.empty() ? 0.0 : scan.times[k];
      store(c.data, at + 20, static_cast<std::uint32_t>(std::llround(std::max(0.0, t) * 1e9)));
      if (organized) store(c.data, at + 26, static_cast<std::uint16_t>(g));
      else store(c.data, at + 26, static_cast<std::uint8_t>(g));
      if (!scan.valid[k]) continue;  // no return: zero point and range
      const Eigen::Vector3f& p = scan.points[k];
      store(c.data, at, p.x());
      store(c.data, at + 4, p.y());
      store(c.data, at + 8, p.z());
      store(c.data, at + 16, 100.0f);
      store(c.data, at + 32, static_cast<std::uint32_t>(p.norm() * 1000));
    }
  } else if (velo || layout == Layout::Hesai) {
    c.point_step = bare ? 16 : velo ? 22 : 48;
    if (bare) {
      c.fields = {field("x", 0, io::kFloat32), field("y", 4, io::kFloat32), field("z", 8, io::kFloat32),
                  field("intensity", 12, io::kFloat32)};
    } else if (velo) {
      c.fields = velodyne_fields();
    } else {
      c.fields = hesai_fields();
    }
    for (int col = 0; col < cols; ++col) {
      for (int k = 0; k < rows; ++k) {
        // Velodyne fires its lasers interleaved (0, rows/2, 1, rows/2 + 1, ...; ring 0 lowest).
        const int ring = velo && rows % 2 == 0 ? (k % 2 == 0 ? k / 2 : rows / 2 + k / 2) : k;
        const int g = rows - 1 - ring;
        const std::size_t i = cell(g, col);
        if (!scan.valid[i]) continue;
        const Eigen::Vector3f& p = scan.points[i];
        const double t = scan.times.empty() ? 0.0 : scan.times[i];
        const std::size_t at = append(c.point_step);
        store(c.data, at, p.x());
        store(c.data, at + 4, p.y());
        store(c.data, at + 8, p.z());
        if (bare) {
          store(c.data, at + 12, 50.0f);
        } else if (velo) {
          store(c.data, at + 12, 50.0f);
          store(c.data, at + 16, static_cast<std::uint16_t>(ring));
          store(c.data, at + 18, static_cast<float>(t - period));
        } else {
          store(c.data, at + 16, 60.0f);
          store(c.data, at + 24, stamp + t);
          store(c.data, at + 32, static_cast<std::uint16_t>(ring));
        }
      }
    }
    c.width = static_cast<std::uint32_t>(c.data.size() / c.point_step);
    c.is_dense = true;
  } else {
    c.point_step = 16;
    c.fields = {field("x", 0, io::kFloat32), field("y", 4, io::kFloat32), field("z", 8, io::kFloat32)};
    for (int g = 0; g < rows; ++g) {
      for (int col = 0; col < cols; ++col) {
        const std::size_t i = cell(g, col);
        if (!scan.valid[i]) continue;
        const std::size_t at = append(16);
        store(c.data, at, scan.points[i].x());
        store(c.data, at + 4, scan.points[i].y());
        store(c.data, at + 8, scan.points[i].z());
      }
    }
    c.width = static_cast<std::uint32_t>(c.data.size() / c.point_step);
    c.is_dense = true;
  }
  c.row_step = c.width * c.point_step;
  return c;
}

std::vector<std::uint8_t> encode_ros1(const Cloud& c) {
  Bytes b;
  b.u32(0);  // seq
  b.u32(c.sec);
  b.u32(c.nsec);
  b.str(c.frame_id);
  b.u32(c.height);
  b.u32(c.width);
  b.u32(static_cast<std::uint32_t>(c.fields.size()));
  for (const auto& f : c.fields) {
    b.str(f.name);
    b.u32(f.offset);
    b.u8(f.datatype);
    b.u32(f.count);
  }
  b.u8(c.is_bigendian);
  b.u32(c.point_step);
  b.u32(c.row_step);
  b.u32(static_cast<std::uint32_t>(c.data.size()));
  b.raw(c.data);
  b.u8(c.is_dense);
  return b.b;
}

std::vector<std::uint8_t> encode_cdr(const Cloud& c) {
  Bytes b;
  b.raw("\x00\x01\x00\x00", 4);
  b.origin = 4;
  b.cdr_u32(c.sec);
  b.cdr_u32(c.nsec);
  b.cdr_str(c.frame_id);
  b.cdr_u32(c.height);
  b.cdr_u32(c.width);
  b.cdr_u32(static_cast<std::uint32_t>(c.fields.size()));
  for (const auto& f : c.fields) {
    b.cdr_str(f.name);
    b.cdr_u32(f.offset);
    b.u8(f.datatype);
    b.cdr_u32(f.count);
  }
  b.u8(c.is_bigendian);
  b.cdr_u32(c.point_step);
  b.cdr_u32(c.row_step);
  b.cdr_u32(static_cast<std::uint32_t>(c.data.size()));
  b.raw(c.data);
  b.u8(c.is_dense);
  return b.b;
}

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  fs::remove(path);  // a fresh file: truncating one in place makes ext4 flush it on close (slow loops)
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

std::string temp_dir(const std::string& name) {
  const fs::path dir = fs::path(FORM_BINARY_DIR) / "test_tmp" / "bags" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

::testing::AssertionResult same_cloud(const io::RawCloud& got, const Expected& want) {
  if (got.xyz.size() != want.xyz.size())
    return ::testing::AssertionFailure() << got.xyz.size() << " points, expected " << want.xyz.size();
  for (std::size_t i = 0; i < want.xyz.size(); ++i)
    if (got.xyz[i] != want.xyz[i]) return ::testing::AssertionFailure() << "point " << i << " differs";
  if (got.ring != want.ring) return ::testing::AssertionFailure() << "rings differ";
  if (got.time.size() != want.time.size()) return ::testing::AssertionFailure() << "time count differs";
  for (std::size_t i = 0; i < want.time.size(); ++i)
    if (std::abs(got.time[i] - want.time[i]) > 1e-9)
      return ::testing::AssertionFailure() << "time " << i << ": " << got.time[i] << " vs " << want.time[i];
  if (got.rows != want.rows || got.cols != want.cols)
    return ::testing::AssertionFailure() << "grid " << got.rows << "x" << got.cols << " vs " << want.rows << "x" << want.cols;
  if (std::abs(got.stamp - want.stamp) > 1e-9)
    return ::testing::AssertionFailure() << "stamp " << got.stamp << " vs " << want.stamp;
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult same_frame(const io::Frame& got, const Expected& want, bool exact_cells) {
  const Scan& s = got.scan;
  if (std::abs(got.stamp - want.stamp) > 1e-6)
    return ::testing::AssertionFailure() << "stamp " << got.stamp << " vs " << want.stamp;
  int expected_valid = 0;
  for (std::size_t i = 0; i < want.xyz.size(); ++i) {
    if (want.xyz[i].isZero()) continue;
    ++expected_valid;
    const int row = want.grid_row[i];
    if (row >= s.rows) return ::testing::AssertionFailure() << "scan has " << s.rows << " rows";
    int found = -1;
    for (int c = 0; c < s.cols; ++c)
      if (s.is_valid(row, c) && s.at(row, c) == want.xyz[i]) found = c;
    if (found < 0) return ::testing::AssertionFailure() << "point " << i << " not in row " << row;
    if (exact_cells && found != want.grid_col[i])
      return ::testing::AssertionFailure() << "point " << i << " in column " << found << ", expected " << want.grid_col[i];
    if (!want.time.empty()) {
      if (!s.has_times()) return ::testing::AssertionFailure() << "scan has no times";
      const float t = s.times[static_cast<std::size_t>(s.index(row, found))];
      if (std::abs(t - want.time[i]) > 1e-6)
        return ::testing::AssertionFailure() << "point " << i << " time " << t << " vs " << want.time[i];
    }
  }
  if (count_valid(s) != expected_valid)
    return ::testing::AssertionFailure() << count_valid(s) << " valid cells, expected " << expected_valid;
  return ::testing::AssertionSuccess();
}

TestTopic cloud_topic(const std::string& name, Layout layout, int rows, int cols, int n, bool cdr,
                      std::vector<Expected>* expected) {
  TestTopic t;
  t.name = name;
  t.type = cdr ? "sensor_msgs/msg/PointCloud2" : "sensor_msgs/PointCloud2";
  for (int k = 0; k < n; ++k) {
    const std::uint32_t sec = 1700000000u;
    const std::uint32_t nsec = 250000000u + 100000000u * static_cast<std::uint32_t>(k);
    Expected e;
    const Cloud c = make_cloud(layout, rows, cols, sec, nsec, &e);
    // Recorded slightly after the header stamp, as a driver publishes then a recorder logs.
    t.messages.push_back({std::uint64_t{sec} * 1000000000ull + nsec + 120000000ull, cdr ? encode_cdr(c) : encode_ros1(c)});
    if (expected) expected->push_back(e);
  }
  return t;
}

}  // namespace form::test
