#include "form/covariance.hpp"

#include <algorithm>
#include <string>

#include "form/error.hpp"

namespace form {

WindowCovariance::WindowCovariance(const Eigen::MatrixXd& H, std::vector<int> ids, double scale)
    : ids_(std::move(ids)), scale_(scale) {
  if (H.rows() != 6 * static_cast<int>(ids_.size()) || H.cols() != H.rows()) {
    throw Error("covariance: information matrix is " + std::to_string(H.rows()) + " x " + std::to_string(H.cols()) +
                " for " + std::to_string(ids_.size()) + " poses");
  }
  // Same floor as the marginalization: only matters for a pose without any constraint.
  Eigen::MatrixXd A = 0.5 * (H + H.transpose());
  A.diagonal().array() += 1e-9;
  llt_.compute(A);
  if (llt_.info() != Eigen::Success) throw Error("covariance: information matrix is not positive definite");
}

int WindowCovariance::slot(int scan) const {
  const auto it = std::find(ids_.begin(), ids_.end(), scan);
  return it == ids_.end() ? -1 : static_cast<int>(it - ids_.begin());
}

Eigen::MatrixXd WindowCovariance::joint(const std::vector<int>& scans) const {
  const int n = 6 * static_cast<int>(ids_.size()), m = 6 * static_cast<int>(scans.size());
  std::vector<int> slots;
  for (int id : scans) {
    const int s = slot(id);
    if (s < 0) throw Error("covariance: scan " + std::to_string(id) + " is not in the window");
    slots.push_back(s);
  }
  // The unit columns of the requested blocks: H X = E gives the columns of H^{-1}.
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, m);
  for (size_t i = 0; i < slots.size(); ++i) E.block<6, 6>(6 * slots[i], 6 * static_cast<int>(i)).setIdentity();
  const Eigen::MatrixXd X = llt_.solve(E);
  Eigen::MatrixXd out(m, m);
  for (size_t i = 0; i < slots.size(); ++i) out.middleRows<6>(6 * static_cast<int>(i)) = X.middleRows<6>(6 * slots[i]);
  return 0.5 * scale_ * (out + out.transpose());
}

Matrix6d WindowCovariance::marginal(int scan) const { return joint({scan}); }

Matrix6d relative_covariance(const Pose& Xa, const Pose& Xb, const Eigen::Matrix<double, 12, 12>& joint) {
  // rel = local(Xa, Xb): rotation Ra^T Rb, translation t = Ra^T (tb - ta). With
  // Xa (+) da and Xb (+) db: d_rot = wb - Rr^T wa, d_pos = vb - Rr^T va + Rr^T [t]x wa.
  const Eigen::Matrix3d Rrt = (Xa.linear().transpose() * Xb.linear()).transpose();
  const Eigen::Vector3d t = Xa.linear().transpose() * (Xb.translation() - Xa.translation());
  Eigen::Matrix<double, 6, 12> J = Eigen::Matrix<double, 6, 12>::Zero();
  J.block<3, 3>(0, 0) = -Rrt;
  J.block<3, 3>(3, 0) = Rrt * skew(t);
  J.block<3, 3>(3, 3) = -Rrt;
  J.block<6, 6>(0, 6).setIdentity();
  const Matrix6d P = J * joint * J.transpose();
  return 0.5 * (P + P.transpose());
}

double nees(const Pose& truth, const Pose& estimate, const Matrix6d& P) {
  const Vector6d e = local(estimate, truth);
  return e.dot(P.ldlt().solve(e));
}

}  // namespace form
