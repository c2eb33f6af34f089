// Simulated KITTI folders read back through open_source: every valid point must land in exactly
// the simulator's (row, column) cell with the simulator's time, including scans whose top ring
// has no return straight ahead (sky down a street) and scanlines without any return.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "form_io/kitti_writer.hpp"
#include "form_io/scan_source.hpp"
#include "form_sim/simulator.hpp"

namespace {

namespace fsys = std::filesystem;

struct Written {
  fsys::path dir;
  std::vector<form::sim::SimScan> scans;
};

// The sensor grid part of the form_sim.txt that `form simulate` writes.
void write_sensor_grid(const fsys::path& file, const form::sim::SensorModel& m, bool distortion) {
  std::ofstream out(file);
  out.precision(17);
  out << "# form simulate: options and sensor grid of this sequence (YAML)\nrows: " << m.rows << "\ncols: " << m.cols
      << "\ndistortion: " << (distortion ? "true" : "false")
      << "\nspin: counter-clockwise  # azimuth grows with the column\nelevation_deg: [";
  for (size_t r = 0; r < m.elevation_deg.size(); ++r) out << (r ? ", " : "") << m.elevation_deg[r];
  out << "]\n";
}

// Writes `scans` simulated scans (optionally blanking one row of every scan) as a KITTI folder.
Written write_sequence(const std::string& name, const form::sim::SimOptions& o, bool sensor_grid, int blank_row = -1) {
  Written w;
  w.dir = fsys::temp_directory_path() / ("form_kitti_readback_" + name);
  fsys::remove_all(w.dir);
  const form::sim::Simulator sim(o);
  form::io::KittiSequenceWriter writer(w.dir.string());
  for (int i = 0; i < sim.num_scans(); ++i) {
    form::sim::SimScan s = sim.scan(i);
    if (blank_row >= 0) {
      for (int c = 0; c < s.scan.cols; ++c) s.scan.valid[static_cast<size_t>(blank_row * s.scan.cols + c)] = 0;
    }
    writer.write(s.scan, s.stamp, s.pose);
    w.scans.push_back(std::move(s));
  }
  if (sensor_grid) write_sensor_grid(w.dir / "form_sim.txt", sim.sensor(), o.distortion);
  return w;
}

// Cell by cell: same validity, same point, same time.
void expect_same_grid(const form::Scan& want, const form::Scan& got, const std::string& what) {
  ASSERT_EQ(got.rows, want.rows) << what;
  ASSERT_EQ(got.cols, want.cols) << what;
  int wrong_cell = 0, wrong_time = 0, extra = 0;
  double worst_dt = 0.0;
  for (int r = 0; r < want.rows; ++r) {
    for (int c = 0; c < want.cols; ++c) {
      if (!want.is_valid(r, c)) {
        extra += got.is_valid(r, c) ? 1 : 0;
        continue;
      }
      if (!got.is_valid(r, c) || got.at(r, c) != want.at(r, c)) {
        ++wrong_cell;
        continue;
      }
      const double dt = std::abs(static_cast<double>(got.times[static_cast<size_t>(r * got.cols + c)]) - want.times[static_cast<size_t>(r * want.cols + c)]);
      worst_dt = std::max(worst_dt, dt);
      wrong_time += dt > 1e-6 ? 1 : 0;
    }
  }
  EXPECT_EQ(wrong_cell, 0) << what;
  EXPECT_EQ(extra, 0) << what;
  EXPECT_EQ(wrong_time, 0) << what << " (worst " << worst_dt << " s)";
}

void expect_read_back(const Written& w, const std::string& what, const form::io::SourceOptions& options = {}) {
  auto source = form::io::open_source(w.dir.string(), options);
  size_t i = 0;
  while (auto frame = source->next()) {
    ASSERT_LT(i, w.scans.size());
    EXPECT_NEAR(frame->stamp, w.scans[i].stamp, 1e-9);
    expect_same_grid(w.scans[i].scan, frame->scan, what + " scan " + std::to_string(i));
    ++i;
  }
  EXPECT_EQ(i, w.scans.size()) << what;
}

// Scans where the top ring has no return in column 0 (the case that used to shift columns).
int scans_with_late_top_ring(const Written& w) {
  int n = 0;
  for (const auto& s : w.scans) n += s.scan.is_valid(0, 0) ? 0 : 1;
  return n;
}

form::sim::SimOptions options(const std::string& scene, const std::string& sensor, std::uint64_t seed) {
  form::sim::SimOptions o;
  o.scene = scene;
  o.sensor = sensor;
  o.seed = seed;
  o.duration = 0.3;  // 3 scans
  return o;
}

TEST(KittiReadback, Hdl64UrbanTopRingSeesSkyAheadWithoutSensorGrid) {
  // Without form_sim.txt: rows from the azimuth wraps, columns and times from the azimuth.
  const Written w = write_sequence("hdl64_plain", options("urban", "hdl64", 1), false);
  ASSERT_GT(scans_with_late_top_ring(w), 0) << "fixture no longer has sky straight ahead in the top ring";
  expect_read_back(w, "hdl64 urban, no sensor grid");
}

TEST(KittiReadback, SensorGridFromFormSimTxt) {
  for (const char* sensor : {"hdl64", "vlp16", "os1-64"}) {
    const Written w = write_sequence(std::string(sensor) + "_grid", options("urban", sensor, 2), true);
    expect_read_back(w, std::string(sensor) + " urban, form_sim.txt");
  }
}

// `form simulate --no-distortion` fires every column from the sweep start: the points read
// back with time 0 (the simulator's), not with times from their azimuth.
TEST(KittiReadback, NoDistortionSequenceReadsBackWithZeroTimes) {
  form::sim::SimOptions o = options("urban", "hdl64", 4);
  o.distortion = false;
  const Written w = write_sequence("hdl64_nodistortion", o, true);
  for (const auto& s : w.scans) {
    for (float t : s.scan.times) ASSERT_EQ(t, 0.0f) << "fixture: the simulator's times are no longer 0";
  }
  expect_read_back(w, "hdl64 urban, no distortion");
}

TEST(KittiReadback, EmptyScanlineKeepsItsRowWithTheBeamTable) {
  // A scanline without any return cannot be seen in the storage order; the beam table still
  // puts every other row in place (without it, the rows below would move up one).
  for (int blank : {0, 17}) {
    const Written w = write_sequence("hdl64_blank" + std::to_string(blank), options("urban", "hdl64", 3), true, blank);
    expect_read_back(w, "hdl64 with row " + std::to_string(blank) + " blank");
  }
  // Without the beam table, `--rows` is enough: a blank row shows as a double elevation gap,
  // a blank top row as a row missing above.
  for (int blank : {0, 17, 40}) {
    const Written w = write_sequence("hdl64_blank_rows" + std::to_string(blank), options("urban", "hdl64", 3), false, blank);
    form::io::SourceOptions rows;
    rows.rows = 64;
    expect_read_back(w, "hdl64 with row " + std::to_string(blank) + " blank, rows given", rows);
  }
}

TEST(KittiReadback, MalformedSensorGridNamesTheFile) {
  const Written w = write_sequence("bad_grid", options("urban", "vlp16", 1), false);
  for (const char* text : {"rows: 16\nelevation_deg: [1, 2, 3]\n", "rows: 16\ndistortion: maybe\n"}) {
    std::ofstream(w.dir / "form_sim.txt") << text;
    try {
      form::io::open_source(w.dir.string(), {});
      FAIL() << "expected form::Error for " << text;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("form_sim.txt"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
