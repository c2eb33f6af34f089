#include "form_io/column_binning.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace form::io {

int columns_from_azimuth_step(const std::vector<double>& azimuth, const std::vector<std::vector<size_t>>& per_row,
                              const Spin& spin) {
  constexpr double kSameFiring = 1e-4 * kPi / 180.0;
  std::vector<double> steps;
  std::vector<double> az;
  for (const auto& row : per_row) {
    az.clear();
    for (size_t i : row) az.push_back(spin.relative(azimuth[i]));
    std::sort(az.begin(), az.end());
    for (size_t k = 1; k < az.size(); ++k) {
      const double d = az[k] - az[k - 1];
      if (d > kSameFiring) steps.push_back(d);
    }
  }
  if (steps.size() < 32) return 0;
  const auto mid = steps.begin() + static_cast<long>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  // Mean of the single-firing steps around the median: packet azimuths come in 0.01 degree
  // units, so single steps alternate between two values and the median alone is biased.
  const double median = *mid;
  double sum = 0.0;
  long count = 0;
  for (double d : steps) {
    if (d > 0.75 * median && d < 1.25 * median) {
      sum += d;
      ++count;
    }
  }
  const double cols = std::round(kTwoPi / (sum / count));
  return cols >= 1.0 && cols <= 65536.0 ? static_cast<int>(cols) : 0;
}

void bin_columns(const std::vector<double>& azimuth, const std::vector<std::vector<size_t>>& per_row, const Spin& spin,
                 int cols, std::vector<int>& col) {
  const double per_rad = cols / kTwoPi;
  // Measured from half a column before the start, so the first return sits mid-cell and one
  // a hair before the start does not wrap to the end of the sweep.
  Spin cells = spin;
  cells.start -= spin.direction * kPi / cols;
  for (const auto& row : per_row) {
    if (row.empty()) continue;
    // Circular mean of where the returns fall within their cells: the scanline's phase.
    double s = 0.0, c = 0.0;
    for (size_t i : row) {
      const double x = cells.relative(azimuth[i]) * per_rad;
      s += std::sin(kTwoPi * x);
      c += std::cos(kTwoPi * x);
    }
    // 0 for returns mid-cell; in [-0.5, 0.5).
    const double phase = (s == 0.0 && c == 0.0) ? 0.0 : std::atan2(-s, -c) / kTwoPi;
    for (size_t i : row) {
      const double x = cells.relative(azimuth[i]) * per_rad - phase;
      col[i] = static_cast<int>(std::clamp(std::floor(x), 0.0, cols - 1.0));
    }
  }
}

std::vector<size_t> shared_cells(const std::vector<double>& azimuth, const std::vector<std::vector<size_t>>& per_row,
                                 int cols) {
  std::vector<size_t> shared(per_row.size(), 0);
  if (cols <= 0) return shared;
  std::vector<int> col(azimuth.size(), -1);
  bin_columns(azimuth, per_row, Spin{}, cols, col);
  std::vector<std::uint8_t> used(static_cast<size_t>(cols));
  for (size_t r = 0; r < per_row.size(); ++r) {
    std::fill(used.begin(), used.end(), std::uint8_t{0});
    for (size_t i : per_row[r]) {
      std::uint8_t& u = used[static_cast<size_t>(col[i])];
      shared[r] += u;
      u = 1;
    }
  }
  return shared;
}

}  // namespace form::io
