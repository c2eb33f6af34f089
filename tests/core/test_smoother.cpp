// The dense smoother: LM on a perturbed synthetic window, and the Schur-complement
// prior against the joint problem.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

#include "form/marginalization.hpp"
#include "form/smoother.hpp"

namespace form {
namespace {

// A window of scans observing common world points and planes, with exact matches.
struct Synthetic {
  std::vector<Pose> truth;
  std::vector<Features> features;
  std::vector<PairFactor> factors;
  LinearTerm first_prior;

  explicit Synthetic(int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < n; ++i) {
      Vector6d d;
      d << 0.05 * u(rng), 0.05 * u(rng), 0.3 * u(rng), 1.0 * i, 0.3 * u(rng), 0.1 * u(rng);
      truth.push_back(i == 0 ? Pose::Identity() : retract(Pose::Identity(), d));
    }
    const int m = 200;
    std::vector<Eigen::Vector3d> wp, wn, wq;
    for (int j = 0; j < m; ++j) {
      wp.push_back(Eigen::Vector3d(10 * u(rng), 10 * u(rng), 3 * u(rng)));
      wn.push_back(Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized());
      wq.push_back(Eigen::Vector3d(10 * u(rng), 10 * u(rng), 3 * u(rng)));
    }
    features.resize(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const Pose inv = truth[static_cast<size_t>(i)].inverse();
      for (int j = 0; j < m; ++j) {
        features[static_cast<size_t>(i)].planar_points.push_back(inv * wp[static_cast<size_t>(j)]);
        features[static_cast<size_t>(i)].planar_normals.push_back(inv.linear() * wn[static_cast<size_t>(j)]);
        features[static_cast<size_t>(i)].point_points.push_back(inv * wq[static_cast<size_t>(j)]);
      }
    }
    for (int q = 1; q < n; ++q) {
      for (int mm = 0; mm < q; ++mm) {
        PairFactor f;
        f.query_scan = q;
        f.map_scan = mm;
        for (int j = 0; j < m; ++j) {
          if ((j + q + mm) % 3 == 0) f.point.push_back({j, j});
          else f.planar.push_back({j, j});
        }
        factors.push_back(f);
      }
    }
    first_prior.scans = {0};
    first_prior.lin = {Pose::Identity()};
    first_prior.H = 1e6 * Eigen::MatrixXd::Identity(6, 6);
    first_prior.b = Eigen::VectorXd::Zero(6);
  }

  Window window(const std::vector<int>& ids, const std::vector<Pose>& poses) const {
    Window w;
    for (int id : ids) {
      w.ids.push_back(id);
      w.poses.push_back(poses[static_cast<size_t>(id)]);
      w.features.push_back(&features[static_cast<size_t>(id)]);
    }
    return w;
  }
};

std::vector<Pose> perturbed(const std::vector<Pose>& truth, unsigned seed, double rot, double trans) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  std::vector<Pose> out = truth;
  for (size_t i = 1; i < out.size(); ++i) {
    Vector6d d;
    d << rot * n(rng), rot * n(rng), rot * n(rng), trans * n(rng), trans * n(rng), trans * n(rng);
    out[i] = retract(out[i], d);
  }
  return out;
}

TEST(Smoother, LevenbergMarquardtConvergesOnPerturbedWindow) {
  const Synthetic s(5, 1);
  Window w = s.window({0, 1, 2, 3, 4}, perturbed(s.truth, 2, 0.05, 0.3));
  Terms terms;
  terms.weight = 100;
  for (const auto& f : s.factors) terms.factors.push_back(&f);
  terms.linear.push_back(&s.first_prior);
  const SolveReport r = solve(w, terms, std::vector<char>(5, 1), 50);
  EXPECT_LT(r.final_cost, 1e-8 * r.initial_cost);
  for (int i = 0; i < 5; ++i) {
    EXPECT_LT(local(s.truth[static_cast<size_t>(i)], w.poses[static_cast<size_t>(i)]).norm(), 1e-6) << i;
  }
}

