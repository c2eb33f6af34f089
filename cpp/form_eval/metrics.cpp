#include "form_eval/metrics.hpp"

#include <Eigen/SVD>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "form/error.hpp"

namespace form::eval {

PoseError pose_error(const form::Pose& a, const form::Pose& b) {
  const form::Pose delta = a.inverse() * b;
  // Angle of the unit quaternion, in [0, pi]: 2 atan2(|v|, |w|) stays accurate near 0.
  const Eigen::Quaterniond q = Eigen::Quaterniond(delta.linear()).normalized();
  const double angle = 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
  return {delta.translation().norm(), angle * 180.0 / std::numbers::pi};
}

std::pair<double, double> rms(const std::vector<PoseError>& errors) {
  if (errors.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan};
  }
  double sum_t = 0.0, sum_r = 0.0;
  for (const PoseError& e : errors) {
    sum_t += e.trans_m * e.trans_m;
    sum_r += e.rot_deg * e.rot_deg;
  }
  const auto n = static_cast<double>(errors.size());
  return {std::sqrt(sum_t / n), std::sqrt(sum_r / n)};
}

std::vector<WindowError> rte_windows(const Aligned& aligned, double window_m) {
  if (!(window_m > 0.0) || !std::isfinite(window_m)) {
    throw form::Error("RTE window must be a positive number of metres, got " + std::to_string(window_m));
  }
  const std::vector<form::Pose>& gt = aligned.gt;
  const std::vector<form::Pose>& est = aligned.est;
  const std::size_t n = gt.size();

  // Cumulative ground-truth path length, summed in order like numpy.cumsum.
  std::vector<double> path(n, 0.0);
  for (std::size_t k = 1; k < n; ++k) {
    path[k] = path[k - 1] + (gt[k].translation() - gt[k - 1].translation()).norm();
  }

  std::vector<WindowError> windows;
  std::size_t end = 1, previous_end = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (end < n && path[end] - path[i] < window_m) ++end;
    if (end >= n) break;
    if (end == previous_end) continue;  // same end as the last window: skip
    const form::Pose gt_delta = gt[i].inverse() * gt[end];
    const form::Pose est_delta = est[i].inverse() * est[end];
    windows.push_back({i, end, pose_error(gt_delta, est_delta)});
    previous_end = end;
  }
  return windows;
}

RteResult rte(const Aligned& aligned, double window_m) {
  const std::vector<WindowError> windows = rte_windows(aligned, window_m);
  std::vector<PoseError> errors;
  errors.reserve(windows.size());
  for (const WindowError& w : windows) errors.push_back(w.error);
  const auto [t, r] = rms(errors);
  return {window_m, t, r, static_cast<int>(windows.size())};
}

std::vector<RteResult> rte(const Aligned& aligned, const std::vector<double>& windows_m) {
  std::vector<RteResult> out;
  out.reserve(windows_m.size());
  for (double w : windows_m) out.push_back(rte(aligned, w));
  return out;
}

AteResult ate_first_pose(const Aligned& aligned) {
  std::vector<PoseError> errors;
  errors.reserve(aligned.size());
  for (std::size_t k = 0; k < aligned.size(); ++k) errors.push_back(pose_error(aligned.gt[k], aligned.est[k]));
  const auto [t, r] = rms(errors);
  return {t, r};
}

form::Pose se3_alignment(const Aligned& aligned) {
  const std::size_t n = aligned.size();
  form::Pose T = form::Pose::Identity();
  if (n == 0) return T;
  Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(n)), dst(3, static_cast<Eigen::Index>(n));
  for (std::size_t k = 0; k < n; ++k) {
    src.col(static_cast<Eigen::Index>(k)) = aligned.est[k].translation();
    dst.col(static_cast<Eigen::Index>(k)) = aligned.gt[k].translation();
  }
  if (n < 2) {
    T.translation() = dst.col(0) - src.col(0);
    return T;
  }
  // On a (nearly) straight path the rotation about the line is not determined by the
  // positions, and Umeyama returns an arbitrary one. Then the rotation comes from the
  // orientations instead (chordal mean of gt_k R_k^T), the translation from the centroids.
  const Eigen::Vector3d src_mean = src.rowwise().mean(), dst_mean = dst.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix3Xd> spread(dst.colwise() - dst_mean);
  const Eigen::Vector3d sv = spread.singularValues();
  if (!(sv[1] > 1e-3 * sv[0])) {
    Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < n; ++k) sum += aligned.gt[k].linear() * aligned.est[k].linear().transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
    if (R.determinant() < 0) {
      Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
      D(2, 2) = -1;
      R = svd.matrixU() * D * svd.matrixV().transpose();
    }
    T.linear() = R;
    T.translation() = dst_mean - R * src_mean;
    return T;
  }
  const Eigen::Matrix4d M = Eigen::umeyama(src, dst, false);  // Umeyama (1991), no scale
  T.linear() = M.topLeftCorner<3, 3>();
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

AteResult ate_se3_aligned(const Aligned& aligned) {
  const form::Pose T = se3_alignment(aligned);
  std::vector<PoseError> errors;
  errors.reserve(aligned.size());
  for (std::size_t k = 0; k < aligned.size(); ++k) {
    errors.push_back(pose_error(aligned.gt[k], T * aligned.est[k]));
  }
  const auto [t, r] = rms(errors);
  return {t, r};
}

}  // namespace form::eval
