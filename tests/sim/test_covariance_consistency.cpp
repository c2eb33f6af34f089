// Covariance consistency on simulated sequences: the normalized estimation error squared
// (NEES) of the estimated poses against ground truth, with the estimator's covariances.
// A consistent 6-dof estimate has NEES ~ chi-square(6), mean 6.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <ostream>
#include <string>

#include "form/covariance.hpp"
#include "form/estimator.hpp"
#include "form_sim/simulator.hpp"
#include "sim/sim_case.hpp"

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

// FORM_NEES_DUMP (measurement of drift models): per absolute pose the error, its covariance
// and drift bases along the causal estimates, unit rates, for offline fitting.
constexpr int kBases = 10;
using Bases = std::array<Matrix6d, kBases>;
struct DumpChain {
  Bases B = [] {
    Bases b;
    b.fill(Matrix6d::Zero());
    return b;
  }();
  Eigen::Matrix<double, 6, 3> Lp = Eigen::Matrix<double, 6, 3>::Zero(), Lr = Eigen::Matrix<double, 6, 3>::Zero(),
                              Lt = Eigen::Matrix<double, 6, 3>::Zero();
  void step(const Pose& rel, const Matrix6d& step_cov) {
    const Matrix6d J = carry_jacobian(rel);
    const double d = rel.translation().norm(), a = so3_log(rel.linear()).norm();
    for (Matrix6d& b : B) b = J * b * J.transpose();
    B[0].diagonal().tail<3>().array() += d;  // random walk: position variance per metre
    B[1].diagonal().head<3>().array() += d;  // rotation variance per metre
    B[2].diagonal().head<3>().array() += a;  // rotation variance per radian
    B[3].diagonal().tail<3>().array() += 1;  // per scan: position
    B[4].diagonal().head<3>().array() += 1;  // per scan: rotation
    Lp = J * Lp;
    Lr = J * Lr;
    Lp.bottomRows<3>().diagonal().array() += d;  // systematic: position error per metre
    Lr.topRows<3>().diagonal().array() += d;     // rotation error per metre
    B[5] = Lp * Lp.transpose();
    B[6] = Lr * Lr.transpose();
    B[7] += step_cov;                        // shaped like the step's own (relative) covariance
    B[8].diagonal().tail<3>().array() += a;  // random walk: position variance per radian
    Lt = J * Lt;
    Lt.bottomRows<3>().diagonal().array() += 1;  // systematic: position error per scan
    B[9] = Lt * Lt.transpose();
  }
};
void dump_row(std::FILE* f, const std::string& name, const char* kind, int scan, const Vector6d& e, const Matrix6d& P,
              const Bases& B) {
  if (!f) return;
  std::fprintf(f, "%s %s %d", name.c_str(), kind, scan);
  for (int i = 0; i < 6; ++i) std::fprintf(f, " %.9g", e[i]);
  for (int i = 0; i < 36; ++i) std::fprintf(f, " %.9g", P.data()[i]);
  for (const Matrix6d& b : B)
    for (int i = 0; i < 36; ++i) std::fprintf(f, " %.9g", b.data()[i]);
  std::fprintf(f, "\n");
}

