#include "form/drift.hpp"

#include <algorithm>
#include <numbers>

#include "form/covariance.hpp"

namespace form {

DriftRates drift_rates(const Config& c) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  return {c.drift_sigma, c.drift_sigma_deg * kDeg, c.drift_turn_sigma, c.drift_turn_sigma_deg * kDeg, c.drift_weak_sigma};
}

PathPose path_step(const PathPose& prev, const Pose& pose) {
  const Pose rel = prev.pose.inverse() * pose;
  return {pose, prev.distance + rel.translation().norm(), prev.turn + so3_log(rel.linear()).norm(), Eigen::Vector3d::Zero()};
}

Matrix6d drift_step(double d, double a, const DriftRates& r, const Eigen::Vector3d& weak) {
  Matrix6d Q = Matrix6d::Zero();
  Q.diagonal().head<3>().setConstant(r.rotation * r.rotation * d + r.turn_rotation * r.turn_rotation * a);
  Q.diagonal().tail<3>().setConstant(r.position * r.position * d + r.turn_position * r.turn_position * a);
  Q.bottomRightCorner<3, 3>() += (r.weak_position * r.weak_position * d) * weak * weak.transpose();
  return Q;
}

Matrix6d accumulate_drift(const Matrix6d& Q, const Pose& rel, double d, double a, const DriftRates& r,
                          const Eigen::Vector3d& weak) {
  const Matrix6d J = carry_jacobian(rel);
  const Matrix6d out = J * Q * J.transpose() + drift_step(d, a, r, weak);
  return 0.5 * (out + out.transpose());
}

std::vector<Matrix6d> drift_along(const std::vector<PathPose>& poses, const DriftRates& r) {
  std::vector<Matrix6d> out(poses.size(), Matrix6d::Zero());
  for (size_t i = 1; i < poses.size(); ++i) {
    const PathPose &a = poses[i - 1], &b = poses[i];
    // max(0, .): a path is never shorter than before, whatever the caller passes.
    out[i] = accumulate_drift(out[i - 1], a.pose.inverse() * b.pose, std::max(0.0, b.distance - a.distance),
                              std::max(0.0, b.turn - a.turn), r, b.weak);
  }
  return out;
}

}  // namespace form
