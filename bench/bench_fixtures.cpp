#include "bench_fixtures.hpp"

#include <tbb/parallel_for.h>

#include <map>
#include <mutex>
#include <random>

#include "form/config.hpp"
#include "form/matching.hpp"
#include "form_sim/simulator.hpp"

namespace form::bench {
namespace {

// Google Benchmark calls a benchmark function several times (to pick the iteration
// count), so fixtures that take seconds to simulate are built once and kept here. They
// are never modified after construction.
template <class Key, class Value, class Make>
const Value& cached(std::map<Key, Value>& cache, std::mutex& mutex, const Key& key, Make&& make) {
  const std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, make()).first;
  return it->second;
}

SimSequence make_sequence(int n, int cols) {
  sim::SimOptions o;
  o.scene = "urban";
  o.sensor = "hdl64";
  o.motion = "car";
  o.cols = cols;
  o.duration = (n + 1) / o.rate_hz;
  o.distortion = false;
  const sim::Simulator sim(o);
  SimSequence seq;
  seq.scans.resize(static_cast<size_t>(n));
  seq.poses.resize(static_cast<size_t>(n));
  seq.features.resize(static_cast<size_t>(n));
  const Config config;
  tbb::parallel_for(0, n, [&](int i) {
    sim::SimScan s = sim.scan(i);
    seq.poses[static_cast<size_t>(i)] = s.pose;
    seq.features[static_cast<size_t>(i)] = extract_features(s.scan, config);
    seq.scans[static_cast<size_t>(i)] = std::move(s.scan);
  });
  return seq;
}

Pose perturb(const Pose& p, std::mt19937& rng) {
  std::normal_distribution<double> rot(0.0, 0.003), trans(0.0, 0.03);  // ~0.2 deg, 3 cm
  Vector6d d;
  d << rot(rng), rot(rng), rot(rng), trans(rng), trans(rng), trans(rng);
  return retract(p, d);
}

WindowFixture make_window(int n) {
  WindowFixture f;
  f.seq = &sim_sequence(n, 1024);
  const Config config;
  std::mt19937 rng(7);
  for (int k = 0; k < n; ++k) {
    f.window.ids.push_back(k);
    f.window.poses.push_back(k == 0 ? f.seq->poses[0] : perturb(f.seq->poses[static_cast<size_t>(k)], rng));
    f.window.features.push_back(&f.seq->features[static_cast<size_t>(k)]);
  }
  VoxelMap planar(config.max_dist_matching), point(config.max_dist_matching);
  ScanMatches m;
  for (int k = 1; k < n; ++k) {
    planar.build(map_entries(*f.seq, 0, k, true));
    point.build(map_entries(*f.seq, 0, k, false));
    match_scan(f.seq->features[static_cast<size_t>(k)], f.seq->poses[static_cast<size_t>(k)], k, planar, point,
               config.max_dist_matching, m);
    for (PairFactor& pf : m.factors) f.factors.push_back(std::move(pf));
  }
  const double w = 1.0 / (config.first_pose_sigma * config.first_pose_sigma);
  f.prior.scans = {0};
  f.prior.lin = {f.seq->poses[0]};
  f.prior.H = w * Eigen::MatrixXd::Identity(6, 6);
  f.prior.b = Eigen::VectorXd::Zero(6);
  return f;
}

}  // namespace

const SimSequence& sim_sequence(int n, int cols) {
  static std::map<std::pair<int, int>, SimSequence> cache;
  static std::mutex mutex;
  return cached(cache, mutex, std::make_pair(n, cols), [&] { return make_sequence(n, cols); });
}

std::vector<MapEntry> map_entries(const SimSequence& seq, int begin, int end, bool planar) {
  std::vector<MapEntry> out;
  for (int s = begin; s < end; ++s) {
    const Features& f = seq.features[static_cast<size_t>(s)];
    const auto& pts = planar ? f.planar_points : f.point_points;
    const Pose& X = seq.poses[static_cast<size_t>(s)];
    for (size_t i = 0; i < pts.size(); ++i) out.push_back({(X * pts[i]).cast<float>(), s, static_cast<int>(i)});
  }
  return out;
}

Terms WindowFixture::terms() const {
  const Config config;
  Terms t;
  t.weight = t.point_weight = 1.0 / (config.feature_sigma * config.feature_sigma);
  for (const PairFactor& pf : factors) t.factors.push_back(&pf);
  t.linear.push_back(&prior);
  return t;
}

int WindowFixture::matches() const {
  int n = 0;
  for (const PairFactor& pf : factors) n += pf.size();
  return n;
}

const WindowFixture& window_fixture(int n) {
  static std::map<int, WindowFixture> cache;
  static std::mutex mutex;
  return cached(cache, mutex, n, [&] { return make_window(n); });
}

}  // namespace form::bench
