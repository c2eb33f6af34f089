#include "form/distortion_covariance.hpp"

#include "form/deskew.hpp"

namespace form {

namespace {
constexpr double kNewest = 1.0 / 4.0;     // mean of nu tau / T over the sweep: nu / 2
constexpr double kRepaired = 1.0 / 144.0;  // mean distance from the chord: nu / 12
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

std::vector<Matrix6d> distortion_covariances(const std::vector<DistortionScan>& scans) {
  const Vector6d var = velocity_change_variance(scans);
  std::vector<Matrix6d> out(scans.size(), Matrix6d::Zero());
  for (size_t i = 0; i < scans.size(); ++i) {
    const bool newest = i + 1 == scans.size();
    const double g = (newest || !scans[i].deskewed) ? kNewest : kRepaired;
    out[i].diagonal() = g * var;
  }
  return out;
}

}  // namespace form
