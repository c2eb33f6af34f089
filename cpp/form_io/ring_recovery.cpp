// Scanline recovery for clouds without a ring field: from the storage order (azimuth wraps)
// or from elevation clusters. See organize.hpp.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <vector>

#include "form_io/azimuth.hpp"
#include "form_io/organize.hpp"

namespace form::io {
namespace {

double elevation_of(const Eigen::Vector3f& p) {
  return std::atan2(static_cast<double>(p.z()), std::hypot(static_cast<double>(p.x()), p.y()));
}

// The cut sits just before the first stored point. When the top ring has no return there (sky
// straight ahead), the other rings really start earlier, and their first points end up at the
// tail of the ring above. Such a head is a suffix of that ring in storage order, lies in the last
// half turn before the cut and has the next ring's elevation: per ring, move the suffix that
// lowers the summed distance to the ring medians the most (none when nothing does).
void move_heads_cut_off_by_a_late_start(const std::vector<Eigen::Vector3f>& xyz, const std::vector<size_t>& order,
                                        const Spin& cut, std::vector<int>& ring) {
  const int rings = order.empty() ? 0 : ring[order.back()] + 1;
  if (rings < 2) return;
  std::vector<std::vector<double>> elevations(static_cast<size_t>(rings));
  for (size_t i : order) elevations[static_cast<size_t>(ring[i])].push_back(elevation_of(xyz[i]));
  std::vector<double> median(static_cast<size_t>(rings), 0.0);
  for (int r = 0; r < rings; ++r) {
    std::vector<double>& e = elevations[static_cast<size_t>(r)];
    if (e.empty()) return;
    std::nth_element(e.begin(), e.begin() + static_cast<long>(e.size() / 2), e.end());
    median[static_cast<size_t>(r)] = e[e.size() / 2];
  }
  // Storage positions in `order` where each ring ends (one past its last point).
  std::vector<size_t> end(static_cast<size_t>(rings), 0);
  for (size_t k = 0; k < order.size(); ++k) end[static_cast<size_t>(ring[order[k]])] = k + 1;
  for (int r = 0; r + 1 < rings; ++r) {
    const double own = median[static_cast<size_t>(r)], next = median[static_cast<size_t>(r + 1)];
    double sum = 0.0, best = 0.0;
    size_t best_start = end[static_cast<size_t>(r)];
    for (size_t k = end[static_cast<size_t>(r)]; k-- > 0 && ring[order[k]] == r;) {
      const Eigen::Vector3f& p = xyz[order[k]];
      if (cut.relative(azimuth(p)) < kPi) break;  // a head lies in the last half turn before the cut
      const double e = elevation_of(p);
      sum += std::abs(e - next) - std::abs(e - own);
      if (sum < best) best = sum, best_start = k;
    }
    for (size_t k = best_start; k < end[static_cast<size_t>(r)]; ++k) ring[order[k]] = r + 1;
  }
}

}  // namespace

std::vector<int> rings_from_azimuth_wraps(const std::vector<Eigen::Vector3f>& xyz, int min_segment) {
  std::vector<int> ring(xyz.size(), -1);
  std::vector<size_t> order;  // usable points in storage order
  order.reserve(xyz.size());
  for (size_t i = 0; i < xyz.size(); ++i) {
    if (usable_point(xyz[i])) order.push_back(i);
  }
  if (order.empty()) return ring;
  Spin spin = spin_from_sequence(xyz, order);
  // Cut half a typical step before the first point: the first points of later rings may sit a
  // hair before it (float rounding, beam offsets) and must not fall into the previous ring.
  std::vector<double> steps;
  for (size_t k = 1; k < order.size(); k += std::max<size_t>(1, order.size() / 4096)) {
    const double d = std::abs(wrap_pi(azimuth(xyz[order[k]]) - azimuth(xyz[order[k - 1]])));
    if (d > 0.0 && d < 10.0 * kPi / 180.0) steps.push_back(d);
  }
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
    spin.start -= spin.direction * 0.5 * steps[steps.size() / 2];
  }

