#include "form_sim/path.hpp"

#include <algorithm>
#include <cmath>

namespace form::sim {
namespace {

constexpr double kStep = 1.0;  // table spacing [m]

// C2 step from 0 to 1 over x in [0, 1].
double smootherstep(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * x * (x * (6.0 * x - 15.0) + 10.0);
}

}  // namespace

Path::Path(std::vector<Turn> turns, std::vector<Wiggle> wiggles, double s_min, double s_max)
    : turns_(std::move(turns)), wiggles_(std::move(wiggles)) {
  heading_offset_ = -heading(0.0);
  const int back = static_cast<int>(std::ceil(std::max(0.0, -s_min) / kStep));
  const int ahead = static_cast<int>(std::ceil(std::max(0.0, s_max) / kStep));
  s_min_ = -back * kStep;
  s_max_ = ahead * kStep;
  table_.assign(static_cast<size_t>(back + ahead + 1), Eigen::Vector2d::Zero());
  for (int k = back + 1; k <= back + ahead; ++k) {
    const double s = s_min_ + k * kStep;
    table_[static_cast<size_t>(k)] = table_[static_cast<size_t>(k - 1)] + integrate(s - kStep, s);
  }
  for (int k = back - 1; k >= 0; --k) {
    const double s = s_min_ + k * kStep;
    table_[static_cast<size_t>(k)] = table_[static_cast<size_t>(k + 1)] - integrate(s, s + kStep);
  }
}

double Path::heading(double s) const {
  double theta = heading_offset_;
  for (const Turn& t : turns_) theta += t.angle * smootherstep((s - t.start) / t.length);
  for (const Wiggle& w : wiggles_) theta += w.amplitude * std::sin(w.wavenumber * s + w.phase);
  return theta;
}

Eigen::Vector2d Path::tangent(double s) const {
  const double theta = heading(s);
  return {std::cos(theta), std::sin(theta)};
}

Eigen::Vector2d Path::normal(double s) const {
  const double theta = heading(s);
  return {-std::sin(theta), std::cos(theta)};
}

Eigen::Vector2d Path::integrate(double s0, double s1) const {
  // 4-point Gauss-Legendre, on sub-intervals of at most kStep.
  static constexpr double x[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
  static constexpr double w[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(s1 - s0) / kStep)));
  const double h = (s1 - s0) / n;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) {
    const double mid = s0 + (i + 0.5) * h;
    for (int j = 0; j < 4; ++j) sum += w[j] * 0.5 * h * tangent(mid + 0.5 * h * x[j]);
  }
  return sum;
}

Eigen::Vector2d Path::position(double s) const {
  if (table_.empty()) return s * Eigen::Vector2d::UnitX();
  const double f = (s - s_min_) / kStep;
  const int k = std::clamp(static_cast<int>(std::floor(f)), 0, static_cast<int>(table_.size()) - 1);
  const double sk = s_min_ + k * kStep;
  if (s == sk) return table_[static_cast<size_t>(k)];
  return table_[static_cast<size_t>(k)] + integrate(sk, s);
}

std::vector<Eigen::Vector2d> Path::samples(double s0, double s1, double step) const {
  std::vector<Eigen::Vector2d> out;
  for (double s = s0; s <= s1 + 1e-9; s += step) out.push_back(position(s));
  return out;
}

}  // namespace form::sim
