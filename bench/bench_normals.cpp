// Feature extraction on simulated HDL-64E scans (Sec. III-A), whole and its normal
// estimation part alone (Eq. (2) for every planar feature).
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <cstdint>
#include <span>
#include <vector>

#include "bench_fixtures.hpp"
#include "form/config.hpp"
#include "form/curvature.hpp"
#include "form/normal_estimation.hpp"

namespace {

void BM_ExtractFeaturesSim(benchmark::State& state) {
  const auto& seq = form::bench::sim_sequence(1, static_cast<int>(state.range(0)));
  const form::Config config;
  tbb::task_arena arena(static_cast<int>(state.range(1)));
  size_t planar = 0, point = 0;
  for (auto _ : state) {
    arena.execute([&] {
      const form::Features f = form::extract_features(seq.scans[0], config);
      planar = f.planar_points.size();
      point = f.point_points.size();
      benchmark::DoNotOptimize(f.planar_normals.data());
    });
  }
  state.counters["planar"] = static_cast<double>(planar);
  state.counters["point"] = static_cast<double>(point);
}

// Normals of the planar features the extraction kept, single thread.
void BM_Normals(benchmark::State& state) {
  const auto& seq = form::bench::sim_sequence(1, static_cast<int>(state.range(0)));
  const form::Scan& scan = seq.scans[0];
  const form::Config config;
  const size_t cols = static_cast<size_t>(scan.cols);
  std::vector<std::uint8_t> usable(static_cast<size_t>(scan.size())), planar_valid(cols), point_valid(cols);
  for (int r = 0; r < scan.rows; ++r) {
    form::compute_row_validity(scan, r, config, std::span(usable).subspan(static_cast<size_t>(r) * cols, cols),
                               planar_valid, point_valid);
  }
  const std::vector<int>& cells = seq.features[0].planar_index;
  int found = 0;
  for (auto _ : state) {
    found = 0;
    for (int idx : cells) found += form::estimate_normal(scan, usable, idx / scan.cols, idx % scan.cols, config) ? 1 : 0;
    benchmark::DoNotOptimize(found);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(cells.size()));
  state.counters["normals"] = found;
}

}  // namespace

// Args: columns, threads.
BENCHMARK(BM_ExtractFeaturesSim)
    ->ArgNames({"cols", "threads"})
    ->Args({1024, 1})
    ->Args({2048, 1})
    ->Args({2048, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Normals)->ArgName("cols")->Arg(1024)->Arg(2048)->Unit(benchmark::kMillisecond);
