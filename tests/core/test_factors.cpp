// Analytic Jacobians of Eqs. (3) and (4) against central differences.
#include <gtest/gtest.h>

#include <random>

#include "form/factors.hpp"

namespace form {
namespace {

Pose random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vector6d d;
  for (int i = 0; i < 6; ++i) d[i] = u(rng) * (i < 3 ? 1.5 : 10.0);
  return retract(Pose::Identity(), d);
}

Eigen::Vector3d random_vec(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

TEST(Factors, PlanarJacobiansMatchNumerical) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose Xq = random_pose(rng), Xm = random_pose(rng);
    const Eigen::Vector3d pq = random_vec(rng, 20), pm = random_vec(rng, 20);
    const Eigen::Vector3d n = random_vec(rng, 1).normalized();
    Row6 Jq, Jm;
    planar_residual(Xq, Xm, pq, pm, n, &Jq, &Jm);
    const double h = 1e-6;
    for (int i = 0; i < 6; ++i) {
      Vector6d d = Vector6d::Zero();
      d[i] = h;
      const double nq = (planar_residual(retract(Xq, d), Xm, pq, pm, n) - planar_residual(retract(Xq, -d), Xm, pq, pm, n)) / (2 * h);
      const double nm = (planar_residual(Xq, retract(Xm, d), pq, pm, n) - planar_residual(Xq, retract(Xm, -d), pq, pm, n)) / (2 * h);
      EXPECT_NEAR(Jq[i], nq, 1e-5 * (1 + std::abs(nq)));
      EXPECT_NEAR(Jm[i], nm, 1e-5 * (1 + std::abs(nm)));
    }
  }
}

// The planar terms accumulate J_q only, from T = X_m^-1 X_q: J_m must be -J_q Ad(T^-1), and
// the relative form must give the two-pose residual and J_q.
TEST(Factors, PlanarMapJacobianIsTheRelativeAdjointOfTheQueryOne) {
  std::mt19937 rng(9);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose Xq = random_pose(rng), Xm = random_pose(rng);
    const Matrix6d A = relative_adjoint(Xm.inverse() * Xq);
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector3d pq = random_vec(rng, 20), pm = random_vec(rng, 20);
      const Eigen::Vector3d n = random_vec(rng, 1).normalized();
      Row6 Jq, Jm;
      planar_residual(Xq, Xm, pq, pm, n, &Jq, &Jm);
      const Row6 mapped = -Jq * A;
      Row6 Jr;
      const double r = planar_residual(Xq, Xm, pq, pm, n);
      EXPECT_NEAR(planar_residual_relative(Xm.inverse() * Xq, pq, pm, n, &Jr), r, 1e-9 * (1 + std::abs(r)));
      for (int i = 0; i < 6; ++i) EXPECT_NEAR(Jr[i], Jq[i], 1e-9 * (1 + Jq.norm())) << trial << " " << i;
      for (int i = 0; i < 6; ++i) EXPECT_NEAR(mapped[i], Jm[i], 1e-9 * (1 + Jm.norm())) << trial << " " << i;
    }
  }
}

TEST(Factors, PointJacobiansMatchNumerical) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose Xq = random_pose(rng), Xm = random_pose(rng);
    const Eigen::Vector3d pq = random_vec(rng, 20), pm = random_vec(rng, 20);
    Matrix36 Jq, Jm;
    point_residual(Xq, Xm, pq, pm, &Jq, &Jm);
    const double h = 1e-6;
    for (int i = 0; i < 6; ++i) {
      Vector6d d = Vector6d::Zero();
      d[i] = h;
      const Eigen::Vector3d nq = (point_residual(retract(Xq, d), Xm, pq, pm) - point_residual(retract(Xq, -d), Xm, pq, pm)) / (2 * h);
      const Eigen::Vector3d nm = (point_residual(Xq, retract(Xm, d), pq, pm) - point_residual(Xq, retract(Xm, -d), pq, pm)) / (2 * h);
      EXPECT_LT((Jq.col(i) - nq).norm(), 1e-5 * (1 + nq.norm()));
      EXPECT_LT((Jm.col(i) - nm).norm(), 1e-5 * (1 + nm.norm()));
    }
  }
}

TEST(Factors, ResidualsHandComputed) {
  // Identity map pose, query shifted 0.3 m along the plane normal (z).
  Pose Xq = Pose::Identity();
  Xq.translation() = Eigen::Vector3d(0, 0, 0.3);
  const Pose Xm = Pose::Identity();
  EXPECT_NEAR(planar_residual(Xq, Xm, {1, 2, 0}, {5, -1, 0}, {0, 0, 1}), 0.3, 1e-12);
  const Eigen::Vector3d r = point_residual(Xq, Xm, {1, 2, 0}, {1, 2, 0});
  EXPECT_NEAR((r - Eigen::Vector3d(0, 0, 0.3)).norm(), 0.0, 1e-12);
}

TEST(Factors, PairLinearizationIsSumOfResiduals) {
  std::mt19937 rng(3);
  Features q, m;
  PairFactor f;
  for (int i = 0; i < 50; ++i) {
    q.planar_points.push_back(random_vec(rng, 10));
    m.planar_points.push_back(random_vec(rng, 10));
    m.planar_normals.push_back(random_vec(rng, 1).normalized());
    q.point_points.push_back(random_vec(rng, 10));
    m.point_points.push_back(random_vec(rng, 10));
    f.planar.push_back({i, i});
    f.point.push_back({i, 49 - i});
  }
  const Pose Xq = random_pose(rng), Xm = random_pose(rng);
  const double w = 100.0;
  const PairLinearization lin = linearize_pair(f, q, m, Xq, Xm, w);
  Matrix12d H = Matrix12d::Zero();
  Vector12d g = Vector12d::Zero();
  double cost = 0;
  for (const Match& mm : f.planar) {
    Row6 a, b;
    const double r = planar_residual(Xq, Xm, q.planar_points[mm.query], m.planar_points[mm.map], m.planar_normals[mm.map], &a, &b);
    Eigen::Matrix<double, 1, 12> J;
    J << a, b;
    H += w * J.transpose() * J;
    g += w * J.transpose() * r;
    cost += 0.5 * w * r * r;
  }
  for (const Match& mm : f.point) {
    Matrix36 a, b;
    const Eigen::Vector3d r = point_residual(Xq, Xm, q.point_points[mm.query], m.point_points[mm.map], &a, &b);
    Eigen::Matrix<double, 3, 12> J;
    J << a, b;
    H += w * J.transpose() * J;
    g += w * J.transpose() * r;
    cost += 0.5 * w * r.squaredNorm();
  }
  EXPECT_LT((lin.H - H).norm(), 1e-8 * H.norm());
  EXPECT_LT((lin.g - g).norm(), 1e-8 * g.norm());
  EXPECT_NEAR(lin.cost, cost, 1e-9 * cost);
  EXPECT_NEAR(pair_cost(f, q, m, Xq, Xm, w), cost, 1e-9 * cost);
}

}  // namespace
}  // namespace form
