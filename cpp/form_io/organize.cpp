// Scan organization: RawCloud -> rows x cols grid (rules in organize.hpp).
#include "form_io/organize.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "form/error.hpp"
#include "form_io/azimuth.hpp"
#include "form_io/column_binning.hpp"
#include "form_io/scanline_rows.hpp"

namespace form::io {
namespace {

// Sweep start from the first stored point of every scanline. Scanlines that see something
// straight away all start together (within a beam's azimuth offset); top rings that see only
// sky there start late, anywhere. So the starts are grouped (neighbours within 0.5 degree, in
// the spin direction from `first_azimuth`, the first stored point overall) and the group of
// the most scanlines gives the start at its earliest member; on a tie, the earliest group
// before `first_azimuth` wins. A start no second scanline shares never counts: `first_azimuth` stays.
double earliest_ring_start(const std::vector<Eigen::Vector3f>& xyz, const std::vector<std::vector<size_t>>& per_row,
                           double first_azimuth, double direction) {
  std::vector<double> offsets;  // each ring's first point from `first_azimuth` in the spin direction, (-pi, pi]
  for (const auto& seq : per_row) {
    if (!seq.empty()) offsets.push_back(direction * wrap_pi(azimuth(xyz[seq.front()]) - first_azimuth));
  }
  std::sort(offsets.begin(), offsets.end());
  const double link = 0.5 * kPi / 180.0;
  double best = 0.0;
  size_t best_size = 1;
  for (size_t k = 0; k < offsets.size();) {
    size_t end = k + 1;
    while (end < offsets.size() && offsets[end] - offsets[end - 1] <= link) ++end;
    const size_t size = end - k;
    // Before or at the first stored point beats after it on a tie (the old preference).
    const bool before = offsets[k] <= 0.0;
    const bool best_before = best <= 0.0;
    if (size > best_size || (size == best_size && size > 1 && before && (!best_before || offsets[k] < best))) {
      best = offsets[k];
      best_size = size;
    }
    k = end;
  }
  return best_size > 1 ? first_azimuth + direction * best : first_azimuth;
}

// Points the grid will hold: real returns (finite, non-zero, finite time) within the range limits.
std::vector<std::uint8_t> kept_points(const RawCloud& cloud, const OrganizeOptions& options) {
  const size_t n = cloud.xyz.size();
  std::vector<std::uint8_t> keep(n, 0);
  const double min_r2 = options.min_range * options.min_range;
  const double max_r2 = options.max_range > 0 ? options.max_range * options.max_range : std::numeric_limits<double>::infinity();
  const bool times = cloud.time.size() == n;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = cloud.xyz[i];
    const double r2 = p.cast<double>().squaredNorm();
    keep[i] = usable_point(p) && r2 >= min_r2 && r2 <= max_r2 && (!times || std::isfinite(cloud.time[i]));
  }
  return keep;
}

// Whether the time field says when the kept points were taken: present, and spanning more
// than 0.1 ms (a sweep takes 50-200 ms). A field that is constant (drivers that leave it at 0, or
// copy the message stamp into every point) carries no timing: the azimuth gives better times.
// Clouds that were deskewed already need `deskew: false`, with or without a time field.
bool sweep_timed(const RawCloud& cloud, const std::vector<std::uint8_t>& keep) {
  if (cloud.time.size() != cloud.xyz.size()) return false;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (size_t i = 0; i < keep.size(); ++i) {
    if (!keep[i]) continue;
    lo = std::min(lo, cloud.time[i]);
    hi = std::max(hi, cloud.time[i]);
  }
  return hi - lo > 1e-4;
}

}  // namespace

size_t count_usable_points(const RawCloud& cloud, const OrganizeOptions& options) {
  const std::vector<std::uint8_t> keep = kept_points(cloud, options);
  return static_cast<size_t>(std::count(keep.begin(), keep.end(), std::uint8_t{1}));
}

