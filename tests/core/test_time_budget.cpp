// The real-time budget: the controller driven by synthetic scan times (no clock), and
// the estimator with a budget it cannot meet or one it never reaches.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "form/error.hpp"
#include "form/estimator.hpp"
#include "form/time_budget.hpp"
#include "synthetic_scene.hpp"

namespace form {
namespace {

// A scan costing a fixed part plus a part proportional to the features kept.
double affine_cost(double fraction, double fixed_ms, double per_feature_ms) { return fixed_ms + per_feature_ms * fraction; }

TimeBudgetParams params_with(double budget_ms) {
  TimeBudgetParams p;
  p.budget_ms = budget_ms;
  return p;
}

TEST(TimeBudget, OffGivesNoCaps) {
  const TimeBudgetParams p;  // budget 0
  TimeBudgetState s;
  for (int i = 0; i < 5; ++i) s = update_time_budget(p, s, {1000.0, 100.0});
  EXPECT_EQ(s.fraction, 1.0);
  EXPECT_EQ(s.scans, 0);
  const BudgetCaps caps = budget_caps(p, s);
  EXPECT_EQ(caps.feature_fraction, 1.0);
  EXPECT_TRUE(std::isinf(caps.icp_deadline_ms));
}

TEST(TimeBudget, OverBudgetShrinksMonotoneToTheLowerBound) {
  const TimeBudgetParams p = params_with(10.0);
  TimeBudgetState s;
  double prev = 1.0;
  for (int i = 0; i < 50; ++i) {
    // Even the smallest fraction costs 30 ms: the controller must stop at min_fraction.
    s = update_time_budget(p, s, {affine_cost(s.fraction, 30.0, 20.0), 2.0});
    EXPECT_LE(s.fraction, prev) << "scan " << i;
    EXPECT_GE(s.fraction, p.min_fraction);
    prev = s.fraction;
  }
  EXPECT_DOUBLE_EQ(s.fraction, p.min_fraction);
  // Still late with the fewest features: the full solve gets one LM iteration.
  EXPECT_TRUE(s.lm_capped);
  EXPECT_EQ(budget_caps(p, s).max_full_lm_iterations, 1);
  // A step halves at most.
  TimeBudgetState one = update_time_budget(p, TimeBudgetState{}, {1000.0, 0.0});
  EXPECT_DOUBLE_EQ(one.fraction, p.max_shrink);
}

TEST(TimeBudget, SettlesUnderBudgetWithoutOscillating) {
  const TimeBudgetParams p = params_with(30.0);
  TimeBudgetState s;
  std::vector<double> fractions;
  for (int i = 0; i < 200; ++i) {
    s = update_time_budget(p, s, {affine_cost(s.fraction, 5.0, 45.0), 3.0});
    fractions.push_back(s.fraction);
  }
  // Settled inside the band [grow_below, 1] x budget and never moved back up.
  const double settled_ms = affine_cost(s.fraction, 5.0, 45.0);
  EXPECT_LE(settled_ms, p.budget_ms);
  EXPECT_GE(settled_ms, p.grow_below * p.budget_ms);
  for (size_t i = 1; i < fractions.size(); ++i) EXPECT_LE(fractions[i], fractions[i - 1]) << "scan " << i;
  EXPECT_EQ(fractions[50], fractions.back());  // steady after a few scans
  const BudgetCaps caps = budget_caps(p, s);
  EXPECT_NEAR(caps.icp_deadline_ms, 30.0 - 3.0, 1e-9);
  EXPECT_EQ(caps.min_icp_iterations, p.min_icp_iterations);
  EXPECT_EQ(caps.max_stop_step, p.max_stop_step);
}

TEST(TimeBudget, NoisySteadyLoadChangesDirectionRarely) {
  const TimeBudgetParams p = params_with(30.0);
  TimeBudgetState s;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(1.0, 0.05);  // 5 % jitter
  int reversals = 0, last_sign = 0;
  for (int i = 0; i < 500; ++i) {
    const double before = s.fraction;
    s = update_time_budget(p, s, {affine_cost(s.fraction, 5.0, 45.0) * noise(rng), 3.0});
    const int sign = s.fraction > before ? 1 : s.fraction < before ? -1 : 0;
    if (sign != 0 && last_sign != 0 && sign != last_sign) ++reversals;
    if (sign != 0) last_sign = sign;
  }
  EXPECT_LE(reversals, 2);
  EXPECT_LE(affine_cost(s.fraction, 5.0, 45.0), 1.1 * p.budget_ms);
}

TEST(TimeBudget, RecoversToFullWhenUnderBudget) {
  const TimeBudgetParams p = params_with(20.0);
  TimeBudgetState s;
  for (int i = 0; i < 30; ++i) s = update_time_budget(p, s, {80.0, 5.0});  // a slow spell
  ASSERT_DOUBLE_EQ(s.fraction, p.min_fraction);
  ASSERT_TRUE(s.lm_capped);
  double prev = s.fraction;
  for (int i = 0; i < 60; ++i) {
    const bool was_capped = s.lm_capped;
    s = update_time_budget(p, s, {affine_cost(s.fraction, 2.0, 10.0), 1.0});  // fast again
    EXPECT_GE(s.fraction, prev);
    if (s.fraction > prev) {
      EXPECT_FALSE(was_capped) << "features grew before the LM cap was released";
    }
    prev = s.fraction;
  }
  EXPECT_EQ(s.fraction, 1.0);
  EXPECT_FALSE(s.lm_capped);
  EXPECT_EQ(budget_caps(p, s).max_full_lm_iterations, 0);
}

// The window's keyscans are the last lever: capped one fewer per late scan once the LM
// cap is on, never below min_keyscans, released first when the time is well under budget.
TEST(TimeBudget, KeyscanCapIsTheLastLeverAndReleasedFirst) {
  const TimeBudgetParams p = params_with(20.0);
  TimeBudgetState s;
  int keyscans = 12;
  std::vector<int> caps;
  for (int i = 0; i < 40; ++i) {
    const bool was_lm_capped = s.lm_capped;
    s = update_time_budget(p, s, {80.0, 5.0, 0.0, keyscans});
    if (s.keyscan_cap > 0) {
      EXPECT_TRUE(was_lm_capped) << "keyscans capped before the LM cap, scan " << i;
      EXPECT_DOUBLE_EQ(s.fraction, p.min_fraction);
      keyscans = std::min(keyscans, s.keyscan_cap);  // the window follows the cap
      caps.push_back(s.keyscan_cap);
    }
  }
  ASSERT_FALSE(caps.empty());
  EXPECT_EQ(caps.front(), 11);
  for (size_t i = 1; i < caps.size(); ++i) EXPECT_EQ(caps[i], std::max(p.min_keyscans, caps[i - 1] - 1));
  EXPECT_EQ(s.keyscan_cap, p.min_keyscans);
  EXPECT_EQ(budget_caps(p, s).max_keyscans, p.min_keyscans);
  // Unknown keyscans (the default argument): the lever is not used.
  TimeBudgetState u;
  for (int i = 0; i < 40; ++i) u = update_time_budget(p, u, {80.0, 5.0});
  EXPECT_TRUE(u.lm_capped);
  EXPECT_EQ(u.keyscan_cap, 0);
  // Fast again: the keyscan cap goes first, then the LM cap, then the features grow.
  s = update_time_budget(p, s, {2.0, 1.0, 0.0, keyscans});
  for (int i = 0; i < 10 && s.keyscan_cap > 0; ++i) {
    EXPECT_TRUE(s.lm_capped);
    s = update_time_budget(p, s, {2.0, 1.0, 0.0, keyscans});
  }
  EXPECT_EQ(s.keyscan_cap, 0);
  EXPECT_TRUE(s.lm_capped);
  EXPECT_DOUBLE_EQ(s.fraction, p.min_fraction);
  EXPECT_EQ(budget_caps(p, s).max_keyscans, 0);
}

TEST(TimeBudget, HandComputedQuantileStep) {
  TimeBudgetParams p = params_with(10.0);  // smoothing 0.3, spread 1.5, spread_smoothing 0.1
  TimeBudgetState s;
  s = update_time_budget(p, s, {5.0, 0.0});  // the first scan seeds the means
  s = update_time_budget(p, s, {8.0, 2.0});  // no variance from the first pair
  EXPECT_DOUBLE_EQ(s.mean_ms, 5.9);
  EXPECT_DOUBLE_EQ(s.tail_ms, 0.6);
  EXPECT_EQ(s.var_ms2, 0.0);
  EXPECT_EQ(s.fraction, 1.0);
  const TimeBudgetState before = s;
  s = update_time_budget(p, before, {12.0, 3.0});
  // var = 0.1 * 2 (12 - 5.9)^2 = 7.442 (slower than predicted: counts twice, as the upper
  // half of symmetric noise), mean = 5.9 + 0.3 * 6.1 = 7.73, quantile 7.73 + 1.5 sqrt(7.442)
  // = 11.8220 > 10: fraction 9 / 11.8220, mean and spread rescaled.
  const double q = 7.73 + 1.5 * std::sqrt(7.442);
  const double r = 9.0 / q;
  EXPECT_NEAR(s.fraction, r, 1e-12);
  EXPECT_NEAR(s.mean_ms, 7.73 * r, 1e-12);
  EXPECT_NEAR(s.var_ms2, 7.442 * r * r, 1e-12);
  EXPECT_NEAR(steered_time_ms(p, s), 9.0, 1e-12);  // lands on target * budget
  // tail: mean 0.6 + 0.3 * 2.4 = 1.32, variance 0.1 * 2 * 2.4^2 = 1.152.
  EXPECT_NEAR(s.tail_ms, 1.32, 1e-12);
  EXPECT_NEAR(s.tail_var_ms2, 1.152, 1e-12);
  EXPECT_NEAR(budget_caps(p, s).icp_deadline_ms, 10.0 - 1.32 - 1.5 * std::sqrt(1.152), 1e-12);
  // A faster scan than predicted leaves the variance to decay: 0.9 * 7.442 r^2.
  const TimeBudgetState fast = update_time_budget(p, s, {1.0, 1.32});
  EXPECT_NEAR(fast.var_ms2 * (s.fraction / fast.fraction) * (s.fraction / fast.fraction), 0.9 * 7.442 * r * r, 1e-12);

  // The mean alone (spread 0, the earlier controller) sees 7.73 inside the band: no change,
  // and the deadline keeps no margin for the tail's spread.
  p.spread = 0.0;
  const TimeBudgetState m = update_time_budget(p, before, {12.0, 3.0});
  EXPECT_EQ(m.fraction, 1.0);
  EXPECT_DOUBLE_EQ(m.mean_ms, 7.73);
  EXPECT_NEAR(budget_caps(p, m).icp_deadline_ms, 10.0 - 1.32, 1e-12);

  // ICP time past the minimum iterations is left out of the steered time (the deadline
  // bounds it), except by the earlier controller (spread 0).
  const TimeBudgetState m_extra = update_time_budget(p, before, {14.0, 3.0, 2.0});
  EXPECT_DOUBLE_EQ(m_extra.mean_ms, update_time_budget(p, before, {14.0, 3.0}).mean_ms);
  p.spread = 1.5;
  const TimeBudgetState q_extra = update_time_budget(p, before, {14.0, 3.0, 2.0});
  EXPECT_DOUBLE_EQ(q_extra.fraction, s.fraction);
  EXPECT_DOUBLE_EQ(q_extra.mean_ms, s.mean_ms);
}

// A scan of the estimator's shape under the budget's caps: a part before ICP and ICP
// iterations, both proportional to the features kept, then the time after ICP; every part
// jitters. The ICP loop stops as Estimator::Impl::icp_out_of_time does.
struct ModelScan {
  double total_ms = 0, tail_ms = 0, extra_icp_ms = 0;
  int iterations = 0;
};

ModelScan model_scan(const BudgetCaps& caps, std::mt19937& rng) {
  std::normal_distribution<double> jitter(1.0, 0.1);
  std::normal_distribution<double> tail(6.0, 1.5);
  ModelScan m;
  double elapsed = (8.0 + 4.0 * caps.feature_fraction) * (1.0 + 0.5 * (jitter(rng) - 1.0));
  double floor_ms = -1.0;  // elapsed when the minimum iterations had run
  for (int it = 0; it < 5; ++it) {
    const double step = (1.0 + 4.0 * caps.feature_fraction) * jitter(rng);
    elapsed += step;
    m.iterations = it + 1;
    if (m.iterations == caps.min_icp_iterations) floor_ms = elapsed;
    if (it + 1 < 5 && m.iterations >= caps.min_icp_iterations && elapsed + step > caps.icp_deadline_ms) break;
  }
  m.extra_icp_ms = floor_ms < 0 ? 0.0 : elapsed - floor_ms;
  m.tail_ms = std::max(0.0, tail(rng));
  m.total_ms = elapsed + m.tail_ms;
  return m;
}

struct ModelRun {
  double late = 0, fraction = 0, iterations = 0;
};

ModelRun run_model(const TimeBudgetParams& p, int scans) {
  std::mt19937 rng(11);
  TimeBudgetState s;
  ModelRun out;
  for (int i = 0; i < scans; ++i) {
    const BudgetCaps caps = budget_caps(p, s);
    const ModelScan m = model_scan(caps, rng);
    out.late += m.total_ms > p.budget_ms ? 1 : 0;
    out.fraction += caps.feature_fraction;
    out.iterations += m.iterations;
    s = update_time_budget(p, s, {m.total_ms, m.tail_ms, m.extra_icp_ms});
  }
  out.late /= scans;
  out.fraction /= scans;
  out.iterations /= scans;
  return out;
}

TEST(TimeBudget, QuantileKeepsFewScansLate) {
  // Unbudgeted the model costs 43 ms a scan (5 ICP iterations); the budget is 30 ms. Scans
  // pile up at the ICP deadline, so with no margin for the tail's spread many end late.
  TimeBudgetParams p = params_with(30.0);
  const ModelRun quantile = run_model(p, 2000);
  p.spread = 0.0;
  const ModelRun mean = run_model(p, 2000);
  // Measured: late 0.160 / 0.019, fraction 0.49 / 0.63, ICP iterations 4.3 / 2.7 (the
  // quantile keeps more features and gives up ICP iterations past the minimum).
  std::printf("late: mean %.3f quantile %.3f; fraction %.3f / %.3f; ICP iterations %.2f / %.2f\n", mean.late,
              quantile.late, mean.fraction, quantile.fraction, mean.iterations, quantile.iterations);
  EXPECT_GT(mean.late, 0.12);
  EXPECT_LT(quantile.late, 0.04);
  EXPECT_GT(quantile.fraction, mean.fraction);
}

TEST(TimeBudget, NoisyAffineCostLateInFewScans) {
  // No deadline: time affine in the features plus Gaussian noise of 3 ms on a 30 ms budget.
  for (const double spread : {0.0, 1.5}) {
    TimeBudgetParams p = params_with(30.0);
    p.spread = spread;
    TimeBudgetState s;
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0.0, 3.0);
    int late = 0;
    for (int i = 0; i < 2000; ++i) {
      const double t = affine_cost(s.fraction, 5.0, 45.0) + noise(rng);
      if (i >= 100) late += t > p.budget_ms ? 1 : 0;
      s = update_time_budget(p, s, {t, 3.0});
    }
    const double share = late / 1900.0;
    // Measured: 9.9 % with the mean, 0.2 % with mean + 1.5 sd (sd estimated: 3 ms).
    std::printf("spread %.1f: late %.3f, sd %.2f ms\n", spread, share, std::sqrt(s.var_ms2));
    if (spread > 0) {
      EXPECT_LT(share, 0.01);
      EXPECT_NEAR(std::sqrt(s.var_ms2), 3.0, 1.0);  // the running sd finds the noise
    } else {
      EXPECT_GT(share, 0.05);
    }
  }
}

TEST(TimeBudget, LmDeadlineKeepsTheMarginOfTheTimeAfterTheSolve) {
  const TimeBudgetParams p = params_with(10.0);  // smoothing 0.3, spread 1.5, spread_smoothing 0.1
  TimeBudgetState s;
  s = update_time_budget(p, s, {5.0, 0.0, 0.0, -1, 0.0});  // the first scan has no solve
  s = update_time_budget(p, s, {6.0, 2.0, 0.0, -1, 0.5});  // no variance from the first pair
  EXPECT_DOUBLE_EQ(s.post_ms, 0.15);
  EXPECT_EQ(s.post_var_ms2, 0.0);
  s = update_time_budget(p, s, {6.0, 2.0, 0.0, -1, 1.15});
  // mean 0.15 + 0.3 * 1.0 = 0.45, variance 0.1 * 2 * 1.0^2 = 0.2.
  EXPECT_NEAR(s.post_ms, 0.45, 1e-12);
  EXPECT_NEAR(s.post_var_ms2, 0.2, 1e-12);
  EXPECT_NEAR(budget_caps(p, s).lm_deadline_ms, 10.0 - 0.45 - 1.5 * std::sqrt(0.2), 1e-12);
  EXPECT_TRUE(std::isinf(budget_caps(TimeBudgetParams{}, s).lm_deadline_ms));  // budget off
}

// The full solve grows with the window (every factor is relinearized) faster than the
// levers between scans follow: the LM deadline cuts it within the scan. Model: a part
// before ICP and two ICP iterations, both proportional to the features, then up to four
// LM iterations whose cost grows with the scan count up to a full window, then a short
// part after the solve; every part jitters by 10 %.
int late_while_the_window_grows(bool lm_deadline, double* lm_iterations) {
  const TimeBudgetParams p = params_with(12.0);
  std::mt19937 rng(3);
  std::normal_distribution<double> jitter(1.0, 0.1);
  TimeBudgetState s;
  int late = 0, iterations = 0;
  for (int scan = 0; scan < 60; ++scan) {
    const BudgetCaps caps = budget_caps(p, s);
    const double f = caps.feature_fraction;
    double elapsed = (3.0 + 3.0 * f) * jitter(rng);
    for (int it = 0; it < 2; ++it) elapsed += (1.0 + f) * jitter(rng);
    const double icp_end = elapsed;
    const int cap = caps.max_full_lm_iterations > 0 ? caps.max_full_lm_iterations : 4;
    const double per_iteration = 0.2 * std::min(scan, 15) * (0.4 + 0.6 * f);
    for (int it = 0; it < cap; ++it) {
      const double step = per_iteration * jitter(rng);
      elapsed += step;
      ++iterations;
      if (lm_deadline && it + 1 < cap && elapsed + step > caps.lm_deadline_ms) break;
    }
    const double solve_end = elapsed;
    elapsed += 0.3 * jitter(rng);
    late += elapsed > p.budget_ms ? 1 : 0;
    s = update_time_budget(p, s, {elapsed, elapsed - icp_end, 0.0, -1, elapsed - solve_end});
  }
  *lm_iterations = iterations / 60.0;
  return late;
}

TEST(TimeBudget, LmDeadlineCutsTheGrowingSolveWithinTheScan) {
  double with_iterations = 0, without_iterations = 0;
  const int with = late_while_the_window_grows(true, &with_iterations);
  const int without = late_while_the_window_grows(false, &without_iterations);
  std::printf("late of 60: %d with the LM deadline, %d without; LM iterations %.2f / %.2f\n", with, without,
              with_iterations, without_iterations);
  // Measured: 1 and 5 late, 1.60 and 1.75 LM iterations a scan.
  EXPECT_GE(without, 4);
  EXPECT_LE(with, without / 3);
  EXPECT_GT(with_iterations, 1.0);  // more than the LM cap's one iteration on average
}

TEST(TimeBudget, IcpStopRule) {
  TimeBudgetParams p = params_with(10.0);
  TimeBudgetState s;
  s.tail_ms = 3.0;
  const BudgetCaps caps = budget_caps(p, s);  // deadline 7 ms, at least 2 iterations, 1 cm
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_DOUBLE_EQ(caps.icp_deadline_ms, 7.0);
  EXPECT_FALSE(icp_out_of_time(caps, 1, 9.0, 0.001, inf));  // under the minimum
  EXPECT_FALSE(icp_out_of_time(caps, 2, 6.9, 0.001, inf));
  EXPECT_TRUE(icp_out_of_time(caps, 2, 7.1, 0.001, inf));   // converging: the deadline
  // Far from converged (step 5 cm): on to the whole budget, then only while steps shrink.
  EXPECT_FALSE(icp_out_of_time(caps, 2, 9.9, 0.05, 0.04));
  EXPECT_FALSE(icp_out_of_time(caps, 3, 12.0, 0.05, 0.08));
  EXPECT_FALSE(icp_out_of_time(caps, 3, 12.0, 0.05, inf));  // first step at a new radius
  EXPECT_TRUE(icp_out_of_time(caps, 3, 12.0, 0.05, 0.05));  // sliding or cycling
  EXPECT_TRUE(icp_out_of_time(caps, 3, 12.0, 0.05, 0.03));
  EXPECT_FALSE(icp_out_of_time(budget_caps(TimeBudgetParams{}, s), 9, 1e9, 0.001, 0.001));  // budget off
}

TEST(TimeBudget, ScaledFeatureCap) {
  EXPECT_EQ(scaled_feature_cap(50, 1.0), 50);
  EXPECT_EQ(scaled_feature_cap(50, 0.2), 10);
  EXPECT_EQ(scaled_feature_cap(50, 0.001), 1);
  EXPECT_EQ(scaled_feature_cap(0, 0.5), 0);
}

TEST(TimeBudget, ConfigValidation) {
  Config c;
  c.time_budget_ms = -1.0;
  EXPECT_THROW(validate(c), Error);
  try {
    validate(c);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("time_budget_ms"), std::string::npos);
  }
  c.time_budget_ms = std::nan("");
  EXPECT_THROW(Estimator{c}, Error);
  c.time_budget_ms = 10.0;
  c.time_budget_spread = -0.5;
  try {
    validate(c);
    ADD_FAILURE() << "negative time_budget_spread accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("time_budget_spread"), std::string::npos);
  }
}

