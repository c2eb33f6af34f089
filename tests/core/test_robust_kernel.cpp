// Robust kernels (robust_kernel.hpp) and the robustified matching cost: hand-computed
// values, weights as the derivative of rho, the gradient of the robust cost against
// central differences, and a solve with gross outlier matches.
#include <gtest/gtest.h>

#include <cmath>
#include <Eigen/Eigenvalues>
#include <random>

#include "form/config.hpp"
#include "form/error.hpp"
#include "form/factors.hpp"
#include "form/smoother.hpp"

namespace form {
namespace {

constexpr RobustKernel kKernels[] = {RobustKernel::Huber, RobustKernel::Cauchy, RobustKernel::GemanMcClure};

TEST(RobustKernel, HandComputedValues) {
  // Huber, c = 1: quadratic inside, 2 c |r| - c^2 outside.
  EXPECT_DOUBLE_EQ(robust_rho(RobustKernel::Huber, 0.25, 1.0), 0.25);
  EXPECT_DOUBLE_EQ(robust_weight(RobustKernel::Huber, 0.25, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(robust_rho(RobustKernel::Huber, 4.0, 1.0), 3.0);
  EXPECT_DOUBLE_EQ(robust_weight(RobustKernel::Huber, 4.0, 1.0), 0.5);
  // Cauchy, c = 2, s = 4: c^2 log 2, weight 1 / 2.
  EXPECT_NEAR(robust_rho(RobustKernel::Cauchy, 4.0, 2.0), 4.0 * std::log(2.0), 1e-15);
  EXPECT_DOUBLE_EQ(robust_weight(RobustKernel::Cauchy, 4.0, 2.0), 0.5);
  // Geman-McClure, c = 1, s = 1: 1 / 2, weight 1 / 4; s = 3: 3 / 4, weight 1 / 16.
  EXPECT_DOUBLE_EQ(robust_rho(RobustKernel::GemanMcClure, 1.0, 1.0), 0.5);
  EXPECT_DOUBLE_EQ(robust_weight(RobustKernel::GemanMcClure, 1.0, 1.0), 0.25);
  EXPECT_DOUBLE_EQ(robust_rho(RobustKernel::GemanMcClure, 3.0, 1.0), 0.75);
  EXPECT_DOUBLE_EQ(robust_weight(RobustKernel::GemanMcClure, 3.0, 1.0), 1.0 / 16.0);
  // None is least squares.
  EXPECT_DOUBLE_EQ(robust_rho(RobustKernel::None, 7.0, 0.1), 7.0);
  EXPECT_DOUBLE_EQ(robust_weight(RobustKernel::None, 7.0, 0.1), 1.0);
}

TEST(RobustKernel, WeightIsDerivativeOfRhoAndQuadraticNearZero) {
  for (RobustKernel k : kKernels) {
    for (double c : {0.5, 1.0, 3.0}) {
      EXPECT_NEAR(robust_rho(k, 1e-8, c), 1e-8, 1e-12) << robust_kernel_name(k);
      EXPECT_DOUBLE_EQ(robust_weight(k, 0.0, c), 1.0);
      for (double s : {0.01, 0.3, 2.0, 9.5, 40.0, 1e3}) {
        const double h = 1e-6 * s;
        const double numeric = (robust_rho(k, s + h, c) - robust_rho(k, s - h, c)) / (2 * h);
        EXPECT_NEAR(robust_weight(k, s, c), numeric, 1e-6) << robust_kernel_name(k) << " c=" << c << " s=" << s;
        EXPECT_LE(robust_rho(k, s, c), s * (1 + 1e-12));  // never costs more than least squares
      }
    }
  }
}

TEST(RobustKernel, NamesRoundTripAndBadNamesAreRejected) {
  for (const std::string& n : robust_kernel_names()) EXPECT_EQ(robust_kernel_name(parse_robust_kernel(n)), n);
  EXPECT_THROW(parse_robust_kernel("tukey"), Error);
  EXPECT_THROW(parse_robust_kernel("Cauchy"), Error);
  Config c;
  c.robust_scale = -1.0;
  EXPECT_THROW(validate(c), Error);
  c.robust_scale = std::nan("");
  EXPECT_THROW(validate(c), Error);
  c = Config();
  c.robust_scale_floor = 0.0;
  EXPECT_THROW(validate(c), Error);
  c = Config();
  c.robust_kernel = static_cast<RobustKernel>(17);
  try {
    validate(c);
    FAIL() << "expected form::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("robust_kernel"), std::string::npos);
  }
}

TEST(RobustKernel, SpreadAndAutomaticScale) {
  // |u| = 0.1 .. 2.0: the median is 1.1 (element 10 of 20 after sorting).
  std::vector<double> u;
  for (int i = 20; i >= 1; --i) u.push_back(0.1 * i);
  std::vector<double> copy = u;
  EXPECT_NEAR(robust_spread(copy, 1), 1.4826 * 1.1, 1e-12);
  copy = u;
  EXPECT_NEAR(robust_spread(copy, 3), 1.1 / 1.5382, 1e-12);
  copy = u;
  EXPECT_NEAR(automatic_robust_scale(RobustKernel::Cauchy, copy, 1, 1.0), 2.3849 * 1.4826 * 1.1, 1e-12);
  copy = u;  // the floor wins when the residuals are tighter than it
  EXPECT_NEAR(automatic_robust_scale(RobustKernel::Huber, copy, 1, 5.0), 1.345 * 5.0, 1e-12);
  std::vector<double> few = {10.0, 20.0};  // too few to measure: the floor
  EXPECT_NEAR(automatic_robust_scale(RobustKernel::GemanMcClure, few, 1, 1.0), 3.8, 1e-12);
  // Gaussian residuals of unit sigma: the spread estimates 1.
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1);
  std::vector<double> g1, g3;
  for (int i = 0; i < 20000; ++i) {
    g1.push_back(std::abs(n(rng)));
    g3.push_back(Eigen::Vector3d(n(rng), n(rng), n(rng)).norm());
  }
  EXPECT_NEAR(robust_spread(g1, 1), 1.0, 0.03);
  EXPECT_NEAR(robust_spread(g3, 3), 1.0, 0.03);
}

TEST(RobustKernel, OutlierFractionWidensTheScale) {
  // 80 residuals of 0.2 sigma and 20 of 4 sigma: the spread (0.30) is under the floor 0.5,
  // so the plain scale is 3.8 x 0.5 = 1.9, where every 4-sigma residual weighs
  // (1.9^2 / (1.9^2 + 16))^2 = 0.03.
  std::vector<double> u(80, 0.2);
  u.insert(u.end(), 20, 4.0);
  std::vector<double> copy = u;
  EXPECT_NEAR(automatic_robust_scale(RobustKernel::GemanMcClure, copy, 1, 0.5), 1.9, 1e-12);
  // At most 10 % under half weight: residual 90 of 100 (sorted), 4.0, gets exactly half.
  copy = u;
  const double c = automatic_robust_scale(RobustKernel::GemanMcClure, copy, 1, 0.5, 0.1);
  EXPECT_NEAR(c, 4.0 / std::sqrt(std::sqrt(2.0) - 1.0), 1e-12);
  EXPECT_NEAR(robust_weight(RobustKernel::GemanMcClure, 16.0, c), 0.5, 1e-12);
  // 25 % allowed: the 20 % above are let go, the plain scale stands.
  copy = u;
  EXPECT_NEAR(automatic_robust_scale(RobustKernel::GemanMcClure, copy, 1, 0.5, 0.25), 1.9, 1e-12);
  // The half-weight points of the other kernels.
  for (RobustKernel k : {RobustKernel::Huber, RobustKernel::Cauchy}) {
    copy = u;
    const double ck = automatic_robust_scale(k, copy, 1, 0.5, 0.1);
    EXPECT_NEAR(ck, 4.0 / half_weight_residual(k), 1e-12);
    EXPECT_NEAR(robust_weight(k, 16.0, ck), 0.5, 1e-12);
  }
  // Too few residuals: the floor, whatever the tail (off, 0, is the first call above).
  std::vector<double> few = {10.0, 20.0};
  EXPECT_NEAR(automatic_robust_scale(RobustKernel::GemanMcClure, few, 1, 1.0, 0.1), 3.8, 1e-12);
}

Eigen::Vector3d random_vec(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

struct RandomPair {
  Features q, m;
  PairFactor f;
  Pose Xq = Pose::Identity(), Xm = Pose::Identity();
  explicit RandomPair(unsigned seed) {
    std::mt19937 rng(seed);
    for (int i = 0; i < 150; ++i) {  // more than one 96-row block
      q.planar_points.push_back(random_vec(rng, 10));
      m.planar_points.push_back(random_vec(rng, 10));
      m.planar_normals.push_back(random_vec(rng, 1).normalized());
      q.point_points.push_back(random_vec(rng, 10));
      m.point_points.push_back(random_vec(rng, 10));
      f.planar.push_back({i, i});
      f.point.push_back({i, 149 - i});
    }
    Vector6d d;
    d << 0.1, -0.2, 0.3, 0.5, -0.4, 0.2;
    Xq = retract(Pose::Identity(), d);
    Xm = retract(Pose::Identity(), -0.5 * d);
  }
};

TEST(RobustCost, GradientMatchesCentralDifferences) {
  const RandomPair p(3);
  const double wp = 0.5, wq = 0.05;  // residuals of metres: many beyond the kernel scale
  for (RobustKernel k : kKernels) {
    const RobustLoss loss{k, 1.5, 2.0};
    const PairLinearization lin = linearize_pair(p.f.planar, p.f.point, p.q, p.m, p.Xq, p.Xm, wp, wq, loss);
    EXPECT_NEAR(lin.cost, pair_cost(p.f.planar, p.f.point, p.q, p.m, p.Xq, p.Xm, wp, wq, loss), 1e-9 * lin.cost);
    EXPECT_LT(lin.cost, pair_cost(p.f.planar, p.f.point, p.q, p.m, p.Xq, p.Xm, wp, wq));  // outliers cost less
    const double h = 1e-6;
    for (int i = 0; i < 12; ++i) {
      Vector6d d = Vector6d::Zero();
      d[i % 6] = h;
      const bool query = i < 6;
      const auto cost_at = [&](const Vector6d& step) {
        return pair_cost(p.f.planar, p.f.point, p.q, p.m, query ? retract(p.Xq, step) : p.Xq,
                         query ? p.Xm : retract(p.Xm, step), wp, wq, loss);
      };
      const double numeric = (cost_at(d) - cost_at(-d)) / (2 * h);
      EXPECT_NEAR(lin.g[i], numeric, 1e-5 * (1 + std::abs(numeric))) << robust_kernel_name(k) << " " << i;
    }
    // IRLS Hessian: symmetric, positive semi-definite.
    EXPECT_LT((lin.H - lin.H.transpose()).norm(), 1e-12 * lin.H.norm());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix12d>(lin.H).eigenvalues().minCoeff(), -1e-9 * lin.H.norm());
  }
}

TEST(RobustCost, NoKernelIsBitIdenticalToPlainLeastSquares) {
  const RandomPair p(9);
  const RobustLoss none{RobustKernel::None, 0.3, 0.3};
  const PairLinearization a = linearize_pair(p.f.planar, p.f.point, p.q, p.m, p.Xq, p.Xm, 100.0, 1.0);
  const PairLinearization b = linearize_pair(p.f.planar, p.f.point, p.q, p.m, p.Xq, p.Xm, 100.0, 1.0, none);
  EXPECT_TRUE(a.H == b.H);
  EXPECT_TRUE(a.g == b.g);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(pair_cost(p.f.planar, p.f.point, p.q, p.m, p.Xq, p.Xm, 100.0, 1.0),
            pair_cost(p.f.planar, p.f.point, p.q, p.m, p.Xq, p.Xm, 100.0, 1.0, none));
}

// Two scans seeing 300 world planes; 25% of the matches are gross outliers (the query
// point lies 0.5-2 m off its plane, all on one side: a moving object's face, say).
struct OutlierPair {
  Pose truth;
  std::vector<Features> features{2};
  PairFactor f;
  explicit OutlierPair(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    Vector6d d;
    d << 0.02, -0.01, 0.1, 1.0, 0.2, 0.05;
    truth = retract(Pose::Identity(), d);
    const Pose inv = truth.inverse();
    f.query_scan = 1;
    f.map_scan = 0;
    for (int j = 0; j < 300; ++j) {
      const Eigen::Vector3d wp(15 * u(rng), 15 * u(rng), 3 * u(rng));
      const Eigen::Vector3d wn = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const double off = j % 4 == 0 ? 1.25 + 0.75 * u(rng) : 0.0;
      const Eigen::Vector3d on_plane = wp + 2.0 * Eigen::Vector3d(u(rng), u(rng), u(rng)).cross(wn);
      features[0].planar_points.push_back(wp);
      features[0].planar_normals.push_back(wn);
      features[1].planar_points.push_back(inv * (on_plane + off * wn));
      f.planar.push_back({j, j});
    }
  }
  double solve_error(const RobustLoss& loss) const {
    Window w;
    w.ids = {0, 1};
    w.poses = {Pose::Identity(), retract(truth, (Vector6d() << 0.01, 0.01, -0.02, 0.1, -0.1, 0.05).finished())};
    w.features = {&features[0], &features[1]};
    Terms terms;
    terms.weight = 100.0;  // sigma 0.1 m
    terms.robust = loss;
    terms.factors.push_back(&f);
    solve(w, terms, {0, 1}, 50);
    return local(truth, w.poses[1]).norm();
  }
};

TEST(RobustCost, SolveWithGrossOutliersConvergesOnlyWithAKernel) {
  const OutlierPair p(21);
  const double plain = p.solve_error(RobustLoss{});
  EXPECT_GT(plain, 0.05);  // least squares is dragged off by the outliers
  for (RobustKernel k : kKernels) {
    const double robust = p.solve_error(RobustLoss{k, robust_tuning_constant(k), robust_tuning_constant(k)});
    // Huber only bounds the outliers' influence; Cauchy and Geman-McClure shrink it to a few
    // percent (measured pose error: plain 0.083, Huber 0.009, Cauchy 0.006, Geman-McClure 0.004).
    EXPECT_LT(robust, k == RobustKernel::Huber ? 0.3 * plain : std::min(0.1 * plain, 0.01))
        << robust_kernel_name(k) << " vs " << plain;
  }
}

}  // namespace
}  // namespace form
