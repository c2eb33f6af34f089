#pragma once
// SE(3) helpers. A pose is an Eigen::Isometry3d (sensor-to-world). Increments are
// 6-vectors [omega; v] applied on the right: X (+) d = (R Exp(omega), t + R v).
// This retraction has the first-order derivative d(X p)/d d = [-R [p]x, R], which the
// factors use, and an exact inverse (local()).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace form {

using Pose = Eigen::Isometry3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

inline Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d s;
  s << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return s;
}

// Rodrigues' formula.
inline Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w) {
  const double theta = w.norm();
  if (theta < 1e-12) return Eigen::Matrix3d::Identity() + skew(w);
  return Eigen::AngleAxisd(theta, w / theta).toRotationMatrix();
}

inline Eigen::Vector3d so3_log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

inline Pose retract(const Pose& X, const Vector6d& d) {
  Pose out;
  out.linear() = X.linear() * so3_exp(d.head<3>());
  out.translation() = X.translation() + X.linear() * d.tail<3>();
  return out;
}

// The increment d with retract(X0, d) == X.
inline Vector6d local(const Pose& X0, const Pose& X) {
  Vector6d d;
  d.head<3>() = so3_log(X0.linear().transpose() * X.linear());
  d.tail<3>() = X0.linear().transpose() * (X.translation() - X0.translation());
  return d;
}

// Projects the rotation back onto SO(3) after accumulated round-off.
inline Pose normalized(const Pose& X) {
  Pose out = X;
  out.linear() = Eigen::Quaterniond(X.linear()).normalized().toRotationMatrix();
  return out;
}

// Twist of the relative motion from a to b, as a 6-vector [omega; v] in a's frame
// (exact for a screw-free decomposition: rotation log and translation).
inline Vector6d relative(const Pose& a, const Pose& b) { return local(a, b); }

}  // namespace form
