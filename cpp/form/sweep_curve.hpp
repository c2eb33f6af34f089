#pragma once
// Beyond constant velocity (Config::joint_deskew): the sensor's motion within a sweep as
// the polynomial through the window poses around it, in the tangent space of the sweep's
// own pose. Node 0 is the sweep start (t = 0, xi = 0) and node 1 the next sweep's start;
// nodes 2 and 3 (the previous sweep's start, the one after next), when present, make it
// quadratic or cubic (Lagrange), which follows a sensor whose velocity changes within a
// sweep: on the simulator's handheld and ATV motion the cubic is 4x closer to the true
// path than constant velocity (README, deskew).
#include <array>

#include "form/lie.hpp"

namespace form {

struct SweepCurve {
  int nodes = 2;
  std::array<double, 4> t{};  // node times relative to the sweep start [s]
  std::array<Vector6d, 4> xi{Vector6d::Zero(), Vector6d::Zero(), Vector6d::Zero(), Vector6d::Zero()};
};
// Exactly the same curve (the deskew along it is then the same, bit for bit).
bool same_curve(const SweepCurve& a, const SweepCurve& b);

// Lagrange basis weight of `node` at time tau.
double curve_weight(const SweepCurve& c, int node, double tau);
// The curve's value at tau (reference; SweepMotion evaluates it faster).
Vector6d curve_at(const SweepCurve& c, double tau);

// A curve prepared for evaluation at every keypoint: xi(tau) as monomial coefficients,
// and the weights of the own and the next pose (the solver's interpolated Jacobians).
class SweepMotion {
 public:
  SweepMotion() = default;
  explicit SweepMotion(const SweepCurve& curve);
  Vector6d xi(double tau) const { return ((c_[2] * tau + c_[1]) * tau + c_[0]) * tau; }
  Pose at(double tau) const;  // retract(Identity, xi(tau))
  Eigen::Vector3d offset(double tau) const {  // its translation
    return ((c_[2].tail<3>() * tau + c_[1].tail<3>()) * tau + c_[0].tail<3>()) * tau;
  }
  // at(tau) * p (and the rotated normal n when given), without forming the matrix: the
  // per-keypoint form the solver uses. Returns the translation part (the sensor's offset).
  Eigen::Vector3d apply(double tau, Eigen::Vector3d& p, Eigen::Vector3d* n = nullptr) const;
  double span() const { return t_[1]; }  // time to the next node: the sweep [s]
  double own_weight(double tau) const { return basis(0, tau); }
  double next_weight(double tau) const { return basis(1, tau); }
  double weight(int node, double tau) const { return basis(node, tau); }  // node < nodes
  int nodes() const { return nodes_; }

 private:
  double basis(int node, double tau) const;
  std::array<Vector6d, 3> c_{Vector6d::Zero(), Vector6d::Zero(), Vector6d::Zero()};
  int nodes_ = 1;
  std::array<double, 4> t_{};
  std::array<double, 4> inv_den_{1.0, 1.0, 1.0, 1.0};  // 1 / prod (t_j - t_k) per node
};

}  // namespace form
