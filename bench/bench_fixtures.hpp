#pragma once
// Realistic inputs for the kernel benchmarks: consecutive simulated HDL-64E scans of an
// urban car drive, their features, and a window of scans whose factors come from
// matching each scan against the map of the scans before it at the true poses.
#include <vector>

#include "form/factors.hpp"
#include "form/features.hpp"
#include "form/lie.hpp"
#include "form/scan.hpp"
#include "form/smoother.hpp"
#include "form/voxel_map.hpp"

namespace form::bench {

struct SimSequence {
  std::vector<Scan> scans;
  std::vector<Pose> poses;  // ground truth at each sweep start
  std::vector<Features> features;
};

// `n` scans of simulated urban/hdl64/car with `cols` columns (motion distortion off, so the
// true poses register the features exactly up to noise). Built once per (n, cols) and kept.
const SimSequence& sim_sequence(int n, int cols);

// Map entries of the planar (or point) features of scans [begin, end) at their true poses.
std::vector<MapEntry> map_entries(const SimSequence& seq, int begin, int end, bool planar);

// A window over the first `n` scans of a 64x1024 sequence: every scan k > 0 matched
// against the map of scans [0, k) at the true poses, a prior on scan 0, and the poses
// perturbed by a few centimetres / tenths of a degree so a solve has work to do.
struct WindowFixture {
  const SimSequence* seq = nullptr;
  Window window;                    // perturbed poses
  std::vector<PairFactor> factors;  // all factors
  LinearTerm prior;                 // on scan 0
  Terms terms() const;              // factors + prior, weights of the default Config
  int matches() const;
};
const WindowFixture& window_fixture(int n);

}  // namespace form::bench
