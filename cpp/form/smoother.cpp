#include "form/smoother.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>

#include "form/sweep_factor.hpp"

namespace form {
namespace {

// Pair factors hold thousands of matches but the window has few pairs: split them into
// chunks so the work spreads over threads evenly.
struct Chunk {
  const PairFactor* factor;
  int qslot, mslot;
  int planar_begin, planar_end, point_begin, point_end;
  // Joint deskew: the slots of each side's curve nodes (own first, SweepCurve order; -1
  // where a side has fewer), or none when neither side is linked.
  CurveSlots qnodes = no_curve(), mnodes = no_curve();
  bool linked() const { return qnodes[1] >= 0 || mnodes[1] >= 0; }
};
constexpr int kChunk = 1024;

std::vector<Chunk> make_chunks(const Window& w, const Terms& terms) {
  std::vector<Chunk> chunks;
  for (const PairFactor* f : terms.factors) {
    const int qs = w.slot(f->query_scan), ms = w.slot(f->map_scan);
    if (qs < 0 || ms < 0) continue;
    const int np = static_cast<int>(f->planar.size()), nq = static_cast<int>(f->point.size());
    const CurveSlots qn = curve_slots(w, qs), mn = curve_slots(w, ms);
    for (int b = 0; b < np; b += kChunk) chunks.push_back({f, qs, ms, b, std::min(np, b + kChunk), 0, 0, qn, mn});
    for (int b = 0; b < nq; b += kChunk) chunks.push_back({f, qs, ms, 0, 0, b, std::min(nq, b + kChunk), qn, mn});
  }
  return chunks;
}

std::span<const Match> planar_of(const Chunk& c) {
  return std::span<const Match>(c.factor->planar).subspan(static_cast<size_t>(c.planar_begin),
                                                          static_cast<size_t>(c.planar_end - c.planar_begin));
}
std::span<const Match> point_of(const Chunk& c) {
  return std::span<const Match>(c.factor->point).subspan(static_cast<size_t>(c.point_begin),
                                                         static_cast<size_t>(c.point_end - c.point_begin));
}

// e_i = local(lin_i, X_i) for each block of a linear term; blocks outside the window
// are treated as at their linearization point.
Eigen::VectorXd term_error(const Window& w, const std::vector<Pose>& poses, const LinearTerm& t,
                           std::vector<int>* slots) {
  Eigen::VectorXd e = Eigen::VectorXd::Zero(6 * static_cast<int>(t.scans.size()));
  if (slots != nullptr) slots->assign(t.scans.size(), -1);
  for (size_t i = 0; i < t.scans.size(); ++i) {
    const int s = w.slot(t.scans[i]);
    if (s < 0) continue;
    if (slots != nullptr) (*slots)[i] = s;
    e.segment<6>(6 * static_cast<int>(i)) = local(t.lin[i], poses[static_cast<size_t>(s)]);
  }
  return e;
}

// Each slot's side of a factor at `poses` (linked sweeps with their motion, the others
// unlinked) and the keypoints its factors use: the window's own, or for a linked sweep its
// raw ones deskewed along its motion (into the window's scratch, not reallocated).
struct Sides {
  std::vector<SweepSide> side;
  std::vector<const Features*> features;
};
Sides sweep_sides(const Window& w, const std::vector<Pose>& poses) {
  Sides out{std::vector<SweepSide>(w.links.size()), w.features};
  if (w.links.empty()) return out;
  w.deskewed.resize(w.links.size());
  w.deskewed_curve.resize(w.links.size());
  w.deskewed_valid.resize(w.links.size(), 0);
  std::vector<size_t> todo;
  for (size_t s = 0; s < w.links.size(); ++s) {
    const SweepLink& l = w.links[s];
    if (l.next < 0) continue;
    const SweepCurve c = sweep_curve(w, poses, static_cast<int>(s));
    out.side[s] = {l.times, SweepMotion(c)};
    // Same curve, same keypoints: most slots' curves do not change between the last cost
    // evaluation and the next linearization, or between scans.
    if (l.features_curve != nullptr && same_curve(c, *l.features_curve)) continue;
    out.features[s] = &w.deskewed[s];
    if (w.scratch_holds(s, c)) continue;
    w.deskewed_curve[s] = c;
    w.deskewed_valid[s] = 1;
    todo.push_back(s);
  }
  // One task per sweep (each deskew is also split over its points).
  tbb::parallel_for(size_t{0}, todo.size(), [&](size_t i) {
    const size_t s = todo[i];
    deskew(*w.links[s].raw, *w.links[s].times, out.side[s].motion, w.deskewed[s]);
  });
  return out;
}

}  // namespace

CurveSlots curve_slots(const Window& w, int slot) {
  CurveSlots out = no_curve();
  out[0] = slot;
  if (w.links.empty()) return out;
  const SweepLink& l = w.links[static_cast<size_t>(slot)];
  for (size_t j = 0; j < l.others; ++j) out[j + 1] = l.node[j];
  if (l.next >= 0 && l.midpoint) out[l.others + 1] = l.midpoint_block >= 0 ? l.midpoint_block : kHeldNode;
  return out;
}

int Window::blocks() const {
  int n = size();
  for (const SweepLink& l : links) n = std::max(n, l.midpoint_block + 1);
  return n;
}

SweepCurve sweep_curve(const Window& w, const std::vector<Pose>& poses, int slot) {
  const SweepLink& l = w.links[static_cast<size_t>(slot)];
  const Pose& X = poses[static_cast<size_t>(slot)];
  SweepCurve c;
  c.nodes = 1 + static_cast<int>(l.others);
  for (size_t j = 0; j < l.others; ++j) {
    c.t[j + 1] = l.dt[j];
    c.xi[j + 1] = local(X, poses[static_cast<size_t>(l.node[j])]);
  }
  if (l.midpoint && l.others > 0) {
    const size_t m = l.others + 1;
    c.t[m] = 0.5 * l.dt[0];  // half way to the next sweep
    c.xi[m] = curve_at(c, c.t[m]) + l.midpoint_offset;
    c.nodes = static_cast<int>(m) + 1;
    c.midpoint = true;
  }
  return c;
}

int Window::slot(int scan_id) const {
  const auto it = std::lower_bound(ids.begin(), ids.end(), scan_id);
  return (it != ids.end() && *it == scan_id) ? static_cast<int>(it - ids.begin()) : -1;
}

namespace {
// The midpoints' zero-mean priors, 0.5 m^T diag(I) m each (on the midpoints being solved).
bool solved_midpoint(const SweepLink& l) { return l.next >= 0 && l.midpoint_block >= 0; }
double midpoint_prior_cost(const Window& w) {
  double cost = 0.0;
  for (const SweepLink& l : w.links) {
    if (solved_midpoint(l)) cost += 0.5 * l.midpoint_offset.dot(l.midpoint_information.cwiseProduct(l.midpoint_offset));
  }
  return cost;
}
void add_midpoint_priors(const Window& w, DenseSystem& sys) {
  for (const SweepLink& l : w.links) {
    if (!solved_midpoint(l)) continue;
    const int b = 6 * l.midpoint_block;
    sys.H.block<6, 6>(b, b).diagonal() += l.midpoint_information;
    sys.g.segment<6>(b) += l.midpoint_information.cwiseProduct(l.midpoint_offset);
  }
  sys.cost += midpoint_prior_cost(w);
}

}  // namespace

DenseSystem linearize(const Window& w, const Terms& terms) {
  const int n = 6 * w.blocks();
  DenseSystem sys;
  sys.H = Eigen::MatrixXd::Zero(n, n);
  sys.g = Eigen::VectorXd::Zero(n);
  const std::vector<Chunk> chunks = make_chunks(w, terms);
  const Sides sides = sweep_sides(w, w.poses);
  std::vector<PairLinearization> parts(chunks.size());
  std::vector<SweepPairLinearization>& linked = w.linked;
  if (!w.links.empty() && linked.size() < chunks.size()) linked.resize(chunks.size());
  tbb::parallel_for(size_t{0}, chunks.size(), [&](size_t i) {
    const Chunk& c = chunks[i];
    const Features& query = *sides.features[static_cast<size_t>(c.qslot)];
    const Features& map = *sides.features[static_cast<size_t>(c.mslot)];
    const Pose& Xq = w.poses[static_cast<size_t>(c.qslot)];
    const Pose& Xm = w.poses[static_cast<size_t>(c.mslot)];
    if (!c.linked()) {
      parts[i] = linearize_pair(planar_of(c), point_of(c), query, map, Xq, Xm, terms.weight, terms.point_weight,
                                terms.robust);
    } else {
      linearize_sweep_pair(planar_of(c), point_of(c), query, map, Xq, Xm, terms.weight, terms.point_weight,
                           terms.robust, sides.side[static_cast<size_t>(c.qslot)],
                           sides.side[static_cast<size_t>(c.mslot)], linked[i]);
    }
  });
  // Serial, ordered accumulation: deterministic whatever the thread count.
  for (size_t i = 0; i < chunks.size(); ++i) {
    const Chunk& c = chunks[i];
    if (!c.linked()) {
      const int q = 6 * c.qslot, m = 6 * c.mslot;
      const PairLinearization& p = parts[i];
      sys.H.block<6, 6>(q, q) += p.H.block<6, 6>(0, 0);
      sys.H.block<6, 6>(q, m) += p.H.block<6, 6>(0, 6);
      sys.H.block<6, 6>(m, q) += p.H.block<6, 6>(6, 0);
      sys.H.block<6, 6>(m, m) += p.H.block<6, 6>(6, 6);
      sys.g.segment<6>(q) += p.g.head<6>();
      sys.g.segment<6>(m) += p.g.tail<6>();
      sys.cost += p.cost;
      sys.factor_cost += p.cost;
      continue;
    }
    // Blocks: the query's nodes, then the map's; several of them may be the same slot.
    const SweepPairLinearization& p = linked[i];
    const int blocks = static_cast<int>(p.g.size()) / 6;
    const auto slot = [&](int a) {
      return a < p.query_nodes ? c.qnodes[static_cast<size_t>(a)] : c.mnodes[static_cast<size_t>(a - p.query_nodes)];
    };
    for (int a = 0; a < blocks; ++a) {
      if (slot(a) < 0) continue;  // a held midpoint
      sys.g.segment<6>(6 * slot(a)) += p.g.segment<6>(6 * a);
      for (int b = 0; b < blocks; ++b) {
        if (slot(b) >= 0) sys.H.block<6, 6>(6 * slot(a), 6 * slot(b)) += p.H.block<6, 6>(6 * a, 6 * b);
      }
    }
    sys.cost += p.cost;
    sys.factor_cost += p.cost;
  }
  std::vector<int> slots;
  for (const LinearTerm* t : terms.linear) {
    const Eigen::VectorXd e = term_error(w, w.poses, *t, &slots);
    const Eigen::VectorXd grad = t->H * e + t->b;
    sys.cost += 0.5 * e.dot(t->H * e) + t->b.dot(e);
    for (size_t i = 0; i < slots.size(); ++i) {
      if (slots[i] < 0) continue;
      sys.g.segment<6>(6 * slots[i]) += grad.segment<6>(6 * static_cast<int>(i));
      for (size_t j = 0; j < slots.size(); ++j) {
        if (slots[j] < 0) continue;
        sys.H.block<6, 6>(6 * slots[i], 6 * slots[j]) +=
            t->H.block<6, 6>(6 * static_cast<int>(i), 6 * static_cast<int>(j));
      }
    }
  }
  add_midpoint_priors(w, sys);
  return sys;
}

void remove_information(const Window& w, const LinearTerm& t, Eigen::MatrixXd& H) {
  for (size_t i = 0; i < t.scans.size(); ++i) {
    const int si = w.slot(t.scans[i]);
    for (size_t j = 0; j < t.scans.size() && si >= 0; ++j) {
      const int sj = w.slot(t.scans[j]);
      if (sj >= 0) H.block<6, 6>(6 * si, 6 * sj) -= t.H.block<6, 6>(6 * static_cast<int>(i), 6 * static_cast<int>(j));
    }
  }
}

double total_cost(const Window& w, const std::vector<Pose>& poses, const Terms& terms) {
  const std::vector<Chunk> chunks = make_chunks(w, terms);
  const Sides sides = sweep_sides(w, poses);
  std::vector<double> parts(chunks.size(), 0.0);
  tbb::parallel_for(size_t{0}, chunks.size(), [&](size_t i) {
    const Chunk& c = chunks[i];
    parts[i] = pair_cost(planar_of(c), point_of(c), *sides.features[static_cast<size_t>(c.qslot)],
                         *sides.features[static_cast<size_t>(c.mslot)], poses[static_cast<size_t>(c.qslot)],
                         poses[static_cast<size_t>(c.mslot)], terms.weight, terms.point_weight, terms.robust);
  });
  double cost = 0.0;
  for (double p : parts) cost += p;
  for (const LinearTerm* t : terms.linear) {
    const Eigen::VectorXd e = term_error(w, poses, *t, nullptr);
    cost += 0.5 * e.dot(t->H * e) + t->b.dot(e);
  }
  return cost + midpoint_prior_cost(w);
}

SolveReport solve(Window& w, const Terms& terms, const std::vector<char>& variable, int max_iterations,
                  DenseSystem* last, const std::function<bool(int)>& stop_after, const DenseSystem* start) {
  SolveReport report;
  std::vector<int> var_slots;  // the free poses' blocks, then the midpoints'
  for (int s = 0; s < w.size(); ++s) {
    if (variable[static_cast<size_t>(s)] != 0) var_slots.push_back(s);
  }
  const size_t num_poses = var_slots.size();
  std::vector<size_t> midpoint_link;  // links[] of each midpoint being solved, as in var_slots
  for (size_t s = 0; s < w.links.size(); ++s) {
    if (!solved_midpoint(w.links[s])) continue;
    var_slots.push_back(w.links[s].midpoint_block);
    midpoint_link.push_back(s);
  }
  std::vector<Vector6d> midpoints(midpoint_link.size());
  for (size_t i = 0; i < midpoint_link.size(); ++i) midpoints[i] = w.links[midpoint_link[i]].midpoint_offset;
  const int m = 6 * static_cast<int>(var_slots.size());
  if (m == 0) return report;

  // Relative cost decrease under which the solve has converged, relative to the pair
  // factors' cost: the linear terms carry no constant, so the total can be negative
  // (a test against it then never ended a solve).
  constexpr double kTolerance = 1e-6;
  const auto scale = [](const DenseSystem& s) { return s.factor_cost > 0.0 ? s.factor_cost : std::abs(s.cost); };
  double lambda = 1e-5;
  std::vector<Pose> trial = w.poses;
  DenseSystem sys = start != nullptr ? *start : linearize(w, terms);
  report.initial_cost = report.final_cost = sys.cost;
  Eigen::MatrixXd A(m, m);
  Eigen::VectorXd g(m);
  for (int it = 0; it < max_iterations; ++it) {
    // Reduce the system to the free poses.
    for (size_t i = 0; i < var_slots.size(); ++i) {
      g.segment<6>(6 * static_cast<int>(i)) = sys.g.segment<6>(6 * var_slots[i]);
      for (size_t j = 0; j < var_slots.size(); ++j) {
        A.block<6, 6>(6 * static_cast<int>(i), 6 * static_cast<int>(j)) =
            sys.H.block<6, 6>(6 * var_slots[i], 6 * var_slots[j]);
      }
    }
    const Eigen::VectorXd diag = A.diagonal();
    bool accepted = false;
    double new_cost = sys.cost;
    Eigen::VectorXd delta;
    while (lambda < 1e8) {
      Eigen::MatrixXd damped = A;
      // Relative (Marquardt) damping plus a tiny absolute floor, so a pose without any
      // constraint keeps its value instead of making the system singular.
      damped.diagonal() += lambda * diag + Eigen::VectorXd::Constant(m, 1e-9 + lambda * 1e-6);
      delta = damped.ldlt().solve(-g);
      if (!delta.allFinite()) {
        lambda *= 10.0;
        continue;
      }
      trial = w.poses;
      for (size_t i = 0; i < num_poses; ++i) {
        trial[static_cast<size_t>(var_slots[i])] =
            retract(w.poses[static_cast<size_t>(var_slots[i])], delta.segment<6>(6 * static_cast<int>(i)));
      }
      // The midpoints' trial values are evaluated in the window (restored when rejected).
      for (size_t i = 0; i < midpoint_link.size(); ++i) {
        w.links[midpoint_link[i]].midpoint_offset = midpoints[i] + delta.segment<6>(6 * static_cast<int>(num_poses + i));
      }
      new_cost = total_cost(w, trial, terms);
      ++report.cost_evaluations;
      if (std::isfinite(new_cost) && new_cost <= sys.cost) {
        accepted = true;
        break;
      }
      // The model's decrease for this step; more damping only shrinks it. Under the
      // convergence tolerance even an accepted step would end the solve: the rejection is
      // rounding at the minimum, so stop here instead of raising lambda to its limit
      // (that took about ten cost evaluations at the end of every solve).
      const double predicted = -(g.dot(delta) + 0.5 * delta.dot(A * delta));
      if (std::isfinite(new_cost) && predicted <= kTolerance * scale(sys)) break;
      lambda *= 10.0;
    }
    report.iterations = it + 1;
    if (!accepted) {
      for (size_t i = 0; i < midpoint_link.size(); ++i) w.links[midpoint_link[i]].midpoint_offset = midpoints[i];
      break;
    }
    for (size_t i = 0; i < midpoint_link.size(); ++i) midpoints[i] = w.links[midpoint_link[i]].midpoint_offset;
    const double decrease = sys.cost - new_cost;
    w.poses.swap(trial);
    lambda = std::max(lambda / 10.0, 1e-9);
    report.final_cost = new_cost;
    if (decrease <= kTolerance * scale(sys) || delta.lpNorm<Eigen::Infinity>() < 1e-9) break;
    if (stop_after && it + 1 < max_iterations && stop_after(it + 1)) {
      report.stopped = true;
      break;
    }
    sys = linearize(w, terms);
  }
  for (auto& p : w.poses) p = normalized(p);
  if (last != nullptr) *last = std::move(sys);
  return report;
}

}  // namespace form
