#pragma once
// Sec. III-B data association: every keypoint of the newest scan is matched to the
// closest map keypoint of the same type within delta_match. Matches are grouped by the
// map point's scan, one PairFactor per scan pair.
#include <vector>

#include "form/factors.hpp"
#include "form/features.hpp"
#include "form/lie.hpp"
#include "form/voxel_map.hpp"

namespace form {

struct ScanMatches {
  std::vector<PairFactor> factors;     // sorted by map scan
  std::vector<float> planar_distance;  // per planar keypoint; +inf when unmatched
  std::vector<float> point_distance;   // per point keypoint; +inf when unmatched
  int planar_matches = 0;
  int point_matches = 0;
};

// Reuses the buffers in `out` from the previous call.
void match_scan(const Features& features, const Pose& pose, int scan_id, const VoxelMap& planar_map,
                const VoxelMap& point_map, double max_distance, ScanMatches& out);

}  // namespace form
