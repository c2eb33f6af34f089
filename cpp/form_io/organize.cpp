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

namespace form::io {
namespace {

[[noreturn]] void fail(const RawCloud& cloud, const std::string& problem) {
  throw form::Error((cloud.origin.empty() ? std::string("point cloud") : cloud.origin) + ": " + problem);
}

// Row of each ring, so that row 0 is the top scanline: identity when the rings already go
// down, flipped when a driver numbers them from the bottom, sorted by mean elevation when the
// numbering is a firing order (e.g. VLP-16 laser ids). Rings with fewer than 5 points keep
// their number.
std::vector<int> rows_by_elevation(const RawCloud& cloud, const std::vector<std::uint8_t>& keep, int rows) {
  std::vector<double> sum(static_cast<size_t>(rows), 0.0);
  std::vector<int> count(static_cast<size_t>(rows), 0);
  for (size_t i = 0; i < cloud.xyz.size(); ++i) {
    if (!keep[i]) continue;
    const Eigen::Vector3f& p = cloud.xyz[i];
    sum[static_cast<size_t>(cloud.ring[i])] += std::atan2(static_cast<double>(p.z()), std::hypot(static_cast<double>(p.x()), p.y()));
    ++count[static_cast<size_t>(cloud.ring[i])];
  }
  std::vector<int> measured;  // ring ids with enough points, ascending
  for (int r = 0; r < rows; ++r) {
    if (count[static_cast<size_t>(r)] >= 5) measured.push_back(r);
  }
  auto elevation = [&](int r) { return sum[static_cast<size_t>(r)] / count[static_cast<size_t>(r)]; };
  bool down = true, up = true;
  for (size_t k = 1; k < measured.size(); ++k) {
    down = down && elevation(measured[k]) <= elevation(measured[k - 1]);
    up = up && elevation(measured[k]) >= elevation(measured[k - 1]);
  }
  std::vector<int> row(static_cast<size_t>(rows));
  for (int r = 0; r < rows; ++r) row[static_cast<size_t>(r)] = r;
  if (down || measured.size() < 2) return row;
  if (up) {
    for (int r = 0; r < rows; ++r) row[static_cast<size_t>(r)] = rows - 1 - r;
    return row;
  }
  std::vector<int> sorted = measured;
  std::stable_sort(sorted.begin(), sorted.end(), [&](int a, int b) { return elevation(a) > elevation(b); });
  for (size_t k = 0; k < sorted.size(); ++k) row[static_cast<size_t>(sorted[k])] = measured[k];
  return row;
}

// Recovered rings are plausible when the storage order really walks around each ring: most
// steps move forward by a small angle.
bool wraps_look_like_rings(const RawCloud& cloud, const std::vector<int>& ring) {
  std::vector<size_t> order;
  for (size_t i = 0; i < ring.size(); ++i) {
    if (ring[i] >= 0) order.push_back(i);
  }
  if (order.size() < 2 || ring[order.back()] < 1) return false;
  const double direction = spin_direction(cloud.xyz, {order});
  size_t forward = 0, steps = 0;
  for (size_t k = 1; k < order.size(); ++k) {
    if (ring[order[k]] != ring[order[k - 1]]) continue;
    const double d = direction * wrap_pi(azimuth(cloud.xyz[order[k]]) - azimuth(cloud.xyz[order[k - 1]]));
    ++steps;
    forward += (d >= 0.0 && d < 10.0 * kPi / 180.0) ? 1 : 0;
  }
  return steps > 0 && forward >= 0.8 * static_cast<double>(steps);
}

// Row of the nearest beam by elevation; -1 for unusable points.
std::vector<int> rows_from_beam_table(const std::vector<Eigen::Vector3f>& xyz, const std::vector<double>& beams) {
  std::vector<int> row(xyz.size(), -1);
  for (size_t i = 0; i < xyz.size(); ++i) {
    if (!usable_point(xyz[i])) continue;
    const Eigen::Vector3f& p = xyz[i];
    const double e = std::atan2(static_cast<double>(p.z()), std::hypot(static_cast<double>(p.x()), p.y()));
    double best = std::numeric_limits<double>::infinity();
    for (size_t b = 0; b < beams.size(); ++b) {
      const double d = std::abs(e - beams[b]);
      if (d < best) best = d, row[i] = static_cast<int>(b);
    }
  }
  return row;
}

// With `rows` known but fewer scanlines found, the missing ones saw nothing at all (sky): a gap
// between found rings about k times the local ring spacing (the wider neighbouring gap) hides
// k - 1 of them; the others were above the top ring. Renumbers `row` accordingly; leaves it as
// it is when the found rings are not ordered by elevation.
void make_room_for_empty_scanlines(const std::vector<Eigen::Vector3f>& xyz, std::vector<int>& row, int found, int rows) {
  std::vector<std::vector<double>> elevations(static_cast<size_t>(found));
  for (size_t i = 0; i < xyz.size(); ++i) {
    if (row[i] < 0) continue;
    const Eigen::Vector3f& p = xyz[i];
    elevations[static_cast<size_t>(row[i])].push_back(std::atan2(static_cast<double>(p.z()), std::hypot(static_cast<double>(p.x()), p.y())));
  }
  std::vector<double> median;
  for (std::vector<double>& e : elevations) {
    if (e.empty()) return;
    std::nth_element(e.begin(), e.begin() + static_cast<long>(e.size() / 2), e.end());
    median.push_back(e[e.size() / 2]);
  }
  std::vector<double> gap;
  for (size_t k = 1; k < median.size(); ++k) {
    gap.push_back(median[k - 1] - median[k]);
    if (gap.back() <= 0.0) return;
  }
  int missing = rows - found;
  std::vector<int> hidden(gap.size(), 0);  // empty rows inside gap k
  for (size_t k = 0; k < gap.size() && missing > 0; ++k) {
    const double local = std::max(k > 0 ? gap[k - 1] : 0.0, k + 1 < gap.size() ? gap[k + 1] : 0.0);
    if (local <= 0.0) continue;
    hidden[k] = std::min(missing, std::max(0, static_cast<int>(std::lround(gap[k] / local)) - 1));
    missing -= hidden[k];
  }
  std::vector<int> new_row(static_cast<size_t>(found));
  int next = missing;  // the rest sit above the top ring
  for (size_t k = 0; k < new_row.size(); ++k) {
    new_row[k] = next;
    next += 1 + (k < hidden.size() ? hidden[k] : 0);
  }
  for (int& r : row) {
    if (r >= 0) r = new_row[static_cast<size_t>(r)];
  }
}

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

// Azimuth of each kept point (0 for the others).
std::vector<double> azimuths(const std::vector<Eigen::Vector3f>& xyz, const std::vector<std::uint8_t>& keep) {
  std::vector<double> az(xyz.size(), 0.0);
  for (size_t i = 0; i < xyz.size(); ++i) {
    if (keep[i]) az[i] = azimuth(xyz[i]);
  }
  return az;
}

// The kept points of each of `rows` rows.
std::vector<std::vector<size_t>> rows_to_lists(const std::vector<int>& row, const std::vector<std::uint8_t>& keep, int rows) {
  std::vector<std::vector<size_t>> lists(static_cast<size_t>(std::max(rows, 0)));
  for (size_t i = 0; i < row.size(); ++i) {
    if (keep[i] && row[i] >= 0 && row[i] < rows) lists[static_cast<size_t>(row[i])].push_back(i);
  }
  return lists;
}

// A scanline whose first return comes late (sky straight ahead) after one that also ended late
// does not wrap: the storage order merges the two. Merged beams share azimuth cells, so when one
// recovered scanline shares far more of its cells than the sweep does on average (some sensors'
// returns crowd a cell everywhere: KITTI's 8 %), elevation clusters (gaps over 0.25 degrees)
// that share at most half as many cells replace `row` and `found`.
void split_merged_scanlines(const std::vector<Eigen::Vector3f>& xyz, const std::vector<std::uint8_t>& keep, int rows,
                            std::vector<int>& row, int& found) {
  const std::vector<double> az = azimuths(xyz, keep);
  const std::vector<std::vector<size_t>> wraps = rows_to_lists(row, keep, found);
  const int firings = columns_from_azimuth_step(az, wraps, Spin{});
  const std::vector<size_t> shared = shared_cells(az, wraps, firings);
  const auto total = [](const std::vector<size_t>& v) { return std::accumulate(v.begin(), v.end(), size_t{0}); };
  const double kept = static_cast<double>(std::count(keep.begin(), keep.end(), std::uint8_t{1}));
  const double mean_share = static_cast<double>(total(shared)) / std::max(1.0, kept);
  bool merged = false;
  for (size_t r = 0; r < wraps.size(); ++r) {
    const double share = static_cast<double>(shared[r]) / static_cast<double>(std::max<size_t>(1, wraps[r].size()));
    merged = merged || (shared[r] >= 10 && share > std::max(0.2, 3.0 * mean_share));
  }
  if (!merged) return;
  std::vector<int> by_elevation = rings_from_elevation(xyz, 0);
  const int clusters = 1 + *std::max_element(by_elevation.begin(), by_elevation.end());
  if (rows > 0 && clusters > rows) return;
  if (2 * total(shared_cells(az, rows_to_lists(by_elevation, keep, clusters), firings)) >= total(shared)) return;
  row = std::move(by_elevation);
  found = clusters;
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
  const bool organized_buffer = cloud.ring.empty() && cloud.rows > 0 && cloud.cols > 0 &&
                                n == static_cast<size_t>(cloud.rows) * static_cast<size_t>(cloud.cols);
  std::vector<int> row(n, -1);
  int rows = options.rows > 0 ? options.rows : cloud.rows;
  if (!cloud.ring.empty()) {
    int max_ring = -1;
    for (int r : cloud.ring) {
      if (r < 0) fail(cloud, "negative ring " + std::to_string(r));
      max_ring = std::max(max_ring, r);
    }
    if (rows <= 0) rows = max_ring + 1;
    if (rows > 4096) fail(cloud, "implausible number of rows " + std::to_string(rows) + " (ring field corrupt?)");
    if (max_ring >= rows) fail(cloud, "ring " + std::to_string(max_ring) + " out of range for " + std::to_string(rows) + " rows");
    const std::vector<int> ring_row = rows_by_elevation(cloud, keep, rows);
    for (size_t i = 0; i < n; ++i) row[i] = ring_row[static_cast<size_t>(cloud.ring[i])];
  } else if (organized_buffer) {
    if (options.rows > 0 && options.rows != cloud.rows) {
      fail(cloud, "rows option " + std::to_string(options.rows) + " differs from the organized cloud's " + std::to_string(cloud.rows));
    }
    for (size_t i = 0; i < n; ++i) row[i] = static_cast<int>(i / static_cast<size_t>(cloud.cols));
    rows = cloud.rows;
  } else if (!cloud.beam_elevation.empty()) {
    if (options.rows > 0 && options.rows != static_cast<int>(cloud.beam_elevation.size())) {
      fail(cloud, "rows option " + std::to_string(options.rows) + " differs from the " +
                      std::to_string(cloud.beam_elevation.size()) + " beams of the sensor's beam table");
    }
    rows = static_cast<int>(cloud.beam_elevation.size());
    row = rows_from_beam_table(cloud.xyz, cloud.beam_elevation);
  } else {
    row = rings_from_azimuth_wraps(cloud.xyz);
    int found = 1 + *std::max_element(row.begin(), row.end());
    if (!wraps_look_like_rings(cloud, row) || (rows > 0 && found > rows)) {
      row = rings_from_elevation(cloud.xyz, rows);
      found = 1 + *std::max_element(row.begin(), row.end());
    } else if (found > 1) {
      split_merged_scanlines(cloud.xyz, keep, rows, row, found);
    }
    if (found <= 0) fail(cloud, "no valid point");
    if (rows <= 0) rows = found;
    if (found < rows) make_room_for_empty_scanlines(cloud.xyz, row, found, rows);
  }
  if (rows > 4096) fail(cloud, "implausible number of rows " + std::to_string(rows));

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
