#pragma once
// Sec. III-C: the world map, regenerated every scan from the keypoints of the window
// scans and their current (smoothed) poses, hashed into voxels of size delta_match so the
// exact nearest neighbour within delta_match lies in the 27 voxels around a query.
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
  explicit VoxelMap(double voxel_size = 1.0);

  // Replaces the content. Entries are stored sorted by voxel so a voxel is one
  // contiguous range; buffers are reused from one build to the next.
  void build(const std::vector<MapEntry>& entries);
  // The nearest entry within max_distance of `query` (max_distance <= voxel size),
  // visiting the query's own voxel first, then its 26 neighbours.
  Neighbor nearest(const Eigen::Vector3d& query, double max_distance) const;

  const std::vector<MapEntry>& entries() const { return entries_; }
  size_t size() const { return entries_.size(); }
  double voxel_size() const { return voxel_size_; }

 private:
  struct Range {
    std::uint32_t begin;
    std::uint32_t end;
  };
  std::uint64_t key_of(const Eigen::Vector3d& p) const;

  double voxel_size_;
  double inv_voxel_size_;
  std::vector<MapEntry> entries_;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> sort_buffer_;
  tsl::robin_map<std::uint64_t, Range> cells_;
};

}  // namespace form