// A marginal prior or the semi-linearized cache has no constant, so the total cost can be
// negative at the solution; convergence is judged against the factors' cost, and a step
// rejected at the minimum ends the solve instead of raising the damping to its limit.
TEST(Smoother, ConvergesWhenTheLinearTermsMakeTheCostNegative) {
  Synthetic s(4, 7);
  std::mt19937 rng(8);
  std::normal_distribution<double> noise(0, 0.01);
  for (size_t i = 1; i < s.features.size(); ++i) {
    for (auto& p : s.features[i].planar_points) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    for (auto& p : s.features[i].point_points) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  LinearTerm pull;  // cost 0.5 e^T H e + b^T e on pose 1: minimum -0.5 b^T H^-1 b = -300
  pull.scans = {1};
  pull.lin = {s.truth[1]};
  pull.H = 1e4 * Eigen::MatrixXd::Identity(6, 6);
  pull.b = Eigen::VectorXd::Constant(6, -1e3);
  Window w = s.window({0, 1, 2, 3}, perturbed(s.truth, 9, 0.02, 0.2));
  Terms terms;
  terms.weight = 100;
  terms.point_weight = 100;
  for (const auto& f : s.factors) terms.factors.push_back(&f);
  terms.linear.push_back(&s.first_prior);
  terms.linear.push_back(&pull);
  const SolveReport r = solve(w, terms, std::vector<char>(4, 1), 100);
  EXPECT_LT(r.final_cost, 0.0);
  EXPECT_LE(r.iterations, 8);
  EXPECT_LE(r.cost_evaluations, r.iterations + 2);
  // The pull moved pose 1 by about H^-1 b = 0.1 per component, against the matches.
  EXPECT_GT(local(s.truth[1], w.poses[1]).norm(), 0.01);
}

// The time budget's deadline ends the solve through stop_after: asked after every
// accepted iteration with the count done, never after the last allowed one.
TEST(Smoother, StopAfterEndsTheSolveEarly) {
  const Synthetic s(5, 1);
  const std::vector<Pose> start = perturbed(s.truth, 2, 0.05, 0.3);
  Terms terms;
  terms.weight = 100;
  for (const auto& f : s.factors) terms.factors.push_back(&f);
  terms.linear.push_back(&s.first_prior);
  const std::vector<char> all(5, 1);
  Window free_run = s.window({0, 1, 2, 3, 4}, start);
  const SolveReport full = solve(free_run, terms, all, 50);
  ASSERT_GE(full.iterations, 3);
  EXPECT_FALSE(full.stopped);

  std::vector<int> asked;
  Window w = s.window({0, 1, 2, 3, 4}, start);
  const SolveReport two = solve(w, terms, all, 50, nullptr, [&](int done) {
    asked.push_back(done);
    return done == 2;
  });
  EXPECT_TRUE(two.stopped);
  EXPECT_EQ(two.iterations, 2);
  EXPECT_EQ(asked, (std::vector<int>{1, 2}));
  EXPECT_GT(two.final_cost, full.final_cost);  // stopped short of the minimum
  EXPECT_LT(two.final_cost, two.initial_cost);

  // Never stopping is the plain solve; a cap of 2 iterations is not asked after the 2nd.
  asked.clear();
  Window same = s.window({0, 1, 2, 3, 4}, start);
  const SolveReport never = solve(same, terms, all, 50, nullptr, [&](int done) {
    asked.push_back(done);
    return false;
  });
  EXPECT_EQ(never.iterations, full.iterations);
  EXPECT_DOUBLE_EQ(never.final_cost, full.final_cost);
  asked.clear();
  Window capped = s.window({0, 1, 2, 3, 4}, start);
  solve(capped, terms, all, 2, nullptr, [&](int done) {
    asked.push_back(done);
    return false;
  });
  EXPECT_EQ(asked, (std::vector<int>{1}));
}

TEST(Smoother, StartFromASumOfPartsIsTheSameSolve) {
  // The estimator starts the full solve from the old terms' system plus the new terms'
  // (window_solve.cpp): linearization is additive over terms, so that start must give the
  // solve from scratch up to rounding.
  const Synthetic s(5, 1);
  const std::vector<Pose> start = perturbed(s.truth, 2, 0.05, 0.3);
  Terms terms, old_part, new_part;
  terms.weight = old_part.weight = new_part.weight = 100;
  for (size_t i = 0; i < s.factors.size(); ++i) {
    terms.factors.push_back(&s.factors[i]);
    (i % 2 == 0 ? old_part : new_part).factors.push_back(&s.factors[i]);
  }
  terms.linear.push_back(&s.first_prior);
  old_part.linear.push_back(&s.first_prior);
  const std::vector<char> all(5, 1);
  Window scratch = s.window({0, 1, 2, 3, 4}, start);
  const SolveReport plain = solve(scratch, terms, all, 50);

  Window w = s.window({0, 1, 2, 3, 4}, start);
  DenseSystem sum = linearize(w, old_part);
  sum += linearize(w, new_part);
  const SolveReport reused = solve(w, terms, all, 50, nullptr, {}, &sum);
  EXPECT_EQ(reused.iterations, plain.iterations);
  EXPECT_NEAR(reused.initial_cost, plain.initial_cost, 1e-9 * std::abs(plain.initial_cost));
  for (int i = 0; i < 5; ++i) EXPECT_LT(local(w.poses[static_cast<size_t>(i)], scratch.poses[static_cast<size_t>(i)]).norm(), 1e-9);
  // And the start is what the first step is taken from: half its gradient, a shorter first step.
  Window half = s.window({0, 1, 2, 3, 4}, start);
  DenseSystem wrong = linearize(half, terms);
  wrong.g *= 0.5;
  solve(half, terms, all, 1, nullptr, {}, &wrong);
  Window one = s.window({0, 1, 2, 3, 4}, start);
  solve(one, terms, all, 1);
  EXPECT_LT(local(start[2], half.poses[2]).norm(), 0.75 * local(start[2], one.poses[2]).norm());
}

TEST(Smoother, FixedPosesStayFixed) {
  const Synthetic s(3, 4);
  const std::vector<Pose> start = perturbed(s.truth, 5, 0.02, 0.2);
  Window w = s.window({0, 1, 2}, start);
  w.poses[1] = s.truth[1];
  Terms terms;
  terms.weight = 100;
  for (const auto& f : s.factors) terms.factors.push_back(&f);
  solve(w, terms, {0, 0, 1}, 50);
  EXPECT_LT(local(s.truth[1], w.poses[1]).norm(), 1e-12);
  EXPECT_LT(local(s.truth[2], w.poses[2]).norm(), 1e-6);
}

TEST(Marginalization, SchurPriorGivesTheJointSolution) {
  const Synthetic s(5, 3);
  const std::vector<Pose> start = perturbed(s.truth, 6, 0.01, 0.1);
  // Joint Gauss-Newton step over all five poses.
  const Window joint = s.window({0, 1, 2, 3, 4}, start);
  Terms all;
  all.weight = 100;
  for (const auto& f : s.factors) all.factors.push_back(&f);
  all.linear.push_back(&s.first_prior);
  const DenseSystem sys = linearize(joint, all);
  const Eigen::VectorXd step = sys.H.ldlt().solve(-sys.g);

  // Marginalize scans 0 and 2, then solve the reduced problem.
  const std::vector<int> leave = {0, 2};
  Terms touching;
  touching.weight = 100;
  Terms rest;
  rest.weight = 100;
  for (const auto& f : s.factors) {
    const bool t = f.query_scan == 0 || f.map_scan == 0 || f.query_scan == 2 || f.map_scan == 2;
    (t ? touching : rest).factors.push_back(&f);
  }
  touching.linear.push_back(&s.first_prior);
  const LinearTerm prior = marginalize(joint, touching, leave);
  ASSERT_EQ(prior.scans, (std::vector<int>{1, 3, 4}));
  rest.linear.push_back(&prior);
  const Window reduced = s.window({1, 3, 4}, start);
  const DenseSystem red = linearize(reduced, rest);
  const Eigen::VectorXd rstep = red.H.ldlt().solve(-red.g);
  const int kept[3] = {1, 3, 4};
  for (int i = 0; i < 3; ++i) {
    const Eigen::VectorXd a = step.segment<6>(6 * kept[i]);
    const Eigen::VectorXd b = rstep.segment<6>(6 * i);
    EXPECT_LT((a - b).norm(), 1e-7 * (1 + a.norm())) << "scan " << kept[i];
  }

  // Marginalized at the optimum (as after a full solve), LM on the reduced problem from
  // perturbed poses returns to the truth of the kept poses.
  const LinearTerm at_truth = marginalize(s.window({0, 1, 2, 3, 4}, s.truth), touching, leave);
  Terms rest2 = rest;
  rest2.linear = {&at_truth};
  Window rw = s.window({1, 3, 4}, perturbed(s.truth, 8, 0.02, 0.2));
  solve(rw, rest2, {1, 1, 1}, 50);
  for (int i = 0; i < 3; ++i) EXPECT_LT(local(s.truth[static_cast<size_t>(kept[i])], rw.poses[static_cast<size_t>(i)]).norm(), 1e-6);
}

TEST(Marginalization, UnconstrainedScanLeavesNothing) {
  const Synthetic s(2, 9);
  const Window w = s.window({0, 1}, s.truth);
  Terms none;
  const LinearTerm p = marginalize(w, none, {1});
  EXPECT_TRUE(p.empty());
}

}  // namespace
}  // namespace form
