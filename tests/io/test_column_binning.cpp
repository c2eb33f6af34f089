// Columns of unorganized sweeps: one per firing, each scanline's returns centred in their cells.
#include <gtest/gtest.h>

#include <cmath>

#include "form_io/column_binning.hpp"
#include "form_io/organize.hpp"

namespace {

using form::io::kPi;
using form::io::kTwoPi;

// `rows` scanlines of `firings` returns a turn, clockwise from `start` [rad]; scanline r is
// offset by `offset[r]` of a firing step; every `drop`-th return of a scanline is missing.
struct Sweep {
  std::vector<Eigen::Vector3f> xyz;
  std::vector<std::vector<size_t>> per_row;
  std::vector<double> azimuth;
  std::vector<int> firing;  // which firing each point is
};

Sweep make_sweep(int rows, int firings, double start, const std::vector<double>& offset, int drop) {
  Sweep s;
  s.per_row.resize(static_cast<size_t>(rows));
  for (int r = 0; r < rows; ++r) {
    const double elevation = (10.0 - 2.0 * r) * kPi / 180.0;
    for (int f = 0; f < firings; ++f) {
      if (drop > 0 && (f + 3 * r + 1) % drop == 0) continue;
      const double az = start - (f + offset[static_cast<size_t>(r)]) * kTwoPi / firings;
      const double range = 8.0 + r;
      s.per_row[static_cast<size_t>(r)].push_back(s.xyz.size());
      s.xyz.emplace_back(static_cast<float>(range * std::cos(elevation) * std::cos(az)),
                         static_cast<float>(range * std::cos(elevation) * std::sin(az)),
                         static_cast<float>(range * std::sin(elevation)));
      s.azimuth.push_back(form::io::azimuth(s.xyz.back()));
      s.firing.push_back(f);
    }
  }
  return s;
}

TEST(Azimuth, FastAtan2MatchesStdAtan2) {
  double worst = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double angle = -kPi + kTwoPi * (i + 0.37) / 100000.0, r = 0.01 + (i % 97);
    const double x = r * std::cos(angle), y = r * std::sin(angle);
    worst = std::max(worst, std::abs(form::io::wrap_pi(form::io::fast_atan2(y, x) - std::atan2(y, x))));
  }
  EXPECT_LT(worst, 1e-8);
  EXPECT_DOUBLE_EQ(form::io::fast_atan2(0.0, 1.0), 0.0);
  EXPECT_NEAR(form::io::fast_atan2(1.0, 0.0), kPi / 2, 1e-12);
  EXPECT_NEAR(form::io::fast_atan2(0.0, -1.0), kPi, 1e-12);
  EXPECT_NEAR(form::io::fast_atan2(-1.0, -1.0), -0.75 * kPi, 1e-8);
  EXPECT_DOUBLE_EQ(form::io::fast_atan2(0.0, 0.0), 0.0);
}

TEST(ColumnBinning, ColumnsAreTheFiringsPerTurnDespiteDroppedReturns) {
  // 900 firings a turn (a VLP-16 at 20 Hz), one return in 5 missing: 720 of 900 in each
  // scanline, which the old rule (median returns rounded up to a power of two) made 1024.
  const Sweep s = make_sweep(4, 900, 0.3, {0.0, 0.1, -0.2, 0.4}, 5);
  const form::io::Spin spin{s.azimuth[0], -1.0};
  EXPECT_EQ(form::io::columns_from_azimuth_step(s.azimuth, s.per_row, spin), 900);
  // Too few returns to tell.
  const Sweep few = make_sweep(1, 20, 0.0, {0.0}, 0);
  EXPECT_EQ(form::io::columns_from_azimuth_step(few.azimuth, few.per_row, form::io::Spin{0.0, -1.0}), 0);
}

TEST(ColumnBinning, QuantizedStepsAverageToTheTrueRate) {
  // Steps alternating 0.39 and 0.41 degrees (packet azimuths in 0.01 degree units): the
  // median alone says 0.39 or 0.41 (923 or 878 columns); the mean says 900.
  std::vector<double> azimuth;
  std::vector<std::vector<size_t>> per_row(1);
  double a = 0.0;
  for (int f = 0; f < 900; ++f) {
    per_row[0].push_back(azimuth.size());
    azimuth.push_back(form::io::wrap_pi(a * kPi / 180.0));
    a += f % 2 == 0 ? 0.39 : 0.41;
  }
  EXPECT_EQ(form::io::columns_from_azimuth_step(azimuth, per_row, form::io::Spin{0.0, 1.0}), 900);
}

TEST(ColumnBinning, EachFiringGetsItsOwnCellWhateverTheScanlineOffset) {
  // Scanlines offset by up to 0.45 of a step from the first (per-beam azimuth offsets).
  const int firings = 1000;
  const Sweep s = make_sweep(4, firings, 1.0, {0.0, 0.45, -0.45, 0.3}, 7);
  const form::io::Spin spin{s.azimuth[0], -1.0};
  std::vector<int> col(s.xyz.size(), -1);
  form::io::bin_columns(s.azimuth, s.per_row, spin, firings, col);
  for (size_t i = 0; i < s.xyz.size(); ++i) {
    // Offsets below half a step: firing f lands in column f (the sweep starts at firing 0 of
    // scanline 0); the -0.45 scanline's firing 0 came a hair before the start and stays in 0.
    EXPECT_EQ(col[i], s.firing[i]) << "point " << i;
  }
}

TEST(ColumnBinning, OrganizedUnstructuredSweepHasNoHolesBetweenFirings) {
  // An xyz-only sweep of 16 scanlines x 900 firings, every return present, stored scanline
  // after scanline: the grid is 16 x 900, completely filled.
  form::io::RawCloud cloud;
  const Sweep s = make_sweep(16, 900, 2.0, std::vector<double>(16, 0.0), 0);
  cloud.xyz = s.xyz;
  const form::Scan scan = form::io::organize(cloud, {});
  EXPECT_EQ(scan.rows, 16);
  EXPECT_EQ(scan.cols, 900);
  EXPECT_EQ(form::count_valid(scan), 16 * 900);
}

}  // namespace
