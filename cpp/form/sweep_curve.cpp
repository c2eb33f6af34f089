#include "form/sweep_curve.hpp"

#include <Eigen/LU>
#include <cmath>
#include <utility>

namespace form {

namespace {
// Lagrange basis weight of `node` among the first n nodes.
double lagrange(const SweepCurve& c, int n, int node, double tau) {
  double w = 1.0;
  for (int k = 0; k < n; ++k) {
    if (k == node) continue;
    w *= (tau - c.t[static_cast<size_t>(k)]) / (c.t[static_cast<size_t>(node)] - c.t[static_cast<size_t>(k)]);
  }
  return w;
}
}  // namespace

double curve_weight(const SweepCurve& c, int node, double tau) {
  const int poses = c.midpoint ? c.nodes - 1 : c.nodes;
  return lagrange(c, node < poses ? poses : c.nodes, node, tau);
}

bool same_curve(const SweepCurve& a, const SweepCurve& b) {
  if (a.nodes != b.nodes || a.midpoint != b.midpoint) return false;
  for (size_t j = 0; j < static_cast<size_t>(a.nodes); ++j) {
    if (a.t[j] != b.t[j] || a.xi[j] != b.xi[j]) return false;
  }
  return true;
}

Vector6d curve_at(const SweepCurve& c, double tau) {
  Vector6d xi = Vector6d::Zero();
  for (int j = 1; j < c.nodes; ++j) xi += lagrange(c, c.nodes, j, tau) * c.xi[static_cast<size_t>(j)];
  return xi;
}

SweepMotion::SweepMotion(const SweepCurve& curve)
    : nodes_(curve.nodes), pose_nodes_(curve.midpoint ? curve.nodes - 1 : curve.nodes), t_(curve.t) {
  const int n = curve.nodes - 1;  // nodes besides the sweep start, where xi = 0
  if (n <= 0) return;
  degree_ = n;
  // Vandermonde rows [t, t^2, ..., t^n] of those nodes: the monomial coefficients.
  Eigen::MatrixXd V(n, n), X(n, 6);
  for (int j = 0; j < n; ++j) {
    const double t = curve.t[static_cast<size_t>(j + 1)];
    double tk = t;
    for (int k = 0; k < n; ++k, tk *= t) V(j, k) = tk;
    X.row(j) = curve.xi[static_cast<size_t>(j + 1)].transpose();
  }
  const Eigen::MatrixXd C = V.fullPivLu().solve(X);
  for (int k = 0; k < n; ++k) c_[static_cast<size_t>(k)] = C.row(k).transpose();
  // Weights over the poses' nodes (their Lagrange basis; the midpoint's over all nodes).
  for (int j = 0; j < nodes_; ++j) {
    double d = 1.0;
    for (int k = 0; k < pose_nodes_; ++k)
      if (k != j) d *= t_[static_cast<size_t>(j)] - t_[static_cast<size_t>(k)];
    inv_den_[static_cast<size_t>(j)] = 1.0 / d;
  }
}

double SweepMotion::basis(int node, double tau) const {
  double w = inv_den_[static_cast<size_t>(node)];
  for (int k = 0; k < pose_nodes_; ++k)
    if (k != node) w *= tau - t_[static_cast<size_t>(k)];
  return w;
}

namespace {
// sin(t) / t and (1 - cos t) / t^2 from t^2: their series for the small angles of a sweep
// (error below 1e-9 under 0.2 rad, no trigonometry per keypoint), else exactly.
inline std::pair<double, double> rodrigues_coefficients(double t2) {
  if (t2 < 0.04) {
    return {1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0)),
            0.5 * (1.0 - t2 / 12.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0)))};
  }
  const double t = std::sqrt(t2);
  return {std::sin(t) / t, (1.0 - std::cos(t)) / t2};
}
}  // namespace

Eigen::Vector3d SweepMotion::apply(double tau, Eigen::Vector3d& p, Eigen::Vector3d* n) const {
  const Vector6d x = xi(tau);
  const Eigen::Vector3d w = x.head<3>();
  const auto [a, b] = rodrigues_coefficients(w.squaredNorm());
  // Rodrigues on the vector: R v = v + a (w x v) + b (w x (w x v)).
  const auto rotate = [&](Eigen::Vector3d& v) {
    const Eigen::Vector3d wv = w.cross(v);
    v += a * wv + b * w.cross(wv);
  };
  rotate(p);
  if (n != nullptr) rotate(*n);
  p += x.tail<3>();
  return x.tail<3>();
}

Pose SweepMotion::at(double tau) const {
  const Vector6d x = xi(tau);
  const Eigen::Vector3d w = x.head<3>();
  const auto [a, b] = rodrigues_coefficients(w.squaredNorm());
  const Eigen::Matrix3d K = skew(w);
  Pose T;
  T.linear() = Eigen::Matrix3d::Identity() + a * K + b * K * K;
  T.translation() = x.tail<3>();
  return T;
}

}  // namespace form
