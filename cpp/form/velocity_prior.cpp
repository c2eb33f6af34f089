#include "form/velocity_prior.hpp"

#include <algorithm>
#include <array>

namespace form {

Vector6d velocity_change(const DistortionScan& a, const DistortionScan& b, const DistortionScan& c) {
  const double dt_ab = b.stamp - a.stamp, dt_bc = c.stamp - b.stamp;
  return (local(b.pose, c.pose) / dt_bc - local(a.pose, b.pose) / dt_ab) * dt_bc;
}

std::vector<LinearTerm> velocity_prior_terms(const std::vector<DistortionScan>& scans, const Vector6d& sigma) {
  std::vector<LinearTerm> terms;
  const Vector6d w = sigma.cwiseInverse().cwiseAbs2();
  for (size_t i = 2; i < scans.size(); ++i) {
    std::array<DistortionScan, 3> s = {scans[i - 2], scans[i - 1], scans[i]};
    if (s[1].id != s[0].id + 1 || s[2].id != s[1].id + 1) continue;
    if (!(s[1].stamp > s[0].stamp) || !(s[2].stamp > s[1].stamp)) continue;
    const Vector6d r0 = velocity_change(s[0], s[1], s[2]);
    // Jacobian in the poses' tangent spaces (X' = retract(X, e)) by central differences: three
    // poses, 18 columns, once per solve.
    Eigen::Matrix<double, 6, 18> J;
    constexpr double h = 1e-6;
    for (int k = 0; k < 18; ++k) {
      Vector6d e = Vector6d::Zero();
      e[k % 6] = h;
      std::array<DistortionScan, 3> plus = s, minus = s;
      plus[static_cast<size_t>(k / 6)].pose = retract(s[static_cast<size_t>(k / 6)].pose, e);
      minus[static_cast<size_t>(k / 6)].pose = retract(s[static_cast<size_t>(k / 6)].pose, -e);
      J.col(k) = (velocity_change(plus[0], plus[1], plus[2]) - velocity_change(minus[0], minus[1], minus[2])) / (2 * h);
    }
    LinearTerm t;
    t.scans = {s[0].id, s[1].id, s[2].id};
    t.lin = {s[0].pose, s[1].pose, s[2].pose};
    t.H = J.transpose() * w.asDiagonal() * J;
    t.b = J.transpose() * w.asDiagonal() * r0;
    terms.push_back(std::move(t));
  }
  return terms;
}

std::vector<LinearTerm> window_velocity_prior(const std::vector<DistortionScan>& window, double scale) {
  const Vector6d rms = velocity_change_variance(window).cwiseSqrt();
  Vector6d sigma;
  for (int i = 0; i < 6; ++i) sigma[i] = scale * std::max(rms[i], i < 3 ? 1e-3 : 2e-3);
  return velocity_prior_terms(window, sigma);
}

}  // namespace form
