#pragma once
// Axis ranges and tick marks at "nice" numbers (1, 2 or 5 times a power of ten), so the
// labels of a plot read like 0, 20, 40 instead of 0, 17.3, 34.6.
#include <string>
#include <vector>

namespace form::eval {

struct AxisRange {
  double lo = 0.0, hi = 1.0;
};

// Range covering every finite value, padded by `pad` of its span on both sides. An empty
// or all-NaN input gives [0, 1]; a single value v gives [v - 0.5, v + 0.5].
AxisRange data_range(const std::vector<double>& values, double pad = 0.0);

// Step of the form {1, 2, 5} * 10^k nearest in ratio to span / target_ticks (span > 0).
double nice_step(double span, int target_ticks);

// Range widened outward to multiples of nice_step(hi - lo, target_ticks).
AxisRange nice_range(AxisRange range, int target_ticks);

// Multiples of nice_step inside [lo, hi] (both ends included within rounding).
std::vector<double> nice_ticks(AxisRange range, int target_ticks);

// Ticks of a logarithmic axis: 1, 2, 5 times powers of ten inside [lo, hi] (lo > 0);
// only the powers of ten when that already gives more than `max_ticks`.
std::vector<double> log_ticks(AxisRange range, int max_ticks);

// Tick label with just enough decimals for `step` ("0.2", "40", "-1.5"); never "-0".
// For a log axis pass the tick itself as the step.
std::string format_tick(double value, double step);

}  // namespace form::eval