  // Segment starts: where the azimuth from the sweep start drops by more than half a turn.
  std::vector<size_t> starts{0};
  double previous = spin.relative(azimuth(xyz[order[0]]));
  for (size_t k = 1; k < order.size(); ++k) {
    const double a = spin.relative(azimuth(xyz[order[k]]));
    if (a - previous < -kPi) starts.push_back(k);
    previous = a;
  }
  // Merge short segments (a few stray points at a ring end) into their predecessor; a short
  // first segment merges into the next one.
  std::vector<size_t> merged;
  for (size_t s = 0; s < starts.size(); ++s) {
    const size_t end = s + 1 < starts.size() ? starts[s + 1] : order.size();
    const bool short_segment = end - starts[s] < static_cast<size_t>(std::max(1, min_segment));
    if (merged.empty() || !short_segment) merged.push_back(starts[s]);
  }
  if (merged.size() > 1 && (merged[1] - merged[0]) < static_cast<size_t>(min_segment)) {
    merged.erase(merged.begin() + 1);
  }
  int r = -1;
  size_t next = 0;
  for (size_t k = 0; k < order.size(); ++k) {
    if (next < merged.size() && k == merged[next]) {
      ++r;
      ++next;
    }
    ring[order[k]] = r;
  }
  move_heads_cut_off_by_a_late_start(xyz, order, spin, ring);
  return ring;
}

std::vector<int> rings_from_elevation(const std::vector<Eigen::Vector3f>& xyz, int rows) {
  std::vector<int> ring(xyz.size(), -1);
  std::vector<size_t> order;
  std::vector<double> elevation(xyz.size(), 0.0);
  for (size_t i = 0; i < xyz.size(); ++i) {
    if (!usable_point(xyz[i])) continue;
    const Eigen::Vector3f& p = xyz[i];
    elevation[i] = std::atan2(static_cast<double>(p.z()), std::hypot(static_cast<double>(p.x()), p.y()));
    order.push_back(i);
  }
  if (order.empty()) return ring;
  // Highest first, so row 0 is the top scanline.
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return elevation[a] > elevation[b]; });
  const size_t n = order.size();
  // A cluster must hold a reasonable share of the points, so lone outliers do not become rings.
  const size_t expected_rows = rows > 0 ? static_cast<size_t>(rows) : 64;
  const size_t min_size = std::max<size_t>(1, n / (expected_rows * 20));
  std::vector<size_t> gaps(n > 0 ? n - 1 : 0);  // gap k lies between order[k] and order[k + 1]
  std::iota(gaps.begin(), gaps.end(), size_t{0});
  auto gap = [&](size_t k) { return elevation[order[k]] - elevation[order[k + 1]]; };
  std::sort(gaps.begin(), gaps.end(), [&](size_t a, size_t b) { return gap(a) > gap(b); });
  const double min_gap = rows > 0 ? 0.0 : 0.25 * kPi / 180.0;
  std::set<size_t> cuts{0, n};  // cluster boundaries as positions in `order`
  const size_t wanted = rows > 0 ? static_cast<size_t>(rows - 1) : n;
  for (size_t k : gaps) {
    if (cuts.size() - 2 >= wanted || gap(k) <= min_gap) break;
    const size_t cut = k + 1;
    auto hi = cuts.upper_bound(cut);
    auto lo = std::prev(hi);
    if (cut - *lo >= min_size && *hi - cut >= min_size) cuts.insert(cut);
  }
  int r = -1;
  for (size_t k = 0; k < n; ++k) {
    if (cuts.count(k)) ++r;
    ring[order[k]] = r;
  }
  return ring;
}

int infer_columns(double median_points_per_ring) {
  if (!(median_points_per_ring > 0.0)) return 1;
  int power = 1;
  while (power < median_points_per_ring) power *= 2;
  if (power <= 1.25 * median_points_per_ring) return power;
  return static_cast<int>(std::ceil(median_points_per_ring / 256.0)) * 256;
}

}  // namespace form::io
