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

SweepCurve scan_motion_curve(const ScanMotionCurve& c, const Pose& pose, const Vector6d& velocity) {
  SweepCurve out;
  out.nodes = 2 + c.previous;
  out.t[1] = c.period;
  out.xi[1] = velocity * c.period;
  for (int j = 0; j < c.previous; ++j) {
    out.t[static_cast<size_t>(2 + j)] = c.t[static_cast<size_t>(j)];
    out.xi[static_cast<size_t>(2 + j)] = local(pose, c.poses[static_cast<size_t>(j)]);
  }
  return out;
}

double refine_scan_motion(std::span<const PairFactor> factors, const Window& w, const Features& raw,
                          const FeatureTimes& times, const ScanMotionPrior& prior, const ScanMotionCurve& curve,
                          double planar_weight, double point_weight, const RobustLoss& loss, Pose& pose,
                          Vector6d& velocity, Features& deskewed) {
  const SweepCurve c = scan_motion_curve(curve, pose, velocity);
  const SweepMotion motion(c);
  // `deskewed` is at the velocity of the last call but not at the pose the ICP loop has
  // moved since, on which a curve through earlier poses also depends (by at most the
  // weight of those nodes, 1/8 of the pose step for a quadratic): the loop converges with
  // the pose, and each call ends with the keypoints deskewed at its result.
  //
  // The earlier nodes are held in the world, so a step d of the pose moves them by
  // d local(X (+) d, Y) / d d = [[-I, 0], [[t_Y]x, -I]] (to first order) in the sweep's
  // tangent space; a keypoint at tau moves with their sum, Lagrange-weighted: the rows
  // nD * that = -(L2 + L3) nD + [nD_t * (L2 [t_2]x + L3 [t_3]x), 0].
  std::array<Eigen::Matrix3d, 2> K;
  for (int j = 0; j < curve.previous; ++j) K[static_cast<size_t>(j)] = skew(c.xi[static_cast<size_t>(2 + j)].tail<3>());
  const auto add_held = [&](double tau, const auto& nD, auto&& J) {
    double sum = 0.0;
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    for (int j = 0; j < curve.previous; ++j) {
      const double l = motion.weight(2 + j, tau);
      sum += l;
      M += l * K[static_cast<size_t>(j)];
    }
    J -= sum * nD;
    J.leftCols(3) += nD.rightCols(3) * M;
  };
  Matrix12 H = Matrix12::Zero();
  Vector12 g = Vector12::Zero();
  const Features& q = deskewed;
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
  // d p' / d xi(tau) of the keypoint p' = motion.at(tau) p, and the weight of the velocity
  // (the next node is at velocity * period) in xi(tau).
  const auto point_jacobian = [&](double tau, const Eigen::Vector3d& p, Eigen::Matrix<double, 3, 6>& D) {
    D = deskew_jacobian(motion.at(tau), p, 1.0);
    return motion.next_weight(tau) * curve.period;
  };
  Row6 Jq;
  Matrix36 Jq3;
  Eigen::Matrix<double, 3, 6> D;
  for (const PairFactor& f : factors) {
    const int mslot = w.slot(f.map_scan);
    if (mslot < 0) continue;
    const Features& map = *w.features[static_cast<size_t>(mslot)];
    const Pose& Xm = w.poses[static_cast<size_t>(mslot)];
    for (const Match& m : f.planar) {
      const double tau = times.planar[static_cast<size_t>(m.query)];
      const double r = planar_residual(pose, Xm, q.planar_points[m.query], map.planar_points[m.map],
                                       map.planar_normals[m.map], &Jq, nullptr);
      const double lv = point_jacobian(tau, raw.planar_points[m.query], D);
      // dr/dp' = n_q^T, the map normal in the scan's frame (the translation part of Jq).
      const Row6 nD = Jq.tail<3>() * D;
      Row12 J;
      J << Jq, lv * nD;
      if (curve.previous > 0) add_held(tau, nD, J.head<6>());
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
      const double lv = point_jacobian(tau, raw.point_points[m.query], D);
      const Matrix36 RD = pose.linear() * D;
      Eigen::Matrix<double, 3, 12> J;
      J << Jq3, lv * RD;
      if (curve.previous > 0) add_held(tau, RD, J.leftCols<6>());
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
  H.block<3, 3>(9, 9) += prior.translation_hold;
  g.segment<3>(9) += prior.translation_hold * (velocity.tail<3>() - prior.velocity.tail<3>());
  const Vector12 step = -H.ldlt().solve(g);
  if (!step.allFinite()) return 0.0;
  pose = retract(pose, step.head<6>());
  velocity += step.tail<6>();
  if (curve.previous > 0) {
    deskew(raw, times, SweepMotion(scan_motion_curve(curve, pose, velocity)), deskewed);
  } else {
    deskew(raw, times, velocity, deskewed);
  }
  return step.tail<6>().norm() * max_tau;
}

}  // namespace form
