// Beam tables of the simulated sensors.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "form/error.hpp"
#include "form_sim/sensor_model.hpp"
#include "form_sim/simulator.hpp"

namespace fs = form::sim;

namespace {

void expect_table(const std::string& name, int rows, int cols, double top, double bottom) {
  const fs::SensorModel m = fs::sensor_model(name);
  EXPECT_EQ(m.name, name);
  EXPECT_EQ(m.rows, rows) << name;
  EXPECT_EQ(m.cols, cols) << name;
  ASSERT_EQ(m.elevation_deg.size(), static_cast<size_t>(rows)) << name;
  ASSERT_EQ(m.azimuth_offset_deg.size(), static_cast<size_t>(rows)) << name;
  EXPECT_NEAR(m.elevation_deg.front(), top, 1e-9) << name;
  EXPECT_NEAR(m.elevation_deg.back(), bottom, 1e-9) << name;
  for (int r = 1; r < rows; ++r) EXPECT_LT(m.elevation_deg[r], m.elevation_deg[r - 1]) << name << " row " << r;
  EXPECT_GT(m.max_range, m.min_range);
  EXPECT_DOUBLE_EQ(m.rate_hz, 10.0);
}

}  // namespace

TEST(SensorModel, BeamTables) {
  expect_table("vlp16", 16, 1024, 15.0, -15.0);
  expect_table("hdl64", 64, 1024, 2.0, -24.87);
  expect_table("os1-64", 64, 1024, 16.6, -16.6);
  expect_table("os0-128", 128, 1024, 45.0, -45.0);
  expect_table("pandarxt32", 32, 1000, 15.0, -16.0);
  EXPECT_EQ(fs::sensor_names().size(), 5u);
  for (const std::string& n : fs::sensor_names()) EXPECT_NO_THROW(fs::sensor_model(n));
}

TEST(SensorModel, Spacing) {
  const fs::SensorModel vlp = fs::sensor_model("vlp16");
  for (int r = 1; r < 16; ++r) EXPECT_NEAR(vlp.elevation_deg[r - 1] - vlp.elevation_deg[r], 2.0, 1e-12);
  const fs::SensorModel xt = fs::sensor_model("pandarxt32");
  for (int r = 1; r < 32; ++r) EXPECT_NEAR(xt.elevation_deg[r - 1] - xt.elevation_deg[r], 1.0, 1e-12);
  // HDL-64E: two blocks, finer (1/3 deg) above, coarser (1/2 deg) below.
  const fs::SensorModel hdl = fs::sensor_model("hdl64");
  EXPECT_NEAR(hdl.elevation_deg[0] - hdl.elevation_deg[1], 1.0 / 3.0, 1e-9);
  EXPECT_NEAR(hdl.elevation_deg[40] - hdl.elevation_deg[41], 16.0 / 31.0, 1e-9);
  EXPECT_NEAR(hdl.elevation_deg[32], -8.87, 1e-9);
  EXPECT_NEAR(hdl.elevation_deg[31], 2.0 - 31.0 / 3.0, 1e-9);
  const fs::SensorModel os0 = fs::sensor_model("os0-128");
  EXPECT_NEAR(os0.elevation_deg[0] - os0.elevation_deg[1], 90.0 / 127.0, 1e-9);
}

TEST(SensorModel, Directions) {
  const fs::SensorModel m = fs::sensor_model("vlp16");
  // Column 0 looks forward (+x); a quarter turn later it looks left (+y): counter-clockwise.
  const Eigen::Vector3d d0 = m.direction(7, 0);  // +1 deg
  EXPECT_NEAR(d0.y(), 0.0, 1e-12);
  EXPECT_GT(d0.x(), 0.99);
  EXPECT_NEAR(std::asin(d0.z()) * 180.0 / std::numbers::pi, 1.0, 1e-9);
  const Eigen::Vector3d d1 = m.direction(0, 256);
  EXPECT_NEAR(d1.x(), 0.0, 1e-12);
  EXPECT_GT(d1.y(), 0.9);
  EXPECT_NEAR(d1.norm(), 1.0, 1e-12);
  EXPECT_NEAR(m.azimuth(3, 512), std::numbers::pi, 1e-12);
}

TEST(SensorModel, ClockwiseFromAStartAzimuth) {
  fs::SensorModel m = fs::sensor_model("vlp16");
  m.spin = -1;
  m.start_azimuth_deg = 180.0;
  // Column 0 looks backward (-x); a quarter turn later it looks left (+y): clockwise.
  EXPECT_LT(m.direction(7, 0).x(), -0.99);
  EXPECT_NEAR(m.direction(7, 0).y(), 0.0, 1e-12);
  EXPECT_GT(m.direction(7, 256).y(), 0.99);
  EXPECT_NEAR(m.direction(7, 256).x(), 0.0, 1e-12);
}

TEST(Simulator, SpinAndStartAzimuthOptions) {
  fs::SimOptions o;
  o.sensor = "vlp16";
  o.duration = 0.1;
  o.clockwise = true;
  o.start_azimuth_deg = -90.0;
  const fs::Simulator sim(o);
  EXPECT_EQ(sim.sensor().spin, -1);
  EXPECT_NEAR(sim.sensor().azimuth(0, 0), -std::numbers::pi / 2.0, 1e-12);
  o.start_azimuth_deg = 400.0;
  EXPECT_THROW(fs::Simulator{o}, form::Error);
}

TEST(SensorModel, UnknownNameListsValidOnes) {
  try {
    fs::sensor_model("hdl32");
    FAIL() << "expected form::Error";
  } catch (const form::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("hdl32"), std::string::npos);
    EXPECT_NE(what.find("vlp16"), std::string::npos);
    EXPECT_NE(what.find("os0-128"), std::string::npos);
  }
}
