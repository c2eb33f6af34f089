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

WindowCovariance::WindowCovariance(const Eigen::MatrixXd& H, const Eigen::MatrixXd& F, std::vector<Matrix6d> D,
                                   std::vector<int> ids, double scale)
    : WindowCovariance(H, std::move(ids), scale) {
  if (F.rows() != H.rows() || F.cols() != H.cols() || 6 * D.size() != static_cast<size_t>(H.rows())) {
    throw Error("covariance: factor information or distortion blocks do not match the " + std::to_string(ids_.size()) +
                " poses");
  }
  F_ = F;
  D_ = std::move(D);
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
  if (!D_.empty()) {
    // Consider term: the rows of H^-1 F are (F X)^T, so the requested block of
    // H^-1 F D F H^-1 is sum_k (F X)_k^T D_k (F X)_k.
    const Eigen::MatrixXd Z = F_ * X;
    for (size_t k = 0; k < D_.size(); ++k) {
      const auto Zk = Z.middleRows<6>(6 * static_cast<int>(k));
      out.noalias() += Zk.transpose() * D_[k] * Zk;
    }
  }
  return 0.5 * scale_ * (out + out.transpose());
}

Matrix6d WindowCovariance::marginal(int scan) const { return joint({scan}); }

AnchoredCovariance::AnchoredCovariance(WindowCovariance conditional, int held, const Pose& X0, const Matrix6d& P0,
                                       std::vector<int> ids, std::vector<Pose> poses)
    : conditional_(std::move(conditional)), held_(held), X0_(X0), P0_(P0), ids_(std::move(ids)), poses_(std::move(poses)) {
  if (ids_.size() != poses_.size()) throw Error("covariance: " + std::to_string(ids_.size()) + " scans but " +
                                                std::to_string(poses_.size()) + " poses");
}

Eigen::MatrixXd AnchoredCovariance::joint(const std::vector<int>& scans) const {
  if (held_ < 0) return conditional_.joint(scans);
  const int m = static_cast<int>(scans.size());
  std::vector<int> free, free_at;  // the requested scans that are not held, and where
  std::vector<Matrix6d> carry(scans.size());
  for (int i = 0; i < m; ++i) {
    const int id = scans[static_cast<size_t>(i)];
    const auto it = std::find(ids_.begin(), ids_.end(), id);
    if (it == ids_.end()) throw Error("covariance: scan " + std::to_string(id) + " is not in the window");
    carry[static_cast<size_t>(i)] = carry_jacobian(X0_.inverse() * poses_[static_cast<size_t>(it - ids_.begin())]);
    if (id != held_) {
      free.push_back(id);
      free_at.push_back(i);
    }
  }
  Eigen::MatrixXd out(6 * m, 6 * m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      out.block<6, 6>(6 * i, 6 * j) = carry[static_cast<size_t>(i)] * P0_ * carry[static_cast<size_t>(j)].transpose();
  if (!free.empty()) {
    const Eigen::MatrixXd c = conditional_.joint(free);
    for (size_t i = 0; i < free.size(); ++i)
      for (size_t j = 0; j < free.size(); ++j)
        out.block<6, 6>(6 * free_at[i], 6 * free_at[j]) += c.block<6, 6>(6 * static_cast<int>(i), 6 * static_cast<int>(j));
  }
  return 0.5 * (out + out.transpose());
}

Matrix6d carry_jacobian(const Pose& rel) {
  // X0 (+) [w; v] carries X0 * rel to rotation R Exp(Rr^T w) and position
  // t + R0 (v - [tr]x w): in the carried pose's axes [Rr^T w; Rr^T (v - [tr]x w)].
  const Eigen::Matrix3d RrT = rel.linear().transpose();
  Matrix6d J = Matrix6d::Zero();
  J.topLeftCorner<3, 3>() = RrT;
  J.bottomLeftCorner<3, 3>() = -RrT * skew(rel.translation());
  J.bottomRightCorner<3, 3>() = RrT;
  return J;
}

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
