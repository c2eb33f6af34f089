#include "form/time_budget.hpp"

#include <algorithm>
#include <cmath>

namespace form {

namespace {
// Exponentially weighted upper semivariance of x about the running mean before x joins
// it: the spread of the scans slower than predicted, doubled so that it equals the
// variance for symmetric noise. Scans faster than predicted carry no risk of being late:
// a drop of the time (a slow spell ending) must not widen the margin and hold back the
// recovery.
double updated_variance(double var, double mean_before, double x, double weight) {
  const double over = std::max(0.0, x - mean_before);
  return var + weight * (2.0 * over * over - var);
}
}  // namespace

double steered_time_ms(const TimeBudgetParams& p, const TimeBudgetState& s) {
  return s.mean_ms + p.spread * std::sqrt(std::max(0.0, s.var_ms2));
}

TimeBudgetState update_time_budget(const TimeBudgetParams& p, const TimeBudgetState& state, const ScanTimes& t) {
  TimeBudgetState s = state;
  double scan_ms = t.total_ms;
  if (!(p.budget_ms > 0) || !std::isfinite(scan_ms)) return s;
  const auto non_negative = [](double x) { return std::isfinite(x) ? std::max(0.0, x) : 0.0; };
  const double tail_ms = non_negative(t.tail_ms);
  const double post_ms = non_negative(t.post_ms);
  if (p.spread > 0 && std::isfinite(t.extra_icp_ms)) scan_ms -= std::clamp(t.extra_icp_ms, 0.0, scan_ms);
  if (s.scans == 0) {
    s.mean_ms = scan_ms;
    s.tail_ms = tail_ms;
    s.post_ms = post_ms;
  } else {
    // The first scan has no ICP loop and is cheap: its difference to the second says
    // nothing about the spread, so the variances start with the second pair.
    if (s.scans >= 2) {
      s.var_ms2 = updated_variance(s.var_ms2, s.mean_ms, scan_ms, p.spread_smoothing);
      s.tail_var_ms2 = updated_variance(s.tail_var_ms2, s.tail_ms, tail_ms, p.spread_smoothing);
      s.post_var_ms2 = updated_variance(s.post_var_ms2, s.post_ms, post_ms, p.spread_smoothing);
    }
    s.mean_ms += p.smoothing * (scan_ms - s.mean_ms);
    s.tail_ms += p.smoothing * (tail_ms - s.tail_ms);
    s.post_ms += p.smoothing * (post_ms - s.post_ms);
  }
  ++s.scans;

  // Proportional step towards target * budget, assuming time grows with the features.
  // Scan time is affine in the features (curvature and the map cost the same at any
  // fraction), so the step falls short rather than overshoots: the fraction approaches
  // its level from one side, and the band between grow_below and 1 keeps it there.
  const double goal = p.target * p.budget_ms;
  const double q = steered_time_ms(p, s);
  // Third lever, same band: one LM iteration in the full solve, set when even the fewest
  // features are late, released (before the features grow) once well under budget.
  if (!s.lm_capped && s.fraction <= p.min_fraction && q > p.budget_ms) {
    s.lm_capped = true;
    return s;
  }
  // Last lever: what is left grows with the window (every factor is relinearized in the
  // full solve, a car's window grows to 30 scans), so while still late one keyscan fewer
  // per scan, down to min_keyscans; released first. Keyscans are added one scan at a time
  // at most, so without the cap the window grows back at its own pace.
  if (s.lm_capped && q > p.budget_ms && t.keyscans > p.min_keyscans) {
    s.keyscan_cap = std::max(p.min_keyscans, (s.keyscan_cap > 0 ? std::min(s.keyscan_cap, t.keyscans) : t.keyscans) - 1);
    return s;
  }
  if (s.keyscan_cap > 0 && q < p.grow_below * p.budget_ms) {
    s.keyscan_cap = 0;
    return s;
  }
  if (s.lm_capped && q < p.grow_below * p.budget_ms) {
    s.lm_capped = false;
    return s;
  }
  double factor = 1.0;
  if (q > p.budget_ms) {
    factor = std::max(p.max_shrink, goal / q);
  } else if (q < p.grow_below * p.budget_ms && s.fraction < 1.0 && !s.lm_capped) {
    factor = q > 0 ? std::min(p.max_grow, goal / q) : p.max_grow;
  }
  const double next = std::clamp(s.fraction * factor, p.min_fraction, 1.0);
  // The running mean and spread are rescaled to the predicted time at the new fraction,
  // so that the old, slower scans do not shrink the fraction again before the change is
  // measured (the steered quantile then lands on the goal).
  if (next != s.fraction && s.fraction > 0) {
    const double r = next / s.fraction;
    s.mean_ms *= r;
    s.var_ms2 *= r * r;
  }
  s.fraction = next;
  return s;
}

BudgetCaps budget_caps(const TimeBudgetParams& p, const TimeBudgetState& s) {
  BudgetCaps caps;
  if (!(p.budget_ms > 0)) return caps;
  caps.feature_fraction = s.fraction;
  // The time after ICP gets the same margin as the scan: its mean plus spread deviations.
  caps.icp_deadline_ms = p.budget_ms - s.tail_ms - p.spread * std::sqrt(std::max(0.0, s.tail_var_ms2));
  caps.lm_deadline_ms = p.budget_ms - s.post_ms - p.spread * std::sqrt(std::max(0.0, s.post_var_ms2));
  caps.min_icp_iterations = std::max(1, p.min_icp_iterations);
  caps.max_stop_step = p.max_stop_step;
  caps.budget_ms = p.budget_ms;
  caps.max_full_lm_iterations = s.lm_capped ? 1 : 0;
  caps.max_keyscans = s.keyscan_cap;
  return caps;
}

bool icp_out_of_time(const BudgetCaps& caps, int done, double end_ms, double last_step, double step_before) {
  if (done < caps.min_icp_iterations) return false;
  if (last_step <= caps.max_stop_step) return end_ms > caps.icp_deadline_ms;
  return end_ms > caps.budget_ms && !(last_step < step_before);
}

int scaled_feature_cap(int cap, double fraction) {
  if (cap <= 0) return cap;
  return std::max(1, static_cast<int>(std::lround(cap * std::clamp(fraction, 0.0, 1.0))));
}

}  // namespace form
