#include "form/scan_motion.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace form {

namespace {
using Matrix12 = Eigen::Matrix<double, 12, 12>;
using Vector12 = Eigen::Matrix<double, 12, 1>;
using Row12 = Eigen::Matrix<double, 1, 12>;

// d p' / d velocity of p' = motion_at(velocity, tau) * p, in the scan's frame: the
// rotation part rotates p by tau * omega, the translation part moves it by tau * u.
Eigen::Matrix<double, 3, 6> deskew_jacobian(const Pose& motion, const Eigen::Vector3d& p, double tau) {
  Eigen::Matrix<double, 3, 6> D;
  D.leftCols<3>() = -tau * skew(motion.linear() * p) * motion.linear();
  D.rightCols<3>() = tau * Eigen::Matrix3d::Identity();
  return D;
}
}  // namespace

double refine_scan_motion(std::span<const PairFactor> factors, const Window& w, const Features& raw,
                          const FeatureTimes& times, const ScanMotionPrior& prior, double planar_weight,
                          double point_weight, const RobustLoss& loss, Pose& pose, Vector6d& velocity,
                          Features& deskewed) {
  Matrix12 H = Matrix12::Zero();
  Vector12 g = Vector12::Zero();
  const Features& q = deskewed;  // deskewed with `velocity` on entry
  double max_tau = 0.0;
  // Rows are stacked (already scaled by sqrt of their weight) and folded into H in blocks:
  // one matrix product per block instead of a rank-1 update per residual (as factors.cpp).
  constexpr int kRows = 96;
  Eigen::Matrix<double, kRows, 12> Jb;
  Eigen::Matrix<double, kRows, 1> rb;
  int rows = 0;
  const auto fold = [&] {
    if (rows == 0) return;
    H.selfadjointView<Eigen::Upper>().rankUpdate(Jb.topRows(rows).transpose());
    g.noalias() += Jb.topRows(rows).transpose() * rb.head(rows);
    rows = 0;
  };
  Row6 Jq;
  Matrix36 Jq3;
  for (const PairFactor& f : factors) {
    const int mslot = w.slot(f.map_scan);
    if (mslot < 0) continue;
    const Features& map = *w.features[static_cast<size_t>(mslot)];
    const Pose& Xm = w.poses[static_cast<size_t>(mslot)];
    for (const Match& m : f.planar) {
      const double tau = times.planar[static_cast<size_t>(m.query)];
      const double r = planar_residual(pose, Xm, q.planar_points[m.query], map.planar_points[m.map],
                                       map.planar_normals[m.map], &Jq, nullptr);
      const Pose motion = motion_at(velocity, tau);
      // dr/dp' = n_q^T, the map normal in the scan's frame (the translation part of Jq).
      Row12 J;
      J << Jq, Jq.tail<3>() * deskew_jacobian(motion, raw.planar_points[m.query], tau);
      const double s = planar_weight * r * r;
      const double sw = std::sqrt(planar_weight * robust_weight(loss.kernel, s, loss.planar_scale));
      if (rows + 1 > kRows) fold();
      Jb.row(rows) = sw * J;
      rb[rows] = sw * r;
      ++rows;
      max_tau = std::max(max_tau, tau);
    }
    for (const Match& m : f.point) {
      const double tau = times.point[static_cast<size_t>(m.query)];
      const Eigen::Vector3d r = point_residual(pose, Xm, q.point_points[m.query], map.point_points[m.map], &Jq3, nullptr);
      const Pose motion = motion_at(velocity, tau);
      Eigen::Matrix<double, 3, 12> J;
      J << Jq3, pose.linear() * deskew_jacobian(motion, raw.point_points[m.query], tau);
      const double s = point_weight * r.squaredNorm();
      const double sw = std::sqrt(point_weight * robust_weight(loss.kernel, s, loss.point_scale));
      if (rows + 3 > kRows) fold();
      Jb.middleRows<3>(rows) = sw * J;
      rb.segment<3>(rows) = sw * r;
      rows += 3;
      max_tau = std::max(max_tau, tau);
    }
  }
  fold();
  H = Matrix12(H.selfadjointView<Eigen::Upper>());
  // Priors: the velocity towards its prediction, the pose step damped.
  for (int i = 0; i < 6; ++i) {
    const double wv = 1.0 / (prior.velocity_sigma[i] * prior.velocity_sigma[i]);
    H(6 + i, 6 + i) += wv;
    g[6 + i] += wv * (velocity[i] - prior.velocity[i]);
    H(i, i) += 1.0 / (prior.pose_sigma[i] * prior.pose_sigma[i]);
  }
  const Vector12 step = -H.ldlt().solve(g);
  if (!step.allFinite()) return 0.0;
  pose = retract(pose, step.head<6>());
  velocity += step.tail<6>();
  deskew(raw, times, velocity, deskewed);
  return step.tail<6>().norm() * max_tau;
}

}  // namespace form