void normalize_times(RawCloud& cloud) {
  if (cloud.time.empty()) return;
  // Units: a sweep lasts 20 ms to 1 s. Times of real returns spanning more than a second are
  // in smaller units than their type suggested (a float field in ns, us or ms): rescale them
  // by the power of 1000 that brings the span to (1 ms, 1 s], rather than deskew with times
  // a million times too long.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (size_t i = 0; i < cloud.time.size() && i < cloud.xyz.size(); ++i) {
    if (std::isfinite(cloud.time[i]) && usable_point(cloud.xyz[i])) {
      lo = std::min(lo, cloud.time[i]);
      hi = std::max(hi, cloud.time[i]);
    }
  }
  if (hi - lo > 1.0) {
    for (const double scale : {1e-3, 1e-6, 1e-9}) {
      const double span = (hi - lo) * scale;
      if (span > 1e-3 && span <= 1.0) {
        for (double& t : cloud.time) t *= scale;
        break;
      }
    }
  }
  double first = std::numeric_limits<double>::quiet_NaN();
  for (double t : cloud.time) {
    if (std::isfinite(t)) {
      first = t;
      break;
    }
  }
  if (!std::isfinite(first)) return;
  if (first > 1e5) {  // absolute stamps: make them relative to the cloud stamp (or the earliest)
    double earliest = std::numeric_limits<double>::infinity();
    for (double t : cloud.time) {
      if (std::isfinite(t)) earliest = std::min(earliest, t);
    }
    if (cloud.stamp <= 0.0) cloud.stamp = earliest;
    for (double& t : cloud.time) t -= cloud.stamp;
  }
  double earliest = std::numeric_limits<double>::infinity();
  for (double t : cloud.time) {
    if (std::isfinite(t)) earliest = std::min(earliest, t);
  }
  if (earliest < -2e-6) {  // stamped at the sweep end (or middle): move the stamp to the start
    cloud.stamp += earliest;
    for (double& t : cloud.time) t -= earliest;
  }
}

