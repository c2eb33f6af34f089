// Scanline recovery for clouds without a ring field: from the storage order (azimuth wraps)
// or from elevation clusters. See organize.hpp.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <vector>

#include "form_io/azimuth.hpp"
#include "form_io/organize.hpp"

namespace form::io {
namespace {

double elevation_of(const Eigen::Vector3f& p) {
  const double x = p.x(), y = p.y();
  return fast_atan2(static_cast<double>(p.z()), std::sqrt(x * x + y * y));
}

// Median elevation of the first points of a ring (storage positions [begin, end) of `order`)
// within 10 degrees after the cut; NaN with fewer than 3 such points.
double start_elevation(const std::vector<Eigen::Vector3f>& xyz, const std::vector<size_t>& order, size_t begin, size_t end,
                       const Spin& cut) {
  std::vector<double> e;
  for (size_t k = begin; k < end && e.size() < 32; ++k) {
    if (cut.relative(azimuth(xyz[order[k]])) < 10.0 * kPi / 180.0) e.push_back(elevation_of(xyz[order[k]]));
  }
  if (e.size() < 3) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(e.begin(), e.begin() + static_cast<long>(e.size() / 2), e.end());
  return e[e.size() / 2];
}

// The cut sits just before the first stored point. When the top ring has no return there (sky
// straight ahead), the other rings really start earlier, and their first points end up at the
// tail of the ring above. All rings share one true start, between the last stored point (the
// bottom ring's end) and the cut: pick the start there that best gives each tail point the
// elevation of the ring that starts just after the cut (compared there, not with whole-ring
// medians, as a tilted sensor's rings wave in elevation), and hand the tails past it to the
// next ring. Only a clear gain moves anything.
void move_heads_cut_off_by_a_late_start(const std::vector<Eigen::Vector3f>& xyz, const std::vector<size_t>& order,
                                        const Spin& cut, std::vector<int>& ring) {
  const int rings = order.empty() ? 0 : ring[order.back()] + 1;
  if (rings < 2) return;
  std::vector<size_t> begin(static_cast<size_t>(rings), order.size()), end(static_cast<size_t>(rings), 0);
  for (size_t k = 0; k < order.size(); ++k) {
    const size_t r = static_cast<size_t>(ring[order[k]]);
    begin[r] = std::min(begin[r], k);
    end[r] = k + 1;
  }
  std::vector<double> start(static_cast<size_t>(rings));
  for (size_t r = 0; r < start.size(); ++r) start[r] = start_elevation(xyz, order, begin[r], end[r], cut);
  const double window = std::min(kPi, kTwoPi - cut.relative(azimuth(xyz[order.back()])));
  struct Tail {
    double rel;      // azimuth after the cut, in the window before it
    double gain;     // elevation distance to the own ring minus to the next one [rad]
    double spacing;  // |own - next| start elevation
  };
  std::vector<Tail> tails;
  for (int r = 0; r + 1 < rings; ++r) {
    const double own = start[static_cast<size_t>(r)], next = start[static_cast<size_t>(r + 1)];
    const bool known = std::isfinite(own) && std::isfinite(next);
    for (size_t k = end[static_cast<size_t>(r)]; k-- > begin[static_cast<size_t>(r)];) {
      const double rel = cut.relative(azimuth(xyz[order[k]]));
      if (rel < kTwoPi - window) break;
      const double e = elevation_of(xyz[order[k]]);
      tails.push_back(known ? Tail{rel, std::abs(e - own) - std::abs(e - next), std::abs(own - next)} : Tail{rel, 0.0, 0.0});
    }
  }
  if (tails.empty()) return;
  // Candidate starts from the cut backwards: moving every tail point past the start.
  std::sort(tails.begin(), tails.end(), [](const Tail& a, const Tail& b) { return a.rel > b.rel; });
  double gain = 0.0, spacing = 0.0, best = 0.0, best_spacing = 0.0, threshold = kTwoPi;
  for (const Tail& t : tails) {
    gain += t.gain;
    spacing += t.spacing;
    if (gain > best) best = gain, best_spacing = spacing, threshold = t.rel;
  }
  // Clear gain: the moved points sit nearer the next ring by half the ring spacing on average.
  if (best < 0.5 * best_spacing || threshold >= kTwoPi) return;
  for (int r = 0; r + 1 < rings; ++r) {
    for (size_t k = end[static_cast<size_t>(r)]; k-- > begin[static_cast<size_t>(r)];) {
      if (cut.relative(azimuth(xyz[order[k]])) < threshold) break;
      ring[order[k]] = r + 1;
    }
  }
}

// Where the scanlines start, from the storage order alone: every ring of a row-major sweep
// begins at the sweep start, so where consecutive returns step to another beam (elevation
// changing by more than 0.1 degree) the azimuth of the second one votes for it. Returns the
// earliest vote near the densest 1-degree bin (with its neighbours) when that bin holds at
// least 3 votes and 40 % of all; NaN otherwise. It finds the start when the first stored ring
// begins late (sky there, or nothing but a few returns at the end of the turn), where the first
// stored point says nothing about it.
double start_from_beam_steps(const std::vector<Eigen::Vector3f>& xyz, const std::vector<size_t>& order, double direction) {
  constexpr double kBeamStep = 0.1 * kPi / 180.0;
  constexpr int kBins = 360;
  std::vector<double> votes;
  std::vector<int> count(kBins, 0);
  double previous = elevation_of(xyz[order[0]]);
  for (size_t k = 1; k < order.size(); ++k) {
    const double e = elevation_of(xyz[order[k]]);
    if (std::abs(e - previous) > kBeamStep) {
      const double a = wrap_two_pi(azimuth(xyz[order[k]]));
      votes.push_back(a);
      ++count[static_cast<size_t>(std::min(kBins - 1, static_cast<int>(a / kTwoPi * kBins)))];
    }
    previous = e;
  }
  if (votes.size() < 3) return std::numeric_limits<double>::quiet_NaN();
  int best = 0, best_votes = -1;
  for (int b = 0; b < kBins; ++b) {
    const int v = count[static_cast<size_t>((b + kBins - 1) % kBins)] + count[static_cast<size_t>(b)] +
                  count[static_cast<size_t>((b + 1) % kBins)];
    if (v > best_votes) best_votes = v, best = b;
  }
  // Beams whose elevation depends on range (vertical offsets, HDL-64E) also step at every object
  // edge: there the votes scatter and no bin holds 40 % of them, and the start is not voted.
  if (best_votes < 3 || best_votes < 0.4 * static_cast<double>(votes.size())) return std::numeric_limits<double>::quiet_NaN();
  // The earliest vote (in the spin direction) of the densest bins: the cut must precede every
  // ring's first return.
  const double centre = (best + 0.5) * kTwoPi / kBins;
  double earliest = kTwoPi;
  for (double a : votes) {
    const double d = direction * wrap_pi(a - centre);
    if (std::abs(d) <= 1.5 * kTwoPi / kBins) earliest = std::min(earliest, d);
  }
  return wrap_pi(centre + direction * earliest);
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
  // A first ring that starts late (more than 10 degrees after where the rings start) would put
  // the cut inside every other ring: cut where they start instead.
  const double voted = start_from_beam_steps(xyz, order, spin.direction);
  if (std::isfinite(voted) && std::abs(wrap_pi(spin.start - voted)) > 10.0 * kPi / 180.0) spin.start = voted;
  // Cut half a typical step before the start (the first point, or the voted start): the first
  // points of later rings may sit a hair before it (float rounding, beam offsets) and must not
  // fall into the previous ring.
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
    elevation[i] = form::io::elevation(xyz[i]);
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
