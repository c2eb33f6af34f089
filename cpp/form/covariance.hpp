#pragma once
// Marginal pose covariances from the dense Gauss-Newton information matrix of the window
// at the solution (beyond the paper). The covariance of slot k is the 6x6 block of H^{-1},
// found by solving H x = e_j for the 6 unit columns of that block with one Cholesky
// factorization (H is never inverted). With the motion-distortion model
// (distortion_covariance.hpp) each scan's pose also carries an offset b_k ~ N(0, D_k)
// that every one of its residuals shares and the estimator does not know; the error
// covariance is then the consider covariance H^-1 + H^-1 F D F H^-1, F the information of
// the match factors alone (H minus the priors).
//
// Frame and order: a covariance P of pose X (sensor-to-world) is that of the right
// increment d = [omega; v] of lie.hpp, X_true = retract(X, d): omega [rad] rotates about the
// sensor axes of X, v [m] is the position error in the sensor axes of X. Rows/columns
// 0-2 are rotation, 3-5 translation. covariance_in_world() gives the same error as a
// rotation about the world axes and a position error in world axes.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "form/lie.hpp"

namespace form {

class WindowCovariance {
 public:
  WindowCovariance() = default;
  // H: information over `ids` (one 6-block each, in this order). A block without
  // constraints gets a tiny floor (as in marginalization), i.e. a huge covariance.
  // Every covariance returned is multiplied by `scale` (Config::covariance_scale).
  WindowCovariance(const Eigen::MatrixXd& H, std::vector<int> ids, double scale = 1.0);
  // With the consider term: F the match-factor information (same layout as H), D one 6x6
  // block per pose.
  WindowCovariance(const Eigen::MatrixXd& H, const Eigen::MatrixXd& F, std::vector<Matrix6d> D, std::vector<int> ids,
                   double scale = 1.0);

  bool empty() const { return ids_.empty(); }
  bool contains(int scan) const { return slot(scan) >= 0; }
  // [H^{-1}] block of `scan`; throws form::Error when the scan is not in the system.
  Matrix6d marginal(int scan) const;
  // Joint covariance of several scans (6 rows per scan, in the given order).
  Eigen::MatrixXd joint(const std::vector<int>& scans) const;

 private:
  int slot(int scan) const;
  std::vector<int> ids_;
  double scale_ = 1.0;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd F_;         // empty without the consider term
  std::vector<Matrix6d> D_;
};

// Covariances of a window solved with its oldest pose held (the gauge, window_solve.cpp):
// the others' covariance given the held pose (a WindowCovariance over them) plus the held
// pose's own covariance carried rigidly to each of them. The held pose's covariance is the
// one it had before it became the oldest, so the absolute uncertainty accumulates along
// the run like the composition of its relative steps. (The estimator adds the drift of
// drift.hpp to the absolute marginals only, not to this joint covariance.) Without a held pose (the first
// scan, the filtering ablation) it is the WindowCovariance itself.
class AnchoredCovariance {
 public:
  AnchoredCovariance() = default;
  explicit AnchoredCovariance(WindowCovariance free) : conditional_(std::move(free)) {}
  // `conditional` covers every window scan but the held one (id `held`, pose X0, covariance
  // P0); `poses` are those of `ids`, every window scan, the held one included.
  AnchoredCovariance(WindowCovariance conditional, int held, const Pose& X0, const Matrix6d& P0, std::vector<int> ids,
                     std::vector<Pose> poses);
  bool empty() const { return conditional_.empty() && held_ < 0; }
  bool contains(int scan) const { return scan == held_ || conditional_.contains(scan); }
  Matrix6d marginal(int scan) const { return joint({scan}); }
  Eigen::MatrixXd joint(const std::vector<int>& scans) const;

 private:
  WindowCovariance conditional_;
  int held_ = -1;
  Pose X0_ = Pose::Identity();
  Matrix6d P0_ = Matrix6d::Zero();
  std::vector<int> ids_;
  std::vector<Pose> poses_;
};

// d(increment of X0 * rel) / d(increment of X0), rel fixed: how an error of a pose moves a
// pose rigidly attached to it (same increment convention).
Matrix6d carry_jacobian(const Pose& rel);

// P expressed as [world rotation error; world position error]: both halves rotated by R.
inline Matrix6d covariance_in_world(const Pose& X, const Matrix6d& P) {
  Matrix6d A = Matrix6d::Zero();
  A.topLeftCorner<3, 3>() = X.linear();
  A.bottomRightCorner<3, 3>() = X.linear();
  return A * P * A.transpose();
}

// Covariance of the relative pose local(Xa, Xb) (b in a's frame, same increment
// convention) from the joint covariance of (a, b) (12x12, a first), to first order.
Matrix6d relative_covariance(const Pose& Xa, const Pose& Xb, const Eigen::Matrix<double, 12, 12>& joint);

// Normalized estimation error squared e^T P^{-1} e with e = local(estimate, truth): the
// increment that takes the estimate to the truth, in the convention P describes.
double nees(const Pose& truth, const Pose& estimate, const Matrix6d& P);

}  // namespace form
