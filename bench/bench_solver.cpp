// The smoother's kernels (Sec. III-B/C) on a window of simulated scans: Gauss-Newton
// terms of one pair factor, the dense normal equations, a Levenberg-Marquardt solve,
// and the marginalization of the oldest scan.
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <algorithm>

#include "bench_fixtures.hpp"
#include "form/marginalization.hpp"

namespace {

using form::bench::window_fixture;

// The largest factor of the window (one scan pair, thousands of matches).
void BM_LinearizePair(benchmark::State& state) {
  const auto& f = window_fixture(static_cast<int>(state.range(0)));
  const auto largest = std::max_element(f.factors.begin(), f.factors.end(),
                                        [](const auto& a, const auto& b) { return a.size() < b.size(); });
  const form::PairFactor& pf = *largest;
  const auto& w = f.window;
  const int q = w.slot(pf.query_scan), m = w.slot(pf.map_scan);
  const double weight = f.terms().weight;
  for (auto _ : state) {
    const form::PairLinearization l = form::linearize_pair(pf, *w.features[static_cast<size_t>(q)],
                                                           *w.features[static_cast<size_t>(m)],
                                                           w.poses[static_cast<size_t>(q)],
                                                           w.poses[static_cast<size_t>(m)], weight);
    benchmark::DoNotOptimize(l.cost);
  }
  state.SetItemsProcessed(state.iterations() * pf.size());
  state.counters["matches"] = pf.size();
}

// Dense H and g over every factor of the window (once per LM iteration).
void BM_LinearizeWindow(benchmark::State& state) {
  const auto& f = window_fixture(static_cast<int>(state.range(0)));
  const form::Terms terms = f.terms();
  tbb::task_arena arena(static_cast<int>(state.range(1)));
  for (auto _ : state) {
    arena.execute([&] {
      const form::DenseSystem sys = form::linearize(f.window, terms);
      benchmark::DoNotOptimize(sys.cost);
    });
  }
  state.SetItemsProcessed(state.iterations() * f.matches());
  state.counters["matches"] = f.matches();
}

// A full solve of the window from the perturbed poses (all poses free but for the prior).
void BM_SolveWindow(benchmark::State& state) {
  const auto& f = window_fixture(static_cast<int>(state.range(0)));
  const form::Terms terms = f.terms();
  const std::vector<char> variable(static_cast<size_t>(f.window.size()), 1);
  tbb::task_arena arena(static_cast<int>(state.range(1)));
  form::SolveReport report;
  for (auto _ : state) {
    form::Window w = f.window;
    arena.execute([&] { report = form::solve(w, terms, variable, 20); });
    benchmark::DoNotOptimize(w.poses.data());
  }
  state.counters["lm_iterations"] = report.iterations;
  state.counters["matches"] = f.matches();
}

// Eliminating the oldest scan: its factors and the prior, Schur complement.
void BM_Marginalize(benchmark::State& state) {
  const auto& f = window_fixture(static_cast<int>(state.range(0)));
  form::Terms terms = f.terms();
  std::erase_if(terms.factors, [](const form::PairFactor* p) { return p->query_scan != 0 && p->map_scan != 0; });
  tbb::task_arena arena(1);
  size_t kept = 0;
  for (auto _ : state) {
    arena.execute([&] {
      const form::LinearTerm prior = form::marginalize(f.window, terms, {0});
      kept = prior.scans.size();
      benchmark::DoNotOptimize(prior.H.data());
    });
  }
  state.counters["kept_poses"] = static_cast<double>(kept);
}

}  // namespace

// Args: window size (scans), threads.
BENCHMARK(BM_LinearizePair)->ArgName("window")->Arg(10)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LinearizeWindow)
    ->ArgNames({"window", "threads"})
    ->Args({10, 1})
    ->Args({10, 2})
    ->Args({20, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SolveWindow)
    ->ArgNames({"window", "threads"})
    ->Args({10, 1})
    ->Args({10, 2})
    ->Args({20, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Marginalize)->ArgName("window")->Arg(10)->Arg(20)->Unit(benchmark::kMicrosecond);
