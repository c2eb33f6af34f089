#include "form/robust_kernel.hpp"

#include <algorithm>
#include <cmath>

#include "form/error.hpp"

namespace form {

std::vector<std::string> robust_kernel_names() { return {"none", "huber", "cauchy", "geman_mcclure"}; }

std::string robust_kernel_name(RobustKernel kernel) {
  switch (kernel) {
    case RobustKernel::Huber: return "huber";
    case RobustKernel::Cauchy: return "cauchy";
    case RobustKernel::GemanMcClure: return "geman_mcclure";
    case RobustKernel::None: break;
  }
  return "none";
}

RobustKernel parse_robust_kernel(const std::string& name) {
  for (RobustKernel k : {RobustKernel::None, RobustKernel::Huber, RobustKernel::Cauchy, RobustKernel::GemanMcClure}) {
    if (robust_kernel_name(k) == name) return k;
  }
  throw Error("unknown robust kernel '" + name + "' (valid: none, huber, cauchy, geman_mcclure)");
}

double robust_tuning_constant(RobustKernel kernel) {
  switch (kernel) {
    case RobustKernel::Huber: return 1.345;
    case RobustKernel::Cauchy: return 2.3849;
    case RobustKernel::GemanMcClure: return 3.8;
    case RobustKernel::None: break;
  }
  return 1.0;
}

double robust_spread(std::span<double> magnitudes, int dimension) {
  if (magnitudes.empty()) return 0.0;
  const auto mid = magnitudes.begin() + static_cast<std::ptrdiff_t>(magnitudes.size() / 2);
  std::nth_element(magnitudes.begin(), mid, magnitudes.end());
  const double median = *mid;
  return dimension == 1 ? 1.4826 * median : median / 1.5382;
}

double half_weight_residual(RobustKernel kernel) {
  switch (kernel) {
    case RobustKernel::Huber: return 2.0;                               // c / |r| = 1/2
    case RobustKernel::Cauchy: return 1.0;                              // 1 / (1 + s / c^2) = 1/2
    case RobustKernel::GemanMcClure: return std::sqrt(std::sqrt(2.0) - 1.0);  // c^4 / (c^2 + s)^2 = 1/2
    case RobustKernel::None: break;
  }
  return 1.0;
}

double automatic_robust_scale(RobustKernel kernel, std::span<double> magnitudes, int dimension, double floor,
                              double max_outlier_fraction) {
  constexpr size_t kMinResiduals = 10;
  if (magnitudes.size() < kMinResiduals) return robust_tuning_constant(kernel) * floor;
  const double c = robust_tuning_constant(kernel) * std::max(robust_spread(magnitudes, dimension), floor);
  if (max_outlier_fraction <= 0.0 || max_outlier_fraction >= 1.0) return c;
  // The residual with this fraction of the matches above it gets half weight at most.
  const auto n = static_cast<double>(magnitudes.size());
  const auto at = static_cast<size_t>(std::min(n - 1.0, std::floor((1.0 - max_outlier_fraction) * n)));
  std::nth_element(magnitudes.begin(), magnitudes.begin() + static_cast<std::ptrdiff_t>(at), magnitudes.end());
  return std::max(c, magnitudes[at] / half_weight_residual(kernel));
}

}  // namespace form
