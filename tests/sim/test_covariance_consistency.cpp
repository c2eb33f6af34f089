// Covariance consistency on simulated sequences: the normalized estimation error squared
// (NEES) of the estimated poses against ground truth, with the estimator's covariances.
// A consistent 6-dof estimate has NEES ~ chi-square(6), mean 6.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "form/covariance.hpp"
#include "form/estimator.hpp"
#include "form_sim/simulator.hpp"

namespace form {
namespace {

struct Stat {
  std::vector<double> v;
  double mean() const {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0 : s / static_cast<double>(v.size());
  }
  double pct(double q) const {
    if (v.empty()) return 0;
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    return s[static_cast<size_t>(q * static_cast<double>(s.size() - 1))];
  }
};

struct Nees {
  Stat rel1, rel10, causal, smoothed;
};

Nees measure(const sim::SimOptions& o, const Config& c) {
  const sim::Simulator s(o);
  Estimator est(c);
  std::vector<Pose> gt;
  Nees out;
  for (int i = 0; i < s.num_scans(); ++i) {
    const sim::SimScan scan = s.scan(i);
    gt.push_back(scan.pose);
    const Pose X = est.register_scan(scan.scan, scan.stamp);
    if (i > 0) out.causal.v.push_back(nees(scan.pose, X, est.current_covariance()));
    for (const SmoothedPose& p : est.pop_smoothed())
      if (p.scan > 0) out.smoothed.v.push_back(nees(gt[static_cast<size_t>(p.scan)], p.pose, p.covariance));
    const std::vector<SmoothedPose> w = est.window_poses();
    for (int lag : {1, 10}) {
      const auto it = std::find_if(w.begin(), w.end(), [&](const SmoothedPose& p) { return p.scan == i - lag; });
      if (it == w.end()) continue;
      const Pose truth = gt[static_cast<size_t>(i - lag)].inverse() * scan.pose;
      const Pose rel = it->pose.inverse() * X;
      (lag == 1 ? out.rel1 : out.rel10).v.push_back(nees(truth, rel, est.relative_covariance(i - lag)));
    }
  }
  return out;
}

void print(const std::string& name, const Nees& n) {
  auto row = [&](const char* what, const Stat& s) {
    std::printf("%-34s %-9s n=%4zu mean %8.2f median %8.2f p90 %8.2f\n", name.c_str(), what, s.v.size(), s.mean(),
                s.pct(0.5), s.pct(0.9));
  };
  row("rel1", n.rel1);
  row("rel10", n.rel10);
  row("causal", n.causal);
  row("smoothed", n.smoothed);
}

sim::SimOptions scene(const char* sc, const char* sensor, const char* motion, double duration, unsigned seed) {
  sim::SimOptions o;
  o.scene = sc;
  o.sensor = sensor;
  o.motion = motion;
  o.duration = duration;
  o.seed = seed;
  return o;
}

// The measurement behind the README table (slow: run with --gtest_also_run_disabled_tests).
TEST(CovarianceConsistency, DISABLED_Table) {
  Config c;
  c.compute_covariance = true;
  const double d = std::getenv("FORM_NEES_DURATION") ? std::atof(std::getenv("FORM_NEES_DURATION")) : 10.0;
  for (unsigned seed : {1u, 2u}) {
    for (const auto& [sc, sensor, motion] : {std::tuple{"urban", "vlp16", "car"}, std::tuple{"campus", "os1-64", "handheld"},
                                             std::tuple{"corridor", "os0-128", "handheld"}, std::tuple{"forest", "hdl32", "atv"}}) {
      const std::string name = std::string(sc) + "/" + sensor + "/" + motion + "/s" + std::to_string(seed);
      print(name, measure(scene(sc, sensor, motion, d, seed), c));
      std::fflush(stdout);
    }
  }
}

}  // namespace
}  // namespace form