form::Scan organize(const RawCloud& cloud, const OrganizeOptions& options) {
  const size_t n = cloud.xyz.size();
  if (n == 0) fail(cloud, "empty point cloud");
  if (!cloud.ring.empty() && cloud.ring.size() != n) fail(cloud, "ring field has " + std::to_string(cloud.ring.size()) + " values for " + std::to_string(n) + " points");
  if (!cloud.column.empty() && cloud.column.size() != n) fail(cloud, "column field has " + std::to_string(cloud.column.size()) + " values for " + std::to_string(n) + " points");
  if (!cloud.time.empty() && cloud.time.size() != n) fail(cloud, "time field has " + std::to_string(cloud.time.size()) + " values for " + std::to_string(n) + " points");
  if (options.rows < 0 || options.cols < 0) fail(cloud, "negative rows or cols option");

  const std::vector<std::uint8_t> keep = kept_points(cloud, options);
  const bool timed = !cloud.instantaneous && sweep_timed(cloud, keep);

  // ---- rows
  std::vector<int> row;
  const int rows = assign_rows(cloud, keep, options.rows, row);
  const bool organized_buffer = cloud.ring.empty() && cloud.rows > 0 && cloud.cols > 0 &&
                                n == static_cast<size_t>(cloud.rows) * static_cast<size_t>(cloud.cols);

  // ---- columns
  std::vector<int> col(n, -1);
  int cols = options.cols > 0 ? options.cols : cloud.cols;
  bool need_azimuth = true;
  if (!cloud.column.empty() && (options.cols <= 0 || options.cols == cloud.cols)) {
    int max_col = -1;
    for (int c : cloud.column) {
      if (c < 0) fail(cloud, "negative column " + std::to_string(c));
      max_col = std::max(max_col, c);
    }
    if (cols <= 0) cols = max_col + 1;
    if (max_col >= cols) fail(cloud, "column " + std::to_string(max_col) + " out of range for " + std::to_string(cols) + " columns");
    col = cloud.column;
    need_azimuth = false;
  } else if (organized_buffer && (options.cols <= 0 || options.cols == cloud.cols)) {
    for (size_t i = 0; i < n; ++i) col[i] = static_cast<int>(i % static_cast<size_t>(cloud.cols));
    cols = cloud.cols;
    need_azimuth = false;
  } else if (!cloud.ring.empty() && n % static_cast<size_t>(rows) == 0) {
    // All points present (dropped returns kept as zeros): the rank within a ring is the column,
    // whatever the ring interleaving (row-major, column-major, firing order).
    const int per_ring = static_cast<int>(n / static_cast<size_t>(rows));
    std::vector<int> count(static_cast<size_t>(rows), 0);
    for (size_t i = 0; i < n; ++i) ++count[static_cast<size_t>(row[i])];
    const bool uniform = std::all_of(count.begin(), count.end(), [&](int c) { return c == per_ring; });
    if (uniform && (cols <= 0 || cols == per_ring)) {
      std::fill(count.begin(), count.end(), 0);
      for (size_t i = 0; i < n; ++i) col[i] = count[static_cast<size_t>(row[i])]++;
      cols = per_ring;
      need_azimuth = false;
    }
  }

  // Per-ring storage sequences of kept points: they vote the spin direction.
  const std::vector<std::vector<size_t>> per_row = rows_to_lists(row, keep, rows);
  Spin spin;
  const bool need_spin = need_azimuth || !timed;
  if (need_spin) {
    spin.direction = spin_direction(cloud.xyz, per_row);
    // The sweep starts at the earliest point when times are known, else where the scanlines
    // start (a ring's first stored return may come late: sky straight ahead).
    size_t first = n;
    for (size_t i = 0; i < n && first == n; ++i) {
      if (keep[i]) first = i;
    }
    if (timed) {
      for (size_t i = 0; i < n; ++i) {
        if (keep[i] && first < n && cloud.time[i] < cloud.time[first]) first = i;
      }
      if (first < n) spin.start = azimuth(cloud.xyz[first]);
    } else if (first < n) {
      spin.start = earliest_ring_start(cloud.xyz, per_row, azimuth(cloud.xyz[first]), spin.direction);
    }
  }
  if (need_azimuth) {
    const std::vector<double> az = azimuths(cloud.xyz, keep);
    if (cols <= 0) cols = columns_from_azimuth_step(az, per_row, spin);
    if (cols <= 0) {  // too few returns to see the firing step
      std::vector<double> sizes;
      for (const auto& r : per_row) {
        if (!r.empty()) sizes.push_back(static_cast<double>(r.size()));
      }
      if (sizes.empty()) fail(cloud, "no valid point");
      std::nth_element(sizes.begin(), sizes.begin() + static_cast<long>(sizes.size() / 2), sizes.end());
      cols = infer_columns(sizes[sizes.size() / 2]);
    }
    bin_columns(az, per_row, spin, cols, col);
  }
  if (cols > 65536 || static_cast<size_t>(rows) * static_cast<size_t>(cols) > (size_t{1} << 24)) {
    fail(cloud, "implausible grid " + std::to_string(rows) + " x " + std::to_string(cols));
  }

  // ---- scatter; a cell hit twice keeps the closest point
  const size_t cells = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  std::vector<Eigen::Vector3f> points(cells, Eigen::Vector3f::Zero());
  std::vector<float> times(cells, 0.0f);
  std::vector<float> best(cells, std::numeric_limits<float>::infinity());
  const double period = 1.0 / (options.rate_hz > 0 ? options.rate_hz : 10.0);
  for (size_t i = 0; i < n; ++i) {
    if (!keep[i] || row[i] < 0 || col[i] < 0) continue;
    const size_t cell = static_cast<size_t>(row[i]) * static_cast<size_t>(cols) + static_cast<size_t>(col[i]);
    const float r2 = cloud.xyz[i].squaredNorm();
    if (r2 >= best[cell]) continue;
    best[cell] = r2;
    points[cell] = cloud.xyz[i];
    if (cloud.instantaneous) continue;  // times stay 0
    times[cell] = !timed ? static_cast<float>(spin.relative(azimuth(cloud.xyz[i])) / kTwoPi * period)
                                     : static_cast<float>(cloud.time[i]);
  }
  try {
    return form::make_scan(rows, cols, std::move(points), std::move(times));
  } catch (const form::Error& e) {
    fail(cloud, e.what());
  }
}

}  // namespace form::io
