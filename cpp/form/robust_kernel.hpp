#pragma once
// Robust kernels for the matching cost (beyond the paper). A residual with squared
// whitened norm s (s = r^2 / sigma^2, or |r|^2 / sigma^2 for a point residual) costs
// 0.5 * rho(s) instead of 0.5 * s. Every rho here satisfies rho(s) ~ s for small s, so
// the kernel only changes the cost of residuals large compared with its scale c (in
// units of sigma). The solver uses iteratively reweighted least squares: the Gauss-Newton
// terms of a residual are scaled by rho'(s) (Triggs et al., "Bundle Adjustment - A Modern
// Synthesis", Sec. 4.3), which keeps the gradient exact and H positive semi-definite.
#include <cmath>
#include <span>
#include <string>
#include <vector>

namespace form {

enum class RobustKernel { None, Huber, Cauchy, GemanMcClure };

// Lowercase names, as in configs: "none", "huber", "cauchy", "geman_mcclure".
std::string robust_kernel_name(RobustKernel kernel);
// Throws form::Error listing the valid names.
RobustKernel parse_robust_kernel(const std::string& name);
std::vector<std::string> robust_kernel_names();

// rho(s) and rho'(s) at squared whitened norm s >= 0 with scale c > 0:
//   Huber          rho = s                      (s <= c^2),  2 c sqrt(s) - c^2  otherwise
//   Cauchy         rho = c^2 log(1 + s / c^2)
//   Geman-McClure  rho = c^2 s / (c^2 + s)      (Geman and McClure 1987, in the scaled form
//                                                of Black and Rangarajan 1996)
inline double robust_rho(RobustKernel k, double s, double c) {
  const double c2 = c * c;
  switch (k) {
    case RobustKernel::Huber: return s <= c2 ? s : 2.0 * c * std::sqrt(s) - c2;
    case RobustKernel::Cauchy: return c2 * std::log1p(s / c2);
    case RobustKernel::GemanMcClure: return c2 * s / (c2 + s);
    case RobustKernel::None: break;
  }
  return s;
}
// d rho / d s: the IRLS weight of the residual, 1 at s = 0, decreasing with s.
inline double robust_weight(RobustKernel k, double s, double c) {
  const double c2 = c * c;
  switch (k) {
    case RobustKernel::Huber: return s <= c2 ? 1.0 : c / std::sqrt(s);
    case RobustKernel::Cauchy: return 1.0 / (1.0 + s / c2);
    case RobustKernel::GemanMcClure: {
      const double d = c2 + s;
      return c2 * c2 / (d * d);
    }
    case RobustKernel::None: break;
  }
  return 1.0;
}

// The kernel of the matching cost, with one scale per residual type (units of sigma).
struct RobustLoss {
  RobustKernel kernel = RobustKernel::None;
  double planar_scale = 1.0;  // c of the point-to-plane residuals (units of feature_sigma)
  double point_scale = 1.0;   // c of the point-to-point residuals (units of point_sigma)
  bool active() const { return kernel != RobustKernel::None; }
  bool operator==(const RobustLoss&) const = default;
};

// Scale c that gives 95% efficiency on Gaussian residuals of unit variance: Huber 1.345,
// Cauchy 2.3849 (standard values), Geman-McClure 3.8 (computed numerically for this
// form of the kernel). The automatic scale multiplies it by the measured spread.
double robust_tuning_constant(RobustKernel kernel);

// Robust spread (standard deviation per component) of whitened residual magnitudes:
// for 1-D residuals 1.4826 * median |u| (the MAD about zero: residuals of an aligned
// match are zero-mean); for 3-D point residuals median |u| / 1.5382, the median of a
// chi distribution with 3 degrees of freedom. Reorders `magnitudes`. 0 when empty.
double robust_spread(std::span<double> magnitudes, int dimension);

// The residual, in units of c, whose weight is 1/2 (Huber 2, Cauchy 1, Geman-McClure
// sqrt(sqrt(2) - 1) = 0.644).
double half_weight_residual(RobustKernel kernel);

// The automatic scale: tuning constant * max(spread, floor), and with max_outlier_fraction
// in (0, 1) at least the scale at which no more than that fraction of the residuals gets
// under half weight. With too few residuals (< 10) the spread is unknown and the floor is
// used. Reorders `magnitudes`.
double automatic_robust_scale(RobustKernel kernel, std::span<double> magnitudes, int dimension, double floor,
                              double max_outlier_fraction = 0.0);

}  // namespace form
