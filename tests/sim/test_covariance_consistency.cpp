// Covariance consistency on simulated sequences: the normalized estimation error squared
// (NEES) of the estimated poses against ground truth, with the estimator's covariances.
// A consistent 6-dof estimate has NEES ~ chi-square(6), mean 6.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ostream>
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
  Stat rel1, rel5, causal, smoothed;
  Stat rel1_rot, rel1_pos;  // the 3-dof rotation and position blocks of rel1
  Stat matches;             // matches of the newest scan
  Stat causal_rot, causal_pos;  // the blocks of causal
};

double block_nees(const Vector6d& e, const Matrix6d& P, int b) {
  const Eigen::Vector3d x = e.segment<3>(b);
  return x.dot(P.block<3, 3>(b, b).ldlt().solve(x));
}

Nees measure(const sim::SimOptions& o, const Config& c) {
  const sim::Simulator s(o);
  Estimator est(c);
  std::vector<Pose> gt;
  Nees out;
  for (int i = 0; i < s.num_scans(); ++i) {
    const sim::SimScan scan = s.scan(i);
    gt.push_back(scan.pose);
    const Pose X = est.register_scan(scan.scan, scan.stamp);
    if (i > 0) {
      const Matrix6d& P = est.current_covariance();
      out.causal.v.push_back(nees(scan.pose, X, P));
      out.causal_rot.v.push_back(block_nees(local(X, scan.pose), P, 0));
      out.causal_pos.v.push_back(block_nees(local(X, scan.pose), P, 3));
    }
    for (const SmoothedPose& p : est.pop_smoothed())
      if (p.scan > 0) out.smoothed.v.push_back(nees(gt[static_cast<size_t>(p.scan)], p.pose, p.covariance));
    const std::vector<SmoothedPose> w = est.window_poses();
    out.matches.v.push_back(est.last_stats().planar_matches + est.last_stats().point_matches);
    for (int lag : {1, 5}) {
      const auto it = std::find_if(w.begin(), w.end(), [&](const SmoothedPose& p) { return p.scan == i - lag; });
      if (it == w.end()) continue;
      const Pose truth = gt[static_cast<size_t>(i - lag)].inverse() * scan.pose;
      const Pose rel = it->pose.inverse() * X;
      const Matrix6d P = est.relative_covariance(i - lag);
      (lag == 1 ? out.rel1 : out.rel5).v.push_back(nees(truth, rel, P));
      if (lag == 1) {
        out.rel1_rot.v.push_back(block_nees(local(rel, truth), P, 0));
        out.rel1_pos.v.push_back(block_nees(local(rel, truth), P, 3));
      }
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
  row("rel1_rot", n.rel1_rot);
  row("rel1_pos", n.rel1_pos);
  row("rel5", n.rel5);
  row("causal", n.causal);
  row("smoothed", n.smoothed);
  row("causal_rot", n.causal_rot);
  row("causal_pos", n.causal_pos);
  row("matches", n.matches);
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

// Consistency on three motions. A consistent estimate has relative-pose NEES ~
// chi-square(6), mean 6. Measured with the defaults (10 s, 2 seeds, four scenes; README):
// rel1 mean 2.4-7.3, rel5 3.4-17.5; here (5 s): rel1 2.2 / 2.2 / 9.7, rel5 3.9 / 2.6 / 17.8
// (car / handheld / ATV). Over ~50 correlated scans the test allows 6 / 4 to 6 x 3 for rel1
// (slightly conservative is the safe side for fusion) and up to 6 x 4 for rel5: the deskew
// errors of consecutive ATV sweeps are correlated, which the per-scan distortion term
// ignores. The information alone (calibrated_covariance off) is 4x (handheld, whose
// velocity is estimated) to 50x (ATV) overconfident: outside the band.
struct Case {
  const char *scene, *sensor, *motion;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.scene << "/" << c.sensor << "/" << c.motion; }
class Consistency : public ::testing::TestWithParam<Case> {};

TEST_P(Consistency, RelativePoseNeesHasTheChiSquareMean) {
  const Case& k = GetParam();
  Config c;
  c.compute_covariance = true;
  const sim::SimOptions o = scene(k.scene, k.sensor, k.motion, 5.0, 1);
  const Nees n = measure(o, c);
  print(std::string(k.scene) + "/" + k.sensor + "/" + k.motion + "/5s", n);
  ASSERT_GT(n.rel1.v.size(), 45u);
  EXPECT_GT(n.rel1.mean(), 6.0 / 4);
  EXPECT_LT(n.rel1.mean(), 6.0 * 3);
  EXPECT_GT(n.rel5.mean(), 6.0 / 4);
  EXPECT_LT(n.rel5.mean(), 6.0 * 4);
  if (std::string(k.motion) != "car") {
    Config raw = c;
    raw.calibrated_covariance = false;
    const Nees r = measure(o, raw);
    print(std::string(k.scene) + "/" + k.sensor + "/" + k.motion + "/5s information only", r);
    EXPECT_GT(r.rel1.mean(), 6.0 * 3);
  }
}

INSTANTIATE_TEST_SUITE_P(Motions, Consistency,
                         ::testing::Values(Case{"urban", "vlp16", "car"}, Case{"campus", "os1-64", "handheld"},
                                           Case{"forest", "hdl64", "atv"}),
                         [](const auto& info) { return std::string(info.param.motion); });

// The measurement behind the README table (slow: run with --gtest_also_run_disabled_tests).
TEST(CovarianceConsistency, DISABLED_Table) {
  Config c;
  c.compute_covariance = true;
  c.calibrated_covariance = std::getenv("FORM_NEES_RAW") == nullptr;  // FORM_NEES_RAW: the information alone
  const double d = std::getenv("FORM_NEES_DURATION") ? std::atof(std::getenv("FORM_NEES_DURATION")) : 10.0;
  const int seeds = std::getenv("FORM_NEES_SEEDS") ? std::atoi(std::getenv("FORM_NEES_SEEDS")) : 2;
  for (unsigned seed = 1; seed <= static_cast<unsigned>(seeds); ++seed) {
    for (const auto& [sc, sensor, motion] : {std::tuple{"urban", "vlp16", "car"}, std::tuple{"campus", "os1-64", "handheld"},
                                             std::tuple{"corridor", "os0-128", "handheld"}, std::tuple{"forest", "hdl64", "atv"}}) {
      const std::string name = std::string(sc) + "/" + sensor + "/" + motion + "/s" + std::to_string(seed);
      print(name, measure(scene(sc, sensor, motion, d, seed), c));
      std::fflush(stdout);
    }
  }
}

}  // namespace
}  // namespace form
