#pragma once
// Beyond constant velocity (Config::joint_deskew): the sensor's motion within a sweep as
// the polynomial through the window poses around it, in the tangent space of the sweep's
// own pose. Node 0 is the sweep start (t = 0, xi = 0) and node 1 the next sweep's start;
// further nodes (the previous sweep's start, the one after next, ... up to
// Config::sweep_curve_nodes), when present, raise its degree (Lagrange), which follows a
// sensor whose velocity changes within a sweep: on the simulator's handheld and ATV motion
// the cubic is 4x closer to the true path than constant velocity (docs/measurements.md, deskew).
//
// A curve through poses sampled once a sweep cannot follow motion faster than the sweeps
// (an ATV's 3-4 Hz roll: through the true poses the quartic is still 0.02-0.09 deg RMS off
// within the sweep). With a midpoint (Config::sweep_midpoint_scale) the curve gets one more
// node, at the middle of the sweep, whose value is the polynomial's there plus a free
// offset solved with the poses: the curve is then the polynomial plus b(tau) times the
// offset, with b the midpoint's Lagrange weight (zero at every other node).
#include <array>

#include "form/lie.hpp"

namespace form {

constexpr int kMaxCurveNodes = 7;  // up to 6 poses and the midpoint

struct SweepCurve {
  int nodes = 2;
  std::array<double, kMaxCurveNodes> t{};  // node times relative to the sweep start [s]
  std::array<Vector6d, kMaxCurveNodes> xi = zero_nodes();
  bool midpoint = false;  // the last node is the midpoint (its weight is b(tau), above)

 private:
  static std::array<Vector6d, kMaxCurveNodes> zero_nodes() {
    std::array<Vector6d, kMaxCurveNodes> z;
    z.fill(Vector6d::Zero());
    return z;
  }
};
// Exactly the same curve (the deskew along it is then the same, bit for bit).
bool same_curve(const SweepCurve& a, const SweepCurve& b);

// The derivative of the curve at tau by a node's value (reference; SweepMotion evaluates it
// faster): the Lagrange weight among the poses' nodes, and b(tau) for the midpoint.
double curve_weight(const SweepCurve& c, int node, double tau);
// The curve's value at tau (reference; SweepMotion evaluates it faster).
Vector6d curve_at(const SweepCurve& c, double tau);

// A curve prepared for evaluation at every keypoint: xi(tau) as monomial coefficients,
// and the weights of the own and the next pose (the solver's interpolated Jacobians).
class SweepMotion {
 public:
  SweepMotion() = default;
  explicit SweepMotion(const SweepCurve& curve);
  Vector6d xi(double tau) const {  // Horner, xi(0) = 0
    Vector6d x = c_[static_cast<size_t>(degree_ - 1)];
    for (int k = degree_ - 2; k >= 0; --k) x = x * tau + c_[static_cast<size_t>(k)];
    return x * tau;
  }
  Pose at(double tau) const;  // retract(Identity, xi(tau))
  Eigen::Vector3d offset(double tau) const {  // its translation
    Eigen::Vector3d x = c_[static_cast<size_t>(degree_ - 1)].tail<3>();
    for (int k = degree_ - 2; k >= 0; --k) x = x * tau + c_[static_cast<size_t>(k)].tail<3>();
    return x * tau;
  }
  // at(tau) * p (and the rotated normal n when given), without forming the matrix: the
  // per-keypoint form the solver uses. Returns the translation part (the sensor's offset).
  Eigen::Vector3d apply(double tau, Eigen::Vector3d& p, Eigen::Vector3d* n = nullptr) const;
  double span() const { return t_[1]; }  // time to the next node: the sweep [s]
  // The derivatives of xi(tau) by the nodes' values (curve_weight).
  double own_weight(double tau) const { return basis(0, tau); }
  double next_weight(double tau) const { return basis(1, tau); }
  double weight(int node, double tau) const { return basis(node, tau); }  // node < nodes
  int nodes() const { return nodes_; }

 private:
  double basis(int node, double tau) const;
  std::array<Vector6d, kMaxCurveNodes - 1> c_ = zero_coefficients();  // of tau^1 .. tau^degree
  int nodes_ = 1;
  int pose_nodes_ = 1;  // the nodes besides the midpoint
  int degree_ = 1;  // c_[degree_ - 1] is the highest used (zero when there is no other node)
  std::array<double, kMaxCurveNodes> t_{};
  std::array<double, kMaxCurveNodes> inv_den_ = ones();  // 1 / prod (t_j - t_k) per node
  static std::array<Vector6d, kMaxCurveNodes - 1> zero_coefficients() {
    std::array<Vector6d, kMaxCurveNodes - 1> z;
    z.fill(Vector6d::Zero());
    return z;
  }
  static std::array<double, kMaxCurveNodes> ones() {
    std::array<double, kMaxCurveNodes> o;
    o.fill(1.0);
    return o;
  }
};

}  // namespace form