struct StreetRun {
  std::vector<Pose> causal, truth;
  std::vector<ScanStats> stats;
};

StreetRun run_street(const Config& config, int num_scans) {
  const test::StreetScene scene(3);
  const test::Sensor sensor;
  Estimator est(config);
  StreetRun out;
  const Pose origin_inv = test::street_pose(0).inverse();
  for (int i = 0; i < num_scans; ++i) {
    const double t = 0.1 * i;
    const Pose gt = test::street_pose(t);
    out.truth.push_back(origin_inv * gt);
    out.causal.push_back(est.register_scan(test::render(scene, sensor, gt, 0.02, 100u + static_cast<unsigned>(i)), t));
    out.stats.push_back(est.last_stats());
  }
  return out;
}

double rms_error(const StreetRun& r) {
  double sum = 0;
  for (size_t i = 0; i < r.causal.size(); ++i) sum += (r.causal[i].translation() - r.truth[i].translation()).squaredNorm();
  return std::sqrt(sum / static_cast<double>(r.causal.size()));
}

TEST(TimeBudget, EstimatorDegradesGracefullyUnderATinyBudget) {
  constexpr int kScans = 20;
  Config base;
  base.max_num_recent_scans = 3;  // keyscans from the fifth scan on, to see the last lever
  const StreetRun full = run_street(base, kScans);
  Config tight = base;
  tight.time_budget_ms = 0.01;  // no machine registers a scan this fast
  const StreetRun cut = run_street(tight, kScans);

  // Every scan is late, so the fraction shrinks to its bound and ICP stops at its minimum.
  const TimeBudgetParams p;
  for (const ScanStats& s : cut.stats) EXPECT_TRUE(s.late);
  EXPECT_DOUBLE_EQ(cut.stats.back().feature_fraction, p.min_fraction);
  // (Past the minimum only while a step still moved the pose by over max_stop_step.)
  int stopped = 0, at_minimum = 0;
  for (size_t i = 1; i < cut.stats.size(); ++i) {
    at_minimum += cut.stats[i].icp_iterations <= p.min_icp_iterations ? 1 : 0;
    stopped += cut.stats[i].icp_budget_stop ? 1 : 0;
  }
  EXPECT_GT(stopped, 0);
  EXPECT_GE(at_minimum, kScans - 4);
  EXPECT_TRUE(cut.stats.back().lm_budget_cap);
  EXPECT_EQ(cut.stats.back().full_lm_iterations, 1);
  // ... and the window keeps the fewest keyscans (the full run keeps more).
  EXPECT_EQ(cut.stats.back().keyscan_budget_cap, p.min_keyscans);
  EXPECT_LE(cut.stats.back().keyscans, p.min_keyscans);
  EXPECT_GT(full.stats.back().keyscans, p.min_keyscans);
  EXPECT_LT(cut.stats.back().window_size, full.stats.back().window_size);
  const int full_planar = full.stats.back().planar_features;
  const int cut_planar = cut.stats.back().planar_features;
  EXPECT_LT(cut_planar, 0.6 * full_planar) << full_planar << " -> " << cut_planar;
  for (const ScanStats& s : full.stats) {
    EXPECT_FALSE(s.late);
    EXPECT_EQ(s.feature_fraction, 1.0);
    EXPECT_FALSE(s.icp_budget_stop);
    EXPECT_FALSE(s.lm_budget_cap);
    EXPECT_EQ(s.keyscan_budget_cap, 0);
  }

  // Still tracking: measured 1.0 mm full (3754 planar, 16 keyscans at the end) and 2.1 mm with
  // the budget (1736 planar, 3 keyscans), 20 scans over 11 m.
  const double e_full = rms_error(full), e_cut = rms_error(cut);
  std::printf("street 20 scans: full %.4f m (%d planar), tiny budget %.4f m (%d planar)\n", e_full, full_planar,
              e_cut, cut_planar);
  EXPECT_LT(e_full, 0.01);
  EXPECT_LT(e_cut, 0.03);
}

TEST(TimeBudget, UnreachedBudgetLeavesTheTrajectoryUnchanged) {
  // A budget no scan reaches runs the controller but never caps anything: bit-identical
  // to the budget off (itself the pipeline before the budget existed).
  constexpr int kScans = 8;
  const StreetRun off = run_street(Config(), kScans);
  Config loose;
  loose.time_budget_ms = 1e9;
  const StreetRun on = run_street(loose, kScans);
  for (int i = 0; i < kScans; ++i) {
    EXPECT_EQ(off.causal[i].matrix(), on.causal[i].matrix()) << "scan " << i;
    EXPECT_EQ(off.stats[i].planar_features, on.stats[i].planar_features);
    EXPECT_EQ(off.stats[i].icp_iterations, on.stats[i].icp_iterations);
    EXPECT_FALSE(on.stats[i].late);
  }
}

}  // namespace
}  // namespace form
