#include "form/sweep_factor.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace form {

namespace {

using Weights = std::array<double, kMaxCurveNodes>;
constexpr Weights kUnlinked = {1.0};

// A keypoint of one side as the residual sees it: (point, normal) and, when linked, the
// weights of the curve's nodes and the sensor's offset from the sweep start at the
// keypoint's time (the lever arm its rotation turns about).
struct SidePoint {
  Eigen::Vector3d p, n;
  Weights w = kUnlinked;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

Weights node_weights(const SweepSide& side, double tau) {
  Weights w{};
  for (int j = 0; j < side.nodes(); ++j) w[static_cast<size_t>(j)] = side.motion.weight(j, tau);
  return w;
}

// A linked side's weights and offset at the keypoint's time.
SidePoint with_motion(const SweepSide& side, double tau, SidePoint s) {
  s.w = node_weights(side, tau);
  s.offset = side.motion.offset(tau);
  return s;
}

SidePoint planar_point(const SweepSide& side, const Features& f, int i) {
  const size_t k = static_cast<size_t>(i);
  const SidePoint s{f.planar_points[k], f.planar_normals[k]};
  return side.linked() ? with_motion(side, side.times->planar[k], s) : s;
}

SidePoint point_point(const SweepSide& side, const Features& f, int i) {
  const size_t k = static_cast<size_t>(i);
  const SidePoint s{f.point_points[k], Eigen::Vector3d::Zero()};
  return side.linked() ? with_motion(side, side.times->point[k], s) : s;
}

// Time bins per linked sweep for the Hessian (see below).
constexpr int kBins = 8;
int time_bin(const SweepSide& side, double tau) {
  if (!side.linked()) return 0;
  const int b = static_cast<int>(tau / side.motion.span() * kBins);
  return std::clamp(b, 0, kBins - 1);
}
// The nodes' weights at a bin's centre.
Weights bin_weights(const SweepSide& side, int bin) {
  if (!side.linked()) return kUnlinked;
  return node_weights(side, (bin + 0.5) * side.motion.span() / kBins);
}

}  // namespace

void linearize_sweep_pair(std::span<const Match> planar, std::span<const Match> point, const Features& query,
                          const Features& map, const Pose& Xq, const Pose& Xm, double planar_weight,
                          double point_weight, const RobustLoss& loss, const SweepSide& qside,
                          const SweepSide& mside, SweepPairLinearization& out) {
  const int qn = qside.nodes(), mn = mside.nodes();
  out.query_nodes = qn;
  out.H.setZero(6 * (qn + mn), 6 * (qn + mn));
  out.g.setZero(6 * (qn + mn));
  out.cost = 0.0;
  const bool robust = loss.active();
  // The gradient is exact to first order, match by match, over every node of both curves
  // (leaving out the outer nodes of a cubic, as before 2026-12-13, overstated a mid-sweep
  // keypoint's pull on the own and next poses by 1/8). The Hessian only steers the steps,
  // so it is accumulated per pair of time bins (of the query's and the map's keypoint) on
  // the 12 columns [J_q, J_m], as factors.cpp does, and spread over the nodes with the
  // weights at the bins' centres, a 12-column product per match instead of 48 (one bin
  // took 10 LM iterations where four take 3.4, measured on a campus walk). Eight bins: the
  // midpoint's weight (zero at both ends of the sweep) needs them, four took 10 iterations
  // with it where eight take 3-4 (docs/measurements.md, deskew).
  constexpr int kRows = 96;
  Eigen::Matrix<double, kRows, 12> J;
  Matrix12d H12 = Matrix12d::Zero();
  int rows = 0;
  auto fold = [&] {
    if (rows == 0) return;
    H12.selfadjointView<Eigen::Upper>().rankUpdate(J.topRows(rows).transpose());
    rows = 0;
  };
  auto spread = [&](int pair) {
    fold();
    H12.triangularView<Eigen::StrictlyLower>() = H12.transpose();
    const Weights a = bin_weights(qside, pair / kBins), b = bin_weights(mside, pair % kBins);
    // Block i: the query's node i, then the map's nodes; its side's 6 columns of H12.
    const auto c = [&](int i) { return i < qn ? a[static_cast<size_t>(i)] : b[static_cast<size_t>(i - qn)]; };
    const auto side = [&](int i) { return i < qn ? 0 : 6; };
    // The upper blocks only (H12 is symmetric); mirrored once at the end.
    for (int i = 0; i < qn + mn; ++i) {
      for (int j = i; j < qn + mn; ++j) {
        out.H.block<6, 6>(6 * i, 6 * j) += (c(i) * c(j)) * H12.block<6, 6>(side(i), side(j));
      }
    }
    H12.setZero();
  };
  // sqrt of weight x IRLS weight of a residual with squared whitened norm s; adds its cost.
  auto row_scale = [&](double w, double s, double scale) {
    if (!robust) {
      out.cost += 0.5 * s;
      return std::sqrt(w);
    }
    out.cost += 0.5 * robust_rho(loss.kernel, s, scale);
    return std::sqrt(w * robust_weight(loss.kernel, s, scale));
  };
  // Matches visited in order of their bin pair (a counting sort per slice of matches).
  // That order is not the keypoints' order either, so `fetch` requests the keypoints of
  // the match kAhead places ahead (their loads were 80 % of planar_point's time, perf).
  constexpr int kSlice = 1024, kPairs = kBins * kBins, kAhead = static_cast<int>(kPrefetchAhead);
  std::array<int, kSlice> order;
  std::array<unsigned char, kSlice> pair_of;
  auto by_pair = [&](auto matches, auto time_q, auto time_m, auto fetch, auto visit) {
    for (size_t begin = 0; begin < matches.size(); begin += kSlice) {
      const int n = static_cast<int>(std::min<size_t>(kSlice, matches.size() - begin));
      std::array<int, kPairs + 1> start{};
      for (int i = 0; i < n; ++i) {
        const Match& m = matches[begin + static_cast<size_t>(i)];
        const int p = time_bin(qside, time_q(m)) * kBins + time_bin(mside, time_m(m));
        pair_of[static_cast<size_t>(i)] = static_cast<unsigned char>(p);
        ++start[static_cast<size_t>(p) + 1];
      }
      for (int p = 0; p < kPairs; ++p) start[static_cast<size_t>(p) + 1] += start[static_cast<size_t>(p)];
      std::array<int, kPairs + 1> fill = start;
      for (int i = 0; i < n; ++i) order[static_cast<size_t>(fill[pair_of[static_cast<size_t>(i)]]++)] = i;
      const auto at = [&](int k) -> const Match& { return matches[begin + static_cast<size_t>(order[static_cast<size_t>(k)])]; };
      for (int k = 0; k < std::min(kAhead, n); ++k) fetch(at(k));
      for (int p = 0; p < kPairs; ++p) {
        if (start[static_cast<size_t>(p)] == start[static_cast<size_t>(p) + 1]) continue;
        for (int k = start[static_cast<size_t>(p)]; k < start[static_cast<size_t>(p) + 1]; ++k) {
          if (k + kAhead < n) fetch(at(k + kAhead));
          visit(at(k));
        }
        spread(p);
      }
    }
  };
  auto planar_time = [](const SweepSide& side, int i) {
    return side.linked() ? static_cast<double>(side.times->planar[static_cast<size_t>(i)]) : 0.0;
  };
  auto point_time = [](const SweepSide& side, int i) {
    return side.linked() ? static_cast<double>(side.times->point[static_cast<size_t>(i)]) : 0.0;
  };
  const auto fetch_planar = [&](const Match& m) { prefetch_planar(m, query, map); };
  const auto fetch_point = [&](const Match& m) { prefetch_point(m, query, map); };
  Row6 Jq, Jm;
  by_pair(
      planar, [&](const Match& m) { return planar_time(qside, m.query); },
      [&](const Match& m) { return planar_time(mside, m.map); }, fetch_planar,
      [&](const Match& m) {
        const SidePoint a = planar_point(qside, query, m.query), b = planar_point(mside, map, m.map);
        const double res = planar_residual(Xq, Xm, a.p, b.p, b.n, &Jq, &Jm);
        // A linked keypoint turns about the sensor's position at its own time, not the sweep start.
        Jq.head<3>() -= a.offset.cross(Jq.tail<3>()).transpose();
        Jm.head<3>() -= b.n.cross(b.offset).transpose();
        const double sw = row_scale(planar_weight, planar_weight * res * res, loss.planar_scale);
        const double gr = sw * sw * res;
        const Vector6d gq = gr * Jq.transpose(), gm = gr * Jm.transpose();
        for (int j = 0; j < qn; ++j) out.g.segment<6>(6 * j) += a.w[static_cast<size_t>(j)] * gq;
        for (int j = 0; j < mn; ++j) out.g.segment<6>(6 * (qn + j)) += b.w[static_cast<size_t>(j)] * gm;
        J.row(rows) << sw * Jq, sw * Jm;
        if (++rows == kRows) fold();
      });
  Matrix36 Jq3, Jm3;
  by_pair(
      point, [&](const Match& m) { return point_time(qside, m.query); },
      [&](const Match& m) { return point_time(mside, m.map); }, fetch_point,
      [&](const Match& m) {
        if (rows + 3 > kRows) fold();
        const SidePoint a = point_point(qside, query, m.query), b = point_point(mside, map, m.map);
        const Eigen::Vector3d res = point_residual(Xq, Xm, a.p, b.p, &Jq3, &Jm3);
        Jq3.leftCols<3>() += Xq.linear() * skew(a.offset);
        Jm3.leftCols<3>() -= Xm.linear() * skew(b.offset);
        const double sw = row_scale(point_weight, point_weight * res.squaredNorm(), loss.point_scale);
        const Eigen::Vector3d gr = (sw * sw) * res;
        const Vector6d gq = Jq3.transpose() * gr, gm = Jm3.transpose() * gr;
        for (int j = 0; j < qn; ++j) out.g.segment<6>(6 * j) += a.w[static_cast<size_t>(j)] * gq;
        for (int j = 0; j < mn; ++j) out.g.segment<6>(6 * (qn + j)) += b.w[static_cast<size_t>(j)] * gm;
        J.block<3, 6>(rows, 0) = sw * Jq3;
        J.block<3, 6>(rows, 6) = sw * Jm3;
        rows += 3;
      });
  out.H.triangularView<Eigen::StrictlyLower>() = out.H.transpose();
}

}  // namespace form
