#include "form/distortion_covariance.hpp"

#include "form/deskew.hpp"

namespace form {

namespace {
// Newest scan: deskewed with the previous sweep's velocity, off by nu / 2 on average.
constexpr double kLagged = 1.0 / 4.0;
}  // namespace

Vector6d velocity_change_variance(const std::vector<DistortionScan>& scans) {
  Vector6d sum = Vector6d::Zero();
  int n = 0;
  for (size_t i = 2; i < scans.size(); ++i) {
    const DistortionScan &a = scans[i - 2], &b = scans[i - 1], &c = scans[i];
    if (b.id != a.id + 1 || c.id != b.id + 1) continue;
    const double dt = c.stamp - b.stamp;
    if (!(dt > 0) || !(b.stamp > a.stamp)) continue;
    const Vector6d nu = (velocity_between(b.pose, b.stamp, c.pose, c.stamp) -
                         velocity_between(a.pose, a.stamp, b.pose, b.stamp)) * dt;
    sum += nu.cwiseAbs2();
    ++n;
  }
  if (n > 0) return sum / n;
  // Fewer than three in a row (the start of a run): the estimator deskewed and predicted
  // from rest, so the whole velocity of the newest pair is the change.
  for (size_t i = scans.size(); i-- > 1;) {
    const DistortionScan &a = scans[i - 1], &b = scans[i];
    if (b.id == a.id + 1 && b.stamp > a.stamp) return (velocity_between(a.pose, a.stamp, b.pose, b.stamp) * (b.stamp - a.stamp)).cwiseAbs2();
  }
  return Vector6d::Zero();
}

Matrix6d distortion_covariance(const std::vector<DistortionScan>& scans) {
  Matrix6d D = Matrix6d::Zero();
  D.diagonal() = kLagged * velocity_change_variance(scans);
  return D;
}

Matrix6d estimated_distortion_covariance(const std::vector<Vector6d>& squared_nu) {
  Matrix6d D = Matrix6d::Zero();
  if (squared_nu.empty()) return D;
  Vector6d sum = Vector6d::Zero();
  for (const Vector6d& s : squared_nu) sum += s;
  D.diagonal() = kLagged * sum / static_cast<double>(squared_nu.size());
  return D;
}

Matrix6d isotropic_blocks(const Matrix6d& D) {
  Matrix6d out = Matrix6d::Zero();
  out.diagonal() << Eigen::Vector3d::Constant(D.diagonal().head<3>().maxCoeff()),
      Eigen::Vector3d::Constant(D.diagonal().tail<3>().maxCoeff());
  return out;
}

}  // namespace form
