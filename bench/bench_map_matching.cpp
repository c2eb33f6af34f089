// The map side of every ICP iteration (Sec. III-B/C): building the voxel map from the
// window's keypoints, nearest-neighbour queries, and match_scan over a whole scan.
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include "bench_fixtures.hpp"
#include "form/config.hpp"
#include "form/matching.hpp"

namespace {

using form::bench::map_entries;
using form::bench::sim_sequence;

constexpr int kMapScans = 10;  // about the recent part of a window

// Planar keypoints of 10 scans into the map (done once per scan and per full solve).
void BM_VoxelMapBuild(benchmark::State& state) {
  const auto& seq = sim_sequence(kMapScans + 1, static_cast<int>(state.range(0)));
  const std::vector<form::MapEntry> entries = map_entries(seq, 0, kMapScans, true);
  form::VoxelMap map(form::Config().max_dist_matching);
  for (auto _ : state) {
    map.build(entries);
    benchmark::DoNotOptimize(map.size());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(entries.size()));
  state.counters["entries"] = static_cast<double>(entries.size());
}

// Nearest map point of every planar keypoint of the next scan, single thread.
void BM_VoxelMapNearest(benchmark::State& state) {
  const auto& seq = sim_sequence(kMapScans + 1, static_cast<int>(state.range(0)));
  const double radius = form::Config().max_dist_matching;
  form::VoxelMap map(radius);
  map.build(map_entries(seq, 0, kMapScans, true));
  const form::Features& q = seq.features[kMapScans];
  const form::Pose& X = seq.poses[kMapScans];
  int found = 0;
  for (auto _ : state) {
    found = 0;
    for (const Eigen::Vector3d& p : q.planar_points) found += map.nearest(X * p, radius).entry >= 0 ? 1 : 0;
    benchmark::DoNotOptimize(found);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(q.planar_points.size()));
  state.counters["queries"] = static_cast<double>(q.planar_points.size());
  state.counters["found"] = static_cast<double>(found);
}

// One data association step of the ICP loop: both feature types, grouped into pair factors.
void BM_MatchScan(benchmark::State& state) {
  const auto& seq = sim_sequence(kMapScans + 1, static_cast<int>(state.range(0)));
  const double radius = form::Config().max_dist_matching;
  form::VoxelMap planar(radius), point(radius);
  planar.build(map_entries(seq, 0, kMapScans, true));
  point.build(map_entries(seq, 0, kMapScans, false));
  tbb::task_arena arena(static_cast<int>(state.range(1)));
  form::ScanMatches out;
  for (auto _ : state) {
    arena.execute([&] {
      form::match_scan(seq.features[kMapScans], seq.poses[kMapScans], kMapScans, planar, point, radius, out);
    });
    benchmark::DoNotOptimize(out.planar_matches);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(seq.features[kMapScans].size()));
  state.counters["planar_matches"] = out.planar_matches;
  state.counters["point_matches"] = out.point_matches;
}

}  // namespace

BENCHMARK(BM_VoxelMapBuild)->ArgName("cols")->Arg(1024)->Arg(2048)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VoxelMapNearest)->ArgName("cols")->Arg(1024)->Arg(2048)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MatchScan)
    ->ArgNames({"cols", "threads"})
    ->Args({1024, 1})
    ->Args({2048, 1})
    ->Args({2048, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
