#pragma once
// Sec. III-C: the world map, regenerated every scan from the keypoints of the window
// scans and their current (smoothed) poses, hashed into cells for the exact nearest
// neighbour within delta_match. Cells are half of delta_match wide: the window's scans
// overlap, so the map is dense, and small cells keep the points visited per query few.
#include <tsl/robin_map.h>

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace form {

struct MapEntry {
  Eigen::Vector3f world;  // position in the world frame
  std::int32_t scan;      // window scan the keypoint belongs to
  std::int32_t index;     // index into that scan's planar or point features
};

struct Neighbor {
  int entry = -1;  // index into VoxelMap::entries(), -1 when nothing within range
  double distance = 0.0;
};

class VoxelMap {
 public:
  // `max_distance`: the largest search radius nearest() will be asked for.
  explicit VoxelMap(double max_distance = 1.0);

  // Replaces the content. Entries are stored sorted by voxel so a voxel is one
  // contiguous range; buffers are reused from one build to the next.
  void build(const std::vector<MapEntry>& entries);
  // The exact nearest entry within max_distance of `query` (max_distance <= the radius
  // given at construction). Visits the query's own cell, then the 26 around it, then the
  // next shell, skipping every cell farther than the best match so far.
  Neighbor nearest(const Eigen::Vector3d& query, double max_distance) const;

  const std::vector<MapEntry>& entries() const { return entries_; }
  size_t size() const { return entries_.size(); }
  double cell_size() const { return cell_size_; }
  double max_distance() const { return 2.0 * cell_size_; }  // the radius given at construction

 private:
  struct Range {
    std::uint32_t begin;
    std::uint32_t end;
  };
  std::uint64_t key_of(const Eigen::Vector3d& p) const;
  void visit(const Eigen::Vector3i& cell, const Eigen::Vector3d& query, const Eigen::Vector3f& qf, double& best_sq,
             int& best) const;

  double cell_size_;
  double inv_cell_size_;
  std::vector<Eigen::Vector3i> shell2_;  // cell offsets at Chebyshev distance 2
  std::vector<MapEntry> entries_;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> sort_buffer_;
  // Packed keys hold x in the low bits; mix them so the table's power-of-two buckets
  // see every coordinate (identity hashing collides along whole y-z planes).
  struct KeyHash {
    size_t operator()(std::uint64_t k) const {
      k ^= k >> 33;
      k *= 0xff51afd7ed558ccdULL;
      k ^= k >> 33;
      return static_cast<size_t>(k);
    }
  };
  tsl::robin_map<std::uint64_t, Range, KeyHash> cells_;
};

}  // namespace form
