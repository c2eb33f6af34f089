#include "form_eval/svg_plot_ticks.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace form::eval {

AxisRange data_range(const std::vector<double>& values, double pad) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (lo > hi) return {0.0, 1.0};
  if (lo == hi) return {lo - 0.5, hi + 0.5};
  const double margin = (hi - lo) * pad;
  return {lo - margin, hi + margin};
}

double nice_step(double span, int target_ticks) {
  const double raw = span / std::max(1, target_ticks);
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / power;  // in [1, 10)
  // Thresholds halfway (geometrically) between the candidates 1, 2, 5, 10.
  double nice = 10.0;
  if (fraction < std::sqrt(2.0)) {
    nice = 1.0;
  } else if (fraction < std::sqrt(10.0)) {
    nice = 2.0;
  } else if (fraction < std::sqrt(50.0)) {
    nice = 5.0;
  }
  return nice * power;
}

AxisRange nice_range(AxisRange range, int target_ticks) {
  const double step = nice_step(range.hi - range.lo, target_ticks);
  // The small tolerance keeps 40.0000000001 from growing the range by a whole step.
  const double eps = step * 1e-9;
  return {std::floor((range.lo + eps) / step) * step, std::ceil((range.hi - eps) / step) * step};
}

std::vector<double> nice_ticks(AxisRange range, int target_ticks) {
  const double step = nice_step(range.hi - range.lo, target_ticks);
  const double eps = step * 1e-9;
  std::vector<double> ticks;
  for (double k = std::ceil((range.lo - eps) / step); k * step <= range.hi + eps; k += 1.0) {
    ticks.push_back(k * step);
  }
  return ticks;
}

std::vector<double> log_ticks(AxisRange range, int max_ticks) {
  std::vector<double> all, decades;
  const double eps = 1e-9;
  for (int k = static_cast<int>(std::floor(std::log10(range.lo))); k <= std::ceil(std::log10(range.hi)); ++k) {
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, k);
      if (v < range.lo * (1 - eps) || v > range.hi * (1 + eps)) continue;
      all.push_back(v);
      if (m == 1.0) decades.push_back(v);
    }
  }
  return static_cast<int>(all.size()) <= max_ticks ? all : decades;
}

std::string format_tick(double value, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  // A fraction of the step is printed as zero, so -1e-17 becomes "0", not "-0".
  if (std::abs(value) < step * 1e-6) value = 0.0;
  return fmt::format("{:.{}f}", value, decimals);
}

}  // namespace form::eval