Nees measure(const sim::SimOptions& o, const Config& c, std::FILE* dump = nullptr, const std::string& name = "") {
  const sim::Simulator s(o);
  Estimator est(c);
  std::vector<Pose> gt, causal;
  std::vector<Bases> bases;
  DumpChain chain;
  Nees out;
  for (int i = 0; i < s.num_scans(); ++i) {
    const sim::SimScan scan = s.scan(i);
    gt.push_back(scan.pose);
    const Pose X = est.register_scan(scan.scan, scan.stamp);
    if (i > 0) chain.step(causal.back().inverse() * X, est.relative_covariance(i - 1));
    causal.push_back(X);
    bases.push_back(chain.B);
    if (i > 0) {
      const Matrix6d& P = est.current_covariance();
      out.causal.v.push_back(nees(scan.pose, X, P));
      out.causal_rot.v.push_back(block_nees(local(X, scan.pose), P, 0));
      out.causal_pos.v.push_back(block_nees(local(X, scan.pose), P, 3));
      dump_row(dump, name, "causal", i, local(X, scan.pose), P, chain.B);
    }
    for (const SmoothedPose& p : est.pop_smoothed()) {
      if (p.scan <= 0) continue;
      out.smoothed.v.push_back(nees(gt[static_cast<size_t>(p.scan)], p.pose, p.covariance));
      dump_row(dump, name, "smoothed", p.scan, local(p.pose, gt[static_cast<size_t>(p.scan)]), p.covariance,
               bases[static_cast<size_t>(p.scan)]);
    }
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

// Consistency on three motions. A consistent estimate has relative-pose NEES ~
// chi-square(6), mean 6. Measured with the defaults (10 s, 3 seeds, four scenes; README,
// "Covariances", 2026-12-14): rel1 mean 0.75-11.6, rel5 0.37-28 (the corridor's degenerate
// direction the high end); here (5 s): rel1 1.7 / 1.2 / 2.7, rel5 4.3 / 0.45 / 0.75 (car /
// handheld / ATV). The car's rel1 is conservative since the velocity prior (default)
// smooths its steps while the distortion term keeps the registered poses' jitter. The
// walk's and the ride's rel5 are conservative since the sweeps that leave the joint deskew
// keep their estimate's deskew error (2026-12-14: 1.0 / 2.0 before): the absolute poses need
// it (their NEES without drift 14-1460 -> 0.3-13), but the scans after such a sweep were
// matched to it and share its error, which independent offsets do not say. Over ~50
// correlated scans the test allows 6 / 8 to 6 x 3 for rel1 and 6 / 16 to 6 x 4 for rel5
// (conservative is the safe side for fusion). The information alone (calibrated_covariance
// off) is overconfident on the ATV (rel1 33, outside the band).
struct Case {
  const char *scene, *sensor, *motion;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.scene << "/" << c.sensor << "/" << c.motion; }
class Consistency : public ::testing::TestWithParam<Case> {};

TEST_P(Consistency, RelativePoseNeesHasTheChiSquareMean) {
  const Case& k = GetParam();
  Config c;
  c.compute_covariance = true;
  const sim::SimOptions o = sim::sim_case(k.scene, k.sensor, k.motion, 5.0, 1);
  const Nees n = measure(o, c);
  print(std::string(k.scene) + "/" + k.sensor + "/" + k.motion + "/5s", n);
  ASSERT_GT(n.rel1.v.size(), 45u);
  EXPECT_GT(n.rel1.mean(), 6.0 / 8);
  EXPECT_LT(n.rel1.mean(), 6.0 * 3);
  EXPECT_GT(n.rel5.mean(), 6.0 / 16);
  EXPECT_LT(n.rel5.mean(), 6.0 * 4);
  if (std::string(k.motion) == "atv") {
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

// Absolute poses against ground truth with the drift model (drift.hpp, defaults). Without
// it the absolute covariance only composes the per-scan information and is overconfident
// where a small systematic error adds up: along a corridor's axis, which the matches leave
// weak. Measured (5 s): corridor/os0-128/handheld seed 1 causal mean 1.58 with the model
// (smoothed 0.24), 122 without (10 s, seeds 1-5: 2.2 / 4.0 / 2.5 / 4.2 / 3.5 with).
// Elsewhere the defaults add nothing (no weak direction; since the sweeps that leave the
// joint deskew keep their deskew error, 2026-12-14, the absolute covariances of
// car, walk and ride are consistent without any drift: 10 s, 3 seeds, causal 0.9-13): the
// VLP-16 car's seed 4 stays in the band, unchanged by the model (7.83 either way). The band
// is 6 / 6 to 6 x 2.5 (smoothed 6 / 40 to 6 x 2.5; conservative is the safe side for fusion).
struct AbsCase {
  const char *scene, *sensor, *motion;
  unsigned seed;
  bool overconfident_without_drift;  // outside the band without the drift model
};
void PrintTo(const AbsCase& c, std::ostream* os) { *os << c.scene << "/" << c.sensor << "/" << c.motion << "/s" << c.seed; }
class AbsoluteConsistency : public ::testing::TestWithParam<AbsCase> {};

TEST_P(AbsoluteConsistency, AbsolutePoseNeesWithDriftHasTheChiSquareMean) {
  const AbsCase& k = GetParam();
  Config c;
  c.compute_covariance = true;
  const sim::SimOptions o = sim::sim_case(k.scene, k.sensor, k.motion, 5.0, k.seed);
  const std::string name = std::string(k.scene) + "/" + k.sensor + "/" + k.motion + "/s" + std::to_string(k.seed) + "/5s";
  const Nees n = measure(o, c);
  print(name, n);
  ASSERT_GT(n.causal.v.size(), 45u);
  EXPECT_GT(n.causal.mean(), 6.0 / 6);
  EXPECT_LT(n.causal.mean(), 6.0 * 2.5);
  // Smoothed poses are more accurate under the same drift model: conservative (the
  // corridor's 0.24 over 5 s, 0.7-1.2 over 10 s).
  EXPECT_GT(n.smoothed.mean(), 6.0 / 40);
  EXPECT_LT(n.smoothed.mean(), 6.0 * 2.5);
  Config none = c;
  none.drift_sigma = none.drift_sigma_deg = none.drift_turn_sigma = none.drift_turn_sigma_deg = none.drift_weak_sigma = 0.0;
  const Nees r = measure(o, none);
  print(name + " no drift", r);
  if (k.overconfident_without_drift) {
    EXPECT_GT(r.causal.mean(), 1.5 * n.causal.mean());
    EXPECT_GT(r.causal.mean(), 6.0 * 2.5);
  } else {
    EXPECT_NEAR(r.causal.mean(), n.causal.mean(), 0.05 * n.causal.mean());
  }
  // The relative covariances are within the relative band in the corridor too (its axis's
  // information rescaled by the spread of the matches facing it: 5 s seed 1, rel1 / rel5 3.3 /
  // 3.9, 4.5 / 4.9 without), and the drift does not change them (absolute ones only).
  EXPECT_LT(n.rel1.mean(), 6.0 * 3);
  EXPECT_LT(n.rel5.mean(), 6.0 * 4);
  EXPECT_DOUBLE_EQ(r.rel1.mean(), n.rel1.mean());
  EXPECT_DOUBLE_EQ(r.rel5.mean(), n.rel5.mean());
}

INSTANTIATE_TEST_SUITE_P(Motions, AbsoluteConsistency,
                         ::testing::Values(AbsCase{"urban", "vlp16", "car", 4, false},
                                           AbsCase{"corridor", "os0-128", "handheld", 1, true}),
                         [](const auto& info) { return std::string(info.param.motion); });

// The measurement behind the docs/measurements.md table (slow: run with --gtest_also_run_disabled_tests).
TEST(CovarianceConsistency, DISABLED_Table) {
  Config c;
  c.compute_covariance = true;
  c.calibrated_covariance = std::getenv("FORM_NEES_RAW") == nullptr;  // FORM_NEES_RAW: the information alone
  // FORM_NEES_DRIFT="drift_sigma,drift_sigma_deg,drift_turn_sigma,drift_turn_sigma_deg" ("0,0,0,0": none).
  if (const char* d = std::getenv("FORM_NEES_DRIFT")) {
    if (std::sscanf(d, "%lf,%lf,%lf,%lf", &c.drift_sigma, &c.drift_sigma_deg, &c.drift_turn_sigma,
                    &c.drift_turn_sigma_deg) != 4)
      FAIL() << "FORM_NEES_DRIFT: four comma-separated numbers";
  }
  // FORM_NEES_WEAK: Config::drift_weak_sigma.
  if (const char* v = std::getenv("FORM_NEES_WEAK")) c.drift_weak_sigma = std::atof(v);
  // FORM_NEES_VELOCITY_PRIOR: Config::velocity_prior_scale.
  if (const char* v = std::getenv("FORM_NEES_VELOCITY_PRIOR")) c.velocity_prior_scale = std::atof(v);
  const double d = std::getenv("FORM_NEES_DURATION") ? std::atof(std::getenv("FORM_NEES_DURATION")) : 10.0;
  const int seeds = std::getenv("FORM_NEES_SEEDS") ? std::atoi(std::getenv("FORM_NEES_SEEDS")) : 2;
  std::FILE* dump = std::getenv("FORM_NEES_DUMP") ? std::fopen(std::getenv("FORM_NEES_DUMP"), "w") : nullptr;
  for (unsigned seed = 1; seed <= static_cast<unsigned>(seeds); ++seed) {
    for (const auto& [sc, sensor, motion] : {std::tuple{"urban", "vlp16", "car"}, std::tuple{"campus", "os1-64", "handheld"},
                                             std::tuple{"corridor", "os0-128", "handheld"}, std::tuple{"forest", "hdl64", "atv"}}) {
      const std::string name = std::string(sc) + "/" + sensor + "/" + motion + "/s" + std::to_string(seed);
      print(name, measure(sim::sim_case(sc, sensor, motion, d, seed), c, dump, name));
      std::fflush(stdout);
    }
  }
  if (dump) std::fclose(dump);
}

}  // namespace
}  // namespace form
