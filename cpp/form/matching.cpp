#include "form/matching.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>

namespace form {
namespace {

struct Hit {
  int scan;
  int index;
};

// Nearest neighbours of one feature type, written to per-keypoint slots so the result
// does not depend on thread scheduling.
void nearest_all(const std::vector<Eigen::Vector3d>& points, const Pose& pose, const VoxelMap& map,
                 double max_distance, std::vector<float>& distance, std::vector<Hit>& hits) {
  const size_t n = points.size();
  distance.assign(n, std::numeric_limits<float>::infinity());
  hits.assign(n, Hit{-1, -1});
  if (map.size() == 0) return;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 256), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      const Neighbor nb = map.nearest(pose * points[i], max_distance);
      if (nb.entry < 0) continue;
      const MapEntry& e = map.entries()[static_cast<size_t>(nb.entry)];
      distance[i] = static_cast<float>(nb.distance);
      hits[i] = Hit{e.scan, e.index};
    }
  });
}

}  // namespace

void match_scan(const Features& features, const Pose& pose, int scan_id, const VoxelMap& planar_map,
                const VoxelMap& point_map, double max_distance, ScanMatches& out) {
  std::vector<Hit> planar_hits, point_hits;
  nearest_all(features.planar_points, pose, planar_map, max_distance, out.planar_distance, planar_hits);
  nearest_all(features.point_points, pose, point_map, max_distance, out.point_distance, point_hits);

  // Group by map scan: collect the distinct scans, then append in keypoint order.
  std::vector<int> scans;
  for (const Hit& h : planar_hits)
    if (h.scan >= 0) scans.push_back(h.scan);
  for (const Hit& h : point_hits)
    if (h.scan >= 0) scans.push_back(h.scan);
  std::sort(scans.begin(), scans.end());
  scans.erase(std::unique(scans.begin(), scans.end()), scans.end());

  out.factors.resize(scans.size());
  for (size_t i = 0; i < scans.size(); ++i) {
    out.factors[i].query_scan = scan_id;
    out.factors[i].map_scan = scans[i];
    out.factors[i].planar.clear();
    out.factors[i].point.clear();
  }
  auto factor_of = [&](int scan) -> PairFactor& {
    return out.factors[static_cast<size_t>(std::lower_bound(scans.begin(), scans.end(), scan) - scans.begin())];
  };
  out.planar_matches = out.point_matches = 0;
  for (size_t i = 0; i < planar_hits.size(); ++i) {
    if (planar_hits[i].scan < 0) continue;
    factor_of(planar_hits[i].scan).planar.push_back(Match{static_cast<int>(i), planar_hits[i].index});
    ++out.planar_matches;
  }
  for (size_t i = 0; i < point_hits.size(); ++i) {
    if (point_hits[i].scan < 0) continue;
    factor_of(point_hits[i].scan).point.push_back(Match{static_cast<int>(i), point_hits[i].index});
    ++out.point_matches;
  }
}

}  // namespace form
