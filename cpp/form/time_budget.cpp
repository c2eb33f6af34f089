#include "form/time_budget.hpp"

#include <algorithm>
#include <cmath>

namespace form {

TimeBudgetState update_time_budget(const TimeBudgetParams& p, const TimeBudgetState& state, double scan_ms,
                                   double tail_ms) {
  TimeBudgetState s = state;
  if (!(p.budget_ms > 0) || !std::isfinite(scan_ms)) return s;
  tail_ms = std::isfinite(tail_ms) ? std::max(0.0, tail_ms) : 0.0;
  if (s.scans == 0) {
    s.mean_ms = scan_ms;
    s.tail_ms = tail_ms;
  } else {
    s.mean_ms += p.smoothing * (scan_ms - s.mean_ms);
    s.tail_ms += p.smoothing * (tail_ms - s.tail_ms);
  }
  ++s.scans;

  // Proportional step towards target * budget, assuming time grows with the features.
  // Scan time is affine in the features (curvature and the map cost the same at any
  // fraction), so the step falls short rather than overshoots: the fraction approaches
  // its level from one side, and the band between grow_below and 1 keeps it there.
  const double goal = p.target * p.budget_ms;
  // Last lever, same band: one LM iteration in the full solve, set when even the fewest
  // features are late, released (before the features grow) once well under budget.
  if (!s.lm_capped && s.fraction <= p.min_fraction && s.mean_ms > p.budget_ms) {
    s.lm_capped = true;
    return s;
  }
  if (s.lm_capped && s.mean_ms < p.grow_below * p.budget_ms) {
    s.lm_capped = false;
    return s;
  }
  double factor = 1.0;
  if (s.mean_ms > p.budget_ms) {
    factor = std::max(p.max_shrink, goal / s.mean_ms);
  } else if (s.mean_ms < p.grow_below * p.budget_ms && s.fraction < 1.0 && !s.lm_capped) {
    factor = s.mean_ms > 0 ? std::min(p.max_grow, goal / s.mean_ms) : p.max_grow;
  }
  const double next = std::clamp(s.fraction * factor, p.min_fraction, 1.0);
  // The running mean is rescaled to the predicted time at the new fraction, so that the
  // old, slower scans do not shrink the fraction again before the change is measured.
  if (next != s.fraction && s.fraction > 0) s.mean_ms *= next / s.fraction;
  s.fraction = next;
  return s;
}

BudgetCaps budget_caps(const TimeBudgetParams& p, const TimeBudgetState& s) {
  BudgetCaps caps;
  if (!(p.budget_ms > 0)) return caps;
  caps.feature_fraction = s.fraction;
  caps.icp_deadline_ms = p.budget_ms - s.tail_ms;
  caps.min_icp_iterations = std::max(1, p.min_icp_iterations);
  caps.max_stop_step = p.max_stop_step;
  caps.max_full_lm_iterations = s.lm_capped ? 1 : 0;
  return caps;
}

int scaled_feature_cap(int cap, double fraction) {
  if (cap <= 0) return cap;
  return std::max(1, static_cast<int>(std::lround(cap * std::clamp(fraction, 0.0, 1.0))));
}

}  // namespace form
