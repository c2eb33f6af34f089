#include "form/weak_direction.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace form {

void add_normal_scatter(const PairFactor& f, const Features& map, const Pose& Xm, Eigen::Matrix3d& scatter) {
  Eigen::Matrix3d local = Eigen::Matrix3d::Zero();  // in the map scan's frame, rotated once
  for (const Match& m : f.planar) {
    const Eigen::Vector3d& n = map.planar_normals[m.map];
    local.noalias() += n * n.transpose();
  }
  scatter.noalias() += Xm.linear() * local * Xm.linear().transpose();
}

Eigen::Matrix3d window_normal_scatter(const Window& w, std::span<const PairFactor> fs) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const PairFactor& f : fs) {
    const int m = w.slot(f.map_scan);
    if (w.slot(f.query_scan) < 0 || m < 0) continue;
    add_normal_scatter(f, *w.features[static_cast<size_t>(m)], w.poses[static_cast<size_t>(m)], scatter);
  }
  return scatter;
}

WeakDirection weak_direction(const Eigen::Matrix3d& scatter) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
  const Eigen::Vector3d l = es.eigenvalues();  // ascending
  WeakDirection d;
  d.axis = es.eigenvectors().col(0);
  d.ratio = l(1) > 0.0 ? std::max(l(0), 0.0) / l(1) : 0.0;
  return d;
}

double weakness(double ratio, double weak_ratio) {
  if (weak_ratio <= 0.0 || ratio >= weak_ratio) return 0.0;
  const double lo = weak_ratio / 3.0;
  if (ratio <= lo) return 1.0;
  return std::log(weak_ratio / ratio) / std::log(3.0);  // 0 at weak_ratio, 1 at lo
}

double floor_for_weak_direction(double floor, double ratio, double weak_ratio) {
  if (floor >= 1.0) return floor;
  return floor + weakness(ratio, weak_ratio) * (1.0 - floor);
}

}  // namespace form
