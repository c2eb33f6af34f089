#include "form/voxel_map.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <array>
#include <cmath>

namespace form {
namespace {
// 21 bits per axis: +-1M voxels, i.e. +-800 km at 0.8 m voxels.
constexpr std::int64_t kOffset = 1 << 20;
constexpr std::uint64_t kMask = (1u << 21) - 1;

std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
  return (static_cast<std::uint64_t>(x + kOffset) & kMask) | ((static_cast<std::uint64_t>(y + kOffset) & kMask) << 21) |
         ((static_cast<std::uint64_t>(z + kOffset) & kMask) << 42);
}
}  // namespace

VoxelMap::VoxelMap(double max_distance) : cell_size_(0.5 * max_distance), inv_cell_size_(2.0 / max_distance) {
  for (int x = -2; x <= 2; ++x)
    for (int y = -2; y <= 2; ++y)
      for (int z = -2; z <= 2; ++z) {
        if (std::max({std::abs(x), std::abs(y), std::abs(z)}) == 2) shell2_.emplace_back(x, y, z);
      }
}

std::uint64_t VoxelMap::key_of(const Eigen::Vector3d& p) const {
  return pack(static_cast<std::int64_t>(std::floor(p.x() * inv_cell_size_)),
              static_cast<std::int64_t>(std::floor(p.y() * inv_cell_size_)),
              static_cast<std::int64_t>(std::floor(p.z() * inv_cell_size_)));
}

void VoxelMap::build(const std::vector<MapEntry>& entries) {
  const size_t n = entries.size();
  sort_buffer_.resize(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      sort_buffer_[i] = {key_of(entries[i].world.cast<double>()), static_cast<std::uint32_t>(i)};
    }
  });
  // Sorting by (key, original index) keeps the layout deterministic.
  tbb::parallel_sort(sort_buffer_.begin(), sort_buffer_.end());
  entries_.resize(n);
  cells_.clear();
  for (size_t i = 0; i < n; ++i) {
    entries_[i] = entries[sort_buffer_[i].second];
    if (i == 0 || sort_buffer_[i].first != sort_buffer_[i - 1].first) {
      cells_[sort_buffer_[i].first] = Range{static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i + 1)};
    } else {
      cells_[sort_buffer_[i].first].end = static_cast<std::uint32_t>(i + 1);
    }
  }
}

void VoxelMap::visit(const Eigen::Vector3i& cell, const Eigen::Vector3d& query, const Eigen::Vector3f& qf,
                     double& best_sq, int& best) const {
  // Lower bound of the distance from the query to the cell: skip cells that cannot win.
  const Eigen::Vector3d lo = cell.cast<double>() * cell_size_;
  const Eigen::Vector3d gap = (lo - query).cwiseMax(query - (lo.array() + cell_size_).matrix()).cwiseMax(0.0);
  if (gap.squaredNorm() >= best_sq) return;
  const auto it = cells_.find(pack(cell.x(), cell.y(), cell.z()));
  if (it == cells_.end()) return;
  for (std::uint32_t i = it->second.begin; i < it->second.end; ++i) {
    const double d2 = (entries_[i].world - qf).squaredNorm();
    if (d2 < best_sq) {
      best_sq = d2;
      best = static_cast<int>(i);
    }
  }
}

Neighbor VoxelMap::nearest(const Eigen::Vector3d& query, double max_distance) const {
  Neighbor out;
  if (entries_.empty()) return out;
  double best_sq = max_distance * max_distance;
  int best = -1;
  const Eigen::Vector3f qf = query.cast<float>();
  const Eigen::Vector3i c(static_cast<int>(std::floor(query.x() * inv_cell_size_)),
                          static_cast<int>(std::floor(query.y() * inv_cell_size_)),
                          static_cast<int>(std::floor(query.z() * inv_cell_size_)));
  visit(c, query, qf, best_sq, best);
  // The neighbours that can still hold a nearer entry lie across a face of the query's cell
  // closer than the best so far, on every axis they step along: pick those per axis (a few
  // predictable branches instead of 26 data-dependent ones, which cost more than the
  // distance tests: measured 1.7x on the queries when only their order changed). They are
  // visited in the order x, then y, then z, each from -1 to 1 (as all 26 were), each tested
  // against the best as it is then, so the result is that of visiting all 26.
  std::array<std::array<int, 3>, 3> steps{};
  std::array<int, 3> num_steps{};
  for (int a = 0; a < 3; ++a) {
    const double below = query[a] - c[a] * cell_size_;  // to the cell's lower face
    const double above = cell_size_ - below;
    std::array<int, 3>& s = steps[static_cast<size_t>(a)];
    int& n = num_steps[static_cast<size_t>(a)];
    if (below * below < best_sq) s[static_cast<size_t>(n++)] = -1;
    s[static_cast<size_t>(n++)] = 0;
    if (above * above < best_sq) s[static_cast<size_t>(n++)] = 1;
  }
  for (int i = 0; i < num_steps[0]; ++i)
    for (int j = 0; j < num_steps[1]; ++j)
      for (int k = 0; k < num_steps[2]; ++k) {
        const Eigen::Vector3i o(steps[0][static_cast<size_t>(i)], steps[1][static_cast<size_t>(j)],
                                steps[2][static_cast<size_t>(k)]);
        if (o.isZero()) continue;
        visit(c + o, query, qf, best_sq, best);
      }
  // The second shell is at least one cell (max_distance / 2) away.
  if (best_sq > cell_size_ * cell_size_) {
    for (const Eigen::Vector3i& o : shell2_) visit(c + o, query, qf, best_sq, best);
  }
  if (best >= 0) {
    out.entry = best;
    out.distance = std::sqrt(best_sq);
  }
  return out;
}

}  // namespace form
