#include "form/voxel_map.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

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

VoxelMap::VoxelMap(double voxel_size) : voxel_size_(voxel_size), inv_voxel_size_(1.0 / voxel_size) {}

std::uint64_t VoxelMap::key_of(const Eigen::Vector3d& p) const {
  return pack(static_cast<std::int64_t>(std::floor(p.x() * inv_voxel_size_)),
              static_cast<std::int64_t>(std::floor(p.y() * inv_voxel_size_)),
              static_cast<std::int64_t>(std::floor(p.z() * inv_voxel_size_)));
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

Neighbor VoxelMap::nearest(const Eigen::Vector3d& query, double max_distance) const {
  Neighbor best;
  double best_sq = max_distance * max_distance;
  const Eigen::Vector3f q = query.cast<float>();
  const std::int64_t cx = static_cast<std::int64_t>(std::floor(query.x() * inv_voxel_size_));
  const std::int64_t cy = static_cast<std::int64_t>(std::floor(query.y() * inv_voxel_size_));
  const std::int64_t cz = static_cast<std::int64_t>(std::floor(query.z() * inv_voxel_size_));
  // Offsets ordered so the own voxel comes first: a close hit there prunes the rest
  // through the distance-to-voxel test below.
  static constexpr int kOrder[3] = {0, -1, 1};
  for (int dx : kOrder) {
    for (int dy : kOrder) {
      for (int dz : kOrder) {
        // Lower bound of the distance from the query to this voxel.
        const Eigen::Vector3d lo((cx + dx) * voxel_size_, (cy + dy) * voxel_size_, (cz + dz) * voxel_size_);
        const Eigen::Vector3d gap =
            (lo - query).cwiseMax(query - (lo.array() + voxel_size_).matrix()).cwiseMax(0.0);
        if (gap.squaredNorm() >= best_sq) continue;
        const auto it = cells_.find(pack(cx + dx, cy + dy, cz + dz));
        if (it == cells_.end()) continue;
        for (std::uint32_t i = it->second.begin; i < it->second.end; ++i) {
          const double d2 = (entries_[i].world - q).squaredNorm();
          if (d2 < best_sq) {
            best_sq = d2;
            best.entry = static_cast<int>(i);
          }
        }
      }
    }
  }
  if (best.entry >= 0) best.distance = std::sqrt(best_sq);
  return best;
}

}  // namespace form
