// Rows of a decoded sweep (the rules in organize.hpp): the scanline of every point.
#include "form_io/scanline_rows.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "form/error.hpp"
#include "form_io/azimuth.hpp"
#include "form_io/column_binning.hpp"
#include "form_io/organize.hpp"

namespace form::io {

[[noreturn]] void fail(const RawCloud& cloud, const std::string& problem) {
  throw form::Error((cloud.origin.empty() ? std::string("point cloud") : cloud.origin) + ": " + problem);
}

std::vector<double> azimuths(const std::vector<Eigen::Vector3f>& xyz, const std::vector<std::uint8_t>& keep) {
  std::vector<double> az(xyz.size(), 0.0);
  for (size_t i = 0; i < xyz.size(); ++i) {
    if (keep[i]) az[i] = azimuth(xyz[i]);
  }
  return az;
}

std::vector<std::vector<size_t>> rows_to_lists(const std::vector<int>& row, const std::vector<std::uint8_t>& keep, int rows) {
  std::vector<std::vector<size_t>> lists(static_cast<size_t>(std::max(rows, 0)));
  for (size_t i = 0; i < row.size(); ++i) {
    if (keep[i] && row[i] >= 0 && row[i] < rows) lists[static_cast<size_t>(row[i])].push_back(i);
  }
  return lists;
}

namespace {

// Row of each ring, so that row 0 is the top scanline: identity when the rings already go
// down, flipped when a driver numbers them from the bottom, sorted by mean elevation when the
// numbering is a firing order (e.g. VLP-16 laser ids). Rings with fewer than 5 points keep
// their number.
std::vector<int> rows_by_elevation(const RawCloud& cloud, const std::vector<std::uint8_t>& keep, int rows) {
  std::vector<double> sum(static_cast<size_t>(rows), 0.0);
  std::vector<int> count(static_cast<size_t>(rows), 0);
  for (size_t i = 0; i < cloud.xyz.size(); ++i) {
    if (!keep[i]) continue;
    sum[static_cast<size_t>(cloud.ring[i])] += elevation(cloud.xyz[i]);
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
    const double e = elevation(xyz[i]);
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
    elevations[static_cast<size_t>(row[i])].push_back(elevation(xyz[i]));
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

int assign_rows(const RawCloud& cloud, const std::vector<std::uint8_t>& keep, int rows_option, std::vector<int>& row) {
  const size_t n = cloud.xyz.size();
  const bool organized_buffer = cloud.ring.empty() && cloud.rows > 0 && cloud.cols > 0 &&
                                n == static_cast<size_t>(cloud.rows) * static_cast<size_t>(cloud.cols);
  row.assign(n, -1);
  int rows = rows_option > 0 ? rows_option : cloud.rows;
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
    if (rows_option > 0 && rows_option != cloud.rows) {
      fail(cloud, "rows option " + std::to_string(rows_option) + " differs from the organized cloud's " + std::to_string(cloud.rows));
    }
    for (size_t i = 0; i < n; ++i) row[i] = static_cast<int>(i / static_cast<size_t>(cloud.cols));
    rows = cloud.rows;
  } else if (!cloud.beam_elevation.empty()) {
    if (rows_option > 0 && rows_option != static_cast<int>(cloud.beam_elevation.size())) {
      fail(cloud, "rows option " + std::to_string(rows_option) + " differs from the " +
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
  return rows;
}

}  // namespace form::io
