// Joint deskew (Config::joint_deskew): a sweep linked to the next window pose is deskewed
// along the curve through the poses, inside the solver. Checked: the Lagrange curve
// (hand-computed values), the linearization's gradient against finite differences of the
// cost (the interpolated Jacobians), and a solve that recovers a moving sweep's start and
// end poses from its distortion alone, and a free midpoint that follows a sweep that bends.
#include <gtest/gtest.h>

#include <random>

#include "form/smoother.hpp"
#include "form/sweep_factor.hpp"

namespace form {
namespace {

constexpr double kSweep = 0.1;  // [s]

Vector6d twist(double a, double b, double c, double d, double e, double f) {
  return (Vector6d() << a, b, c, d, e, f).finished();
}

TEST(SweepCurve, TwoNodesAreConstantVelocity) {
  SweepCurve c;
  c.nodes = 2;
  c.t = {0.0, kSweep, 0.0, 0.0};
  c.xi[1] = twist(0.01, -0.02, 0.05, 1.0, 0.2, -0.1);
  // 0.03 s of a 0.1 s chord: 30 % of it, the own pose's weight 0.7.
  EXPECT_TRUE(curve_at(c, 0.03).isApprox(0.3 * c.xi[1], 1e-12));
  EXPECT_NEAR(curve_weight(c, 0, 0.03), 0.7, 1e-12);
  EXPECT_NEAR(curve_weight(c, 1, 0.03), 0.3, 1e-12);
}

TEST(SweepCurve, FourNodesFollowACubicExactly) {
  // xi(t) = a t + b t^2 + c t^3 sampled at -0.1, 0 (zero), 0.1 and 0.2 s.
  const Vector6d a = twist(0.2, 0.1, -0.3, 5.0, 1.0, 0.5), b = twist(3.0, -2.0, 1.0, 10.0, 0.0, -4.0),
                 c3 = twist(-20.0, 5.0, 8.0, 30.0, -10.0, 0.0);
  const auto xi = [&](double t) -> Vector6d { return a * t + b * t * t + c3 * t * t * t; };
  SweepCurve c;
  c.nodes = 4;
  c.t = {0.0, 0.1, -0.1, 0.2};
  for (int j = 1; j < 4; ++j) c.xi[static_cast<size_t>(j)] = xi(c.t[static_cast<size_t>(j)]);
  for (double t : {0.0, 0.013, 0.05, 0.0999}) {
    EXPECT_LT((curve_at(c, t) - xi(t)).norm(), 1e-12) << t;
    double sum = 0.0;
    for (int j = 0; j < 4; ++j) sum += curve_weight(c, j, t);
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
  // Hand-computed at t = 0.05 (half way): the own and next weights are 9/16, the outer -1/16.
  EXPECT_NEAR(curve_weight(c, 0, 0.05), 0.5625, 1e-12);
  EXPECT_NEAR(curve_weight(c, 1, 0.05), 0.5625, 1e-12);
  EXPECT_NEAR(curve_weight(c, 2, 0.05), -0.0625, 1e-12);
}

// Config::sweep_curve_nodes 5 and 6: the nodes two before and three after the sweep make
// it quartic and quintic; SweepMotion's monomials agree with the Lagrange form.
TEST(SweepCurve, FiveAndSixNodesFollowTheirPolynomialExactly) {
  const std::array<Vector6d, 5> k = {twist(0.2, 0.1, -0.3, 5.0, 1.0, 0.5), twist(3.0, -2.0, 1.0, 10.0, 0.0, -4.0),
                                     twist(-20.0, 5.0, 8.0, 30.0, -10.0, 0.0), twist(90.0, -40.0, 0.0, 10.0, 60.0, -5.0),
                                     twist(-300.0, 100.0, 50.0, 0.0, -200.0, 80.0)};
  for (const int nodes : {5, 6}) {
    const auto xi = [&](double t) -> Vector6d {
      Vector6d x = Vector6d::Zero();
      double tk = t;
      for (int j = 0; j + 1 < nodes; ++j, tk *= t) x += k[static_cast<size_t>(j)] * tk;
      return x;
    };
    SweepCurve c;
    c.nodes = nodes;
    c.t = {0.0, 0.1, -0.1, 0.2, -0.2, 0.3};
    for (int j = 1; j < nodes; ++j) c.xi[static_cast<size_t>(j)] = xi(c.t[static_cast<size_t>(j)]);
    const SweepMotion m(c);
    EXPECT_EQ(m.nodes(), nodes);
    for (double t : {0.0, 0.013, 0.05, 0.0999}) {
      EXPECT_LT((curve_at(c, t) - xi(t)).norm(), 1e-10) << nodes << " " << t;
      EXPECT_LT((m.xi(t) - xi(t)).norm(), 1e-10) << nodes << " " << t;
      EXPECT_LT((m.offset(t) - xi(t).tail<3>()).norm(), 1e-10) << nodes << " " << t;
      double sum = 0.0;
      for (int j = 0; j < nodes; ++j) {
        EXPECT_NEAR(m.weight(j, t), curve_weight(c, j, t), 1e-12);
        sum += curve_weight(c, j, t);
      }
      EXPECT_NEAR(sum, 1.0, 1e-12);
    }
  }
}

// A cubic through the previous, own, next and after-next sweep starts.
SweepCurve cubic_curve() {
  SweepCurve c;
  c.nodes = 4;
  c.t = {0.0, 0.1, -0.1, 0.2};
  c.xi[1] = twist(0.02, -0.01, 0.08, 1.4, 0.1, 0.05);
  c.xi[2] = twist(-0.015, 0.012, -0.07, -1.2, -0.12, 0.02);
  c.xi[3] = twist(0.05, -0.03, 0.15, 2.9, 0.15, 0.0);
  return c;
}

TEST(SweepMotion, EvaluatesTheCurveAndItsWeights) {
  const SweepCurve c = cubic_curve();
  const SweepMotion m(c);
  for (double t : {0.0, 0.02, 0.05, 0.09}) {
    EXPECT_LT((m.xi(t) - curve_at(c, t)).norm(), 1e-12) << t;
    EXPECT_NEAR(m.own_weight(t), curve_weight(c, 0, t), 1e-12);
    EXPECT_NEAR(m.next_weight(t), curve_weight(c, 1, t), 1e-12);
    // The series rotation equals Rodrigues' formula.
    const Pose exact = retract(Pose::Identity(), curve_at(c, t));
    EXPECT_LT((m.at(t).matrix() - exact.matrix()).norm(), 1e-12) << t;
  }
}

// The midpoint (Config::sweep_midpoint_scale): the curve is the poses' polynomial plus
// b(tau) times the offset, b zero at the poses' nodes and one half way; the poses' weights
// are the same as without it.
TEST(SweepMotion, AMidpointAddsItsOffsetTimesItsWeight) {
  const SweepCurve c = cubic_curve();
  const Vector6d offset = twist(0.004, -0.003, 0.002, 0.03, -0.02, 0.01);
  SweepCurve with = c;
  with.nodes = 5;
  with.midpoint = true;
  with.t[4] = 0.05;
  with.xi[4] = curve_at(c, 0.05) + offset;
  const SweepMotion a(c), m(with);
  // b(tau) = tau (tau - 0.1) (tau + 0.1) (tau - 0.2) / (0.05 * -0.05 * 0.15 * -0.15).
  const auto b = [](double t) { return t * (t - 0.1) * (t + 0.1) * (t - 0.2) / (0.05 * -0.05 * 0.15 * -0.15); };
  for (double t : {-0.1, 0.0, 0.02, 0.05, 0.08, 0.1, 0.2}) {
    EXPECT_NEAR(m.weight(4, t), b(t), 1e-12) << t;
    EXPECT_NEAR(curve_weight(with, 4, t), b(t), 1e-12) << t;
    EXPECT_LT((m.xi(t) - (a.xi(t) + b(t) * offset)).norm(), 1e-12) << t;
    EXPECT_LT((curve_at(with, t) - m.xi(t)).norm(), 1e-12) << t;
    for (int j = 0; j < 4; ++j) {
      EXPECT_NEAR(m.weight(j, t), a.weight(j, t), 1e-12) << j << " " << t;
      EXPECT_NEAR(curve_weight(with, j, t), curve_weight(c, j, t), 1e-12) << j << " " << t;
    }
  }
  EXPECT_NEAR(b(0.05), 1.0, 1e-12);
  EXPECT_FALSE(same_curve(c, with));
}

// Three walls and a floor; a sweep of them measured from `start` while moving at body
// velocity `v` (point i at time tau_i), matched one to one against the same points taken
// from the identity (the map scan).
struct Scene {
  Features map, raw;
  FeatureTimes times;
  PairFactor factor;
};
// The same along any motion from the start (`at_tau`: the sensor's offset at tau).
template <typename Motion>
Scene make_scene_along(const Pose& start, const Motion& at_tau, bool with_points);
Scene make_scene(const Pose& start, const Vector6d& v, bool with_points) {
  return make_scene_along(start, [&](double tau) { return motion_at(v, tau); }, with_points);
}
template <typename Motion>
Scene make_scene_along(const Pose& start, const Motion& at_tau, bool with_points) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-6.0, 6.0), t(0.0, kSweep);
  Scene s;
  s.factor.query_scan = 1;
  s.factor.map_scan = 0;
  for (int i = 0; i < 2400; ++i) {
    Eigen::Vector3d P, n;
    switch (i % 4) {
      case 0: P = {u(rng), u(rng), -1.5}; n = {0, 0, 1}; break;
      case 1: P = {9.0, u(rng), 0.5 * u(rng)}; n = {-1, 0, 0}; break;
      case 2: P = {u(rng), 8.0, 0.5 * u(rng)}; n = {0, -1, 0}; break;
      default: P = {u(rng), -7.0, 0.5 * u(rng)}; n = {0, 1, 0}; break;
    }
    const double tau = t(rng);
    const Pose at = start * at_tau(tau);
    s.map.planar_points.push_back(P);
    s.map.planar_normals.push_back(n);
    s.map.planar_index.push_back(i);
    s.raw.planar_points.push_back(at.inverse() * P);
    s.raw.planar_normals.push_back(at.linear().transpose() * n);
    s.raw.planar_index.push_back(i);
    s.times.planar.push_back(static_cast<float>(tau));
    s.factor.planar.push_back({i, i});
    if (with_points && i % 8 == 0) {
      const int k = static_cast<int>(s.raw.point_points.size());
      s.map.point_points.push_back(P);
      s.raw.point_points.push_back(at.inverse() * P);
      s.raw.point_index.push_back(i);
      s.times.point.push_back(static_cast<float>(tau));
      s.factor.point.push_back({k, k});
    }
  }
  return s;
}

// Slots: 0 the map scan (identity), 1 the sweep, linked to 2 (the next sweep's start).
Window linked_window(const Scene& s, const std::vector<Pose>& poses, Features& unused) {
  Window w;
  w.ids = {0, 1, 2};
  w.poses = poses;
  w.features = {&s.map, &unused, &unused};  // slot 1 is deskewed from raw by the solver
  w.links.resize(3);
  w.links[1].add_node(2, kSweep);
  w.links[1].raw = &s.raw;
  w.links[1].times = &s.times;
  return w;
}

// The scene's factor at the test weights, and the central differences of the window's
// cost over every slot's pose (6 per slot).
Terms gradient_terms(const Scene& s) {
  Terms terms;
  terms.factors = {&s.factor};
  terms.weight = 100.0;
  terms.point_weight = 10.0;
  return terms;
}
Eigen::VectorXd numeric_gradient(const Window& w, const Terms& terms) {
  Eigen::VectorXd numeric(6 * w.size());
  const double h = 1e-6;
  for (int k = 0; k < numeric.size(); ++k) {
    std::vector<Pose> plus = w.poses, minus = w.poses;
    const Vector6d e = Vector6d::Unit(k % 6) * h;
    plus[static_cast<size_t>(k / 6)] = retract(plus[static_cast<size_t>(k / 6)], e);
    minus[static_cast<size_t>(k / 6)] = retract(minus[static_cast<size_t>(k / 6)], -e);
    numeric[k] = (total_cost(w, plus, terms) - total_cost(w, minus, terms)) / (2 * h);
  }
  return numeric;
}

TEST(JointDeskew, GradientMatchesFiniteDifferences) {
  const Vector6d v = twist(0.1, -0.2, 0.5, 4.0, 0.5, 0.2);
  const Pose start = retract(Pose::Identity(), twist(0.01, 0.02, 0.05, 0.3, -0.2, 0.1));
  const Scene s = make_scene(start, v, true);
  // Off the solution: the sweep start and end both disturbed.
  const Pose X1 = retract(start, twist(0.003, -0.002, 0.004, 0.02, 0.03, -0.01));
  const Pose X2 = retract(start * motion_at(v, kSweep), twist(-0.002, 0.004, 0.003, -0.03, 0.01, 0.02));
  Features unused;
  const Window w = linked_window(s, {Pose::Identity(), X1, X2}, unused);
  const Terms terms = gradient_terms(s);
  const DenseSystem sys = linearize(w, terms);
  EXPECT_NEAR(sys.cost, total_cost(w, w.poses, terms), 1e-9 * sys.cost);
  const Eigen::VectorXd numeric = numeric_gradient(w, terms);
  // The interpolated Jacobians leave out terms of the order of the rotation between the
  // two poses (0.05 rad here): a few percent of the gradient.
  for (int slot = 0; slot < 3; ++slot) {
    const Vector6d a = sys.g.segment<6>(6 * slot), n = numeric.segment<6>(6 * slot);
    EXPECT_LT((a - n).norm(), 0.05 * n.norm()) << "slot " << slot << "\n" << a.transpose() << "\n" << n.transpose();
  }
  // The end pose is only seen through the sweep's distortion, and it is seen.
  EXPECT_GT(numeric.segment<6>(12).norm(), 0.1 * numeric.segment<6>(6).norm());
}

// A cubic curve: the sweep (slot 2) linked to the previous (1), next (3) and after-next (4)
// poses; slot 0 is the map scan. The outer nodes move the keypoints too, and the gradient
// holds them: it once left them out, which overstated a mid-sweep keypoint's pull on the
// own and next poses by 1/8 and gave the outer poses none of it.
TEST(JointDeskew, GradientOfACubicCurveCoversEveryNode) {
  const Vector6d v = twist(0.3, -0.2, 0.5, 4.0, 0.5, 0.2);
  const Pose start = retract(Pose::Identity(), twist(0.01, 0.02, 0.05, 0.3, -0.2, 0.1));
  Scene s = make_scene(start, v, true);
  s.factor.query_scan = 2;
  const std::array<Vector6d, 4> off = {twist(0.002, 0.001, -0.003, 0.01, -0.02, 0.01),
                                       twist(0.003, -0.002, 0.004, 0.02, 0.03, -0.01),
                                       twist(-0.002, 0.004, 0.003, -0.03, 0.01, 0.02),
                                       twist(0.004, 0.002, -0.001, 0.02, 0.02, -0.03)};
  Window w;
  w.ids = {0, 1, 2, 3, 4};
  w.poses = {Pose::Identity()};
  for (int j = -1; j <= 2; ++j)
    w.poses.push_back(retract(start * motion_at(v, j * kSweep), off[static_cast<size_t>(j + 1)]));
  Features unused;
  w.features = {&s.map, &unused, &unused, &unused, &unused};
  w.links.resize(5);
  SweepLink& l = w.links[2];
  l.add_node(3, kSweep);
  l.add_node(1, -kSweep);
  l.add_node(4, 2 * kSweep);
  l.raw = &s.raw;
  l.times = &s.times;
  EXPECT_EQ(curve_slots(w, 2), (CurveSlots{2, 3, 1, 4, -1, -1, -1}));
  EXPECT_EQ(curve_slots(w, 0), (CurveSlots{0, -1, -1, -1, -1, -1, -1}));
  const Terms terms = gradient_terms(s);
  const DenseSystem sys = linearize(w, terms);
  EXPECT_NEAR(sys.cost, total_cost(w, w.poses, terms), 1e-9 * sys.cost);
  const Eigen::VectorXd numeric = numeric_gradient(w, terms);
  // First order in the rotation between the sweep and each node (as above): the after-next
  // pose is two sweeps away (0.12 rad), so its block is allowed twice the error.
  for (int slot = 0; slot < 5; ++slot) {
    const Vector6d a = sys.g.segment<6>(6 * slot), n = numeric.segment<6>(6 * slot);
    const double tolerance = slot == 4 ? 0.1 : 0.05;
    EXPECT_LT((a - n).norm(), tolerance * n.norm()) << "slot " << slot << "\n" << a.transpose() << "\n" << n.transpose();
  }
  // The outer poses are seen through the curve, and their Hessian blocks are filled.
  EXPECT_GT(numeric.segment<6>(6).norm(), 0.02 * numeric.segment<6>(12).norm());
  EXPECT_GT(numeric.segment<6>(24).norm(), 0.02 * numeric.segment<6>(12).norm());
  EXPECT_GT((sys.H.block<6, 6>(6, 6).norm()), 0.0);
  EXPECT_GT((sys.H.block<6, 6>(24, 24).norm()), 0.0);
}

TEST(JointDeskew, SolveRecoversTheSweepsStartAndEnd) {
  const Vector6d v = twist(0.05, -0.1, 0.8, 6.0, 0.5, 0.2);  // a turning car
  const Pose start = retract(Pose::Identity(), twist(0.01, 0.02, 0.1, 0.4, -0.2, 0.1));
  const Scene s = make_scene(start, v, false);
  Features unused;
  // From the start pose predicted at rest and the end where the start is: no motion known.
  Window w = linked_window(s, {Pose::Identity(), Pose::Identity(), Pose::Identity()}, unused);
  Terms terms;
  terms.factors = {&s.factor};
  terms.weight = 100.0;
  solve(w, terms, {0, 1, 1}, 30);
  const Pose end = start * motion_at(v, kSweep);
  EXPECT_LT(local(w.poses[1], start).norm(), 1e-4) << local(w.poses[1], start).transpose();
  EXPECT_LT(local(w.poses[2], end).norm(), 1e-3) << local(w.poses[2], end).transpose();
}

// A sweep whose motion bends within it, b(tau) times `bend` off the chord from its start to
// the next (b = 4 tau (T - tau) / T^2, the midpoint's weight with two poses): a constant
// velocity curve cannot follow it, the curve with a free midpoint can, and the midpoint's
// gradient is the cost's.
TEST(JointDeskew, AFreeMidpointFollowsASweepThatBends) {
  const Vector6d v = twist(0.2, -0.1, 0.6, 5.0, 0.5, 0.2);
  const Vector6d bend = twist(0.004, -0.006, 0.003, 0.01, -0.015, 0.02);
  const auto b = [](double tau) { return 4.0 * tau * (kSweep - tau) / (kSweep * kSweep); };
  const Pose start = retract(Pose::Identity(), twist(0.01, 0.02, 0.1, 0.4, -0.2, 0.1));
  const auto along = [&](double tau) { return retract(Pose::Identity(), tau * v + b(tau) * bend); };
  const Scene s = make_scene_along(start, along, true);
  const Pose end = start * along(kSweep);
  Features unused;
  const auto solved = [&](bool midpoint, Window& w) {
    w = linked_window(s, {Pose::Identity(), Pose::Identity(), Pose::Identity()}, unused);
    w.links[1].midpoint = midpoint;
    if (midpoint) {
      w.links[1].midpoint_block = 3;
      w.links[1].midpoint_information = Vector6d::Constant(1e-6);  // next to no prior
    }
    Terms terms;
    terms.factors = {&s.factor};
    terms.weight = 100.0;
    terms.point_weight = 10.0;
    solve(w, terms, {0, 1, 1}, 40);
    return local(w.poses[1], start).norm() + local(w.poses[2], end).norm();
  };
  Window with, without;
  const double error_with = solved(true, with), error_without = solved(false, without);
  EXPECT_LT(error_with, 1e-3) << with.links[1].midpoint_offset.transpose();
  EXPECT_GT(error_without, 5.0 * error_with);
  EXPECT_LT((with.links[1].midpoint_offset - bend).norm(), 0.05 * bend.norm())
      << with.links[1].midpoint_offset.transpose();
  EXPECT_EQ(with.blocks(), 4);
  EXPECT_EQ(curve_slots(with, 1), (CurveSlots{1, 2, 3, -1, -1, -1, -1}));

  // Off the solution, the midpoint block's gradient against central differences of the cost.
  with.links[1].midpoint_offset = 0.5 * bend;
  with.poses[2] = retract(with.poses[2], twist(0.002, -0.001, 0.003, 0.01, 0.02, -0.01));
  const Terms terms = gradient_terms(s);
  const DenseSystem sys = linearize(with, terms);
  ASSERT_EQ(sys.g.size(), 24);
  EXPECT_NEAR(sys.cost, total_cost(with, with.poses, terms), 1e-9 * sys.cost);
  Vector6d numeric;
  const double h = 1e-7;
  for (int k = 0; k < 6; ++k) {
    Window plus = with, minus = with;
    plus.links[1].midpoint_offset[k] += h;
    minus.links[1].midpoint_offset[k] -= h;
    numeric[k] = (total_cost(plus, plus.poses, terms) - total_cost(minus, minus.poses, terms)) / (2 * h);
  }
  EXPECT_LT((sys.g.tail<6>() - numeric).norm(), 0.05 * numeric.norm()) << sys.g.tail<6>().transpose() << "\n"
                                                                       << numeric.transpose();
  // Held (no block), it still bends the curve but is not solved.
  with.links[1].midpoint_block = -1;
  EXPECT_EQ(linearize(with, terms).g.size(), 18);
  EXPECT_EQ(curve_slots(with, 1), (CurveSlots{1, 2, kHeldNode, -1, -1, -1, -1}));
}

}  // namespace
}  // namespace form
