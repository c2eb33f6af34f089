#pragma once
// The dense fixed-lag smoother (Sec. III-B): Levenberg-Marquardt over the window poses
// on the dense normal equations. The window is small (tens of poses) and every pose is
// connected to most others, so a dense solve is both simpler and faster than a sparse one.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <functional>
#include <vector>

#include "form/deskew.hpp"
#include "form/factors.hpp"
#include "form/lie.hpp"
#include "form/sweep_factor.hpp"

namespace form {

// A quadratic term on a set of poses, fixed at linearization points `lin`:
// cost = 0.5 e^T H e + b^T e with e_i = local(lin_i, X_i). Used for the marginal prior
// (Schur complement of what was marginalized) and for the semi-linearized cache.
struct LinearTerm {
  std::vector<int> scans;  // scan ids, one 6-block each, in this order in H and b
  std::vector<Pose> lin;
  Eigen::MatrixXd H;
  Eigen::VectorXd b;
  bool empty() const { return scans.empty(); }
};

// Beyond the paper (Config::joint_deskew): a sweep whose next scan is in the window moves
// along the curve through its linked poses (sweep_curve.hpp), so its keypoints are deskewed
// from `raw` at every linearization and cost evaluation, and each depends on the poses
// its curve passes through (sweep_factor.hpp).
struct SweepLink {
  int next = -1;  // slot of the next scan; -1: features are fixed
  // The curve's nodes besides the own pose, in order: the next scan, then consecutive
  // scans alternately before and after (previous, after next, ...), and their stamps
  // minus this one [s].
  size_t others = 0;
  std::array<int, kMaxCurveNodes - 1> node{};
  std::array<double, kMaxCurveNodes - 1> dt{};
  void add_node(int slot, double stamp_offset) {  // the first is the next scan
    if (others == 0) next = slot;
    node[others] = slot;
    dt[others] = stamp_offset;
    ++others;
  }
  bool passes_through(int slot) const {
    return std::find(node.begin(), node.begin() + static_cast<long>(others), slot) != node.begin() + static_cast<long>(others);
  }
  const Features* raw = nullptr;        // keypoints as measured
  const FeatureTimes* times = nullptr;  // their offsets from the sweep start [s]
  // The curve the window's `features` of this slot were deskewed along, if any: an
  // evaluation at poses giving the same curve uses them instead of deskewing again.
  const SweepCurve* features_curve = nullptr;
  // Config::sweep_midpoint_scale: the curve's midpoint offset (sweep_curve.hpp), its block
  // in the systems when it is solved (after the poses' blocks; -1: held) and the diagonal
  // information of its zero-mean prior.
  bool midpoint = false;
  Vector6d midpoint_offset = Vector6d::Zero();
  int midpoint_block = -1;
  Vector6d midpoint_information = Vector6d::Zero();
};

// The poses the solver works on. `ids` is sorted; slot i holds scan ids[i].
struct Window {
  std::vector<int> ids;
  std::vector<Pose> poses;
  std::vector<const Features*> features;
  std::vector<SweepLink> links;  // empty (every sweep fixed) or one per slot
  // Scratch for the linked sweeps' keypoints deskewed at the poses being evaluated (one
  // per slot, reused by every linearize() and total_cost() on this window, so one window
  // is solved by one caller at a time), and the curve each was deskewed along: after an
  // accepted step the linearization sees the poses the step's cost was evaluated at.
  mutable std::vector<Features> deskewed;
  mutable std::vector<SweepCurve> deskewed_curve;
  mutable std::vector<char> deskewed_valid;
  // Scratch for linearize(): the linked chunks' systems, kept so their storage is reused.
  mutable std::vector<SweepPairLinearization> linked;
  // Whether deskewed[slot] holds the slot's keypoints deskewed along `curve`.
  bool scratch_holds(size_t slot, const SweepCurve& curve) const {
    return slot < deskewed_valid.size() && deskewed_valid[slot] != 0 && same_curve(curve, deskewed_curve[slot]);
  }
  int slot(int scan_id) const;   // -1 when the scan is not in the window
  int size() const { return static_cast<int>(ids.size()); }
  // 6-blocks of the systems: the slots' poses, then the midpoints being solved.
  int blocks() const;
};
// The sweep's motion at `poses`: the polynomial through its linked poses.
SweepCurve sweep_curve(const Window& w, const std::vector<Pose>& poses, int slot);
// The blocks of that curve's nodes in its order (the sweep's own slot first; -1 past the
// last, and only the own slot for a sweep that is not linked; a held midpoint is
// kHeldNode).
using CurveSlots = std::array<int, kMaxCurveNodes>;
constexpr int kHeldNode = -2;
inline CurveSlots no_curve() {
  CurveSlots s;
  s.fill(-1);
  return s;
}
CurveSlots curve_slots(const Window& w, int slot);

struct Terms {
  std::vector<const PairFactor*> factors;
  std::vector<const LinearTerm*> linear;
  double weight = 1.0;        // 1 / sigma^2 of the planar residuals
  double point_weight = 1.0;  // 1 / sigma^2 of the point residuals
  RobustLoss robust;          // kernel on the pair factors (not on the linear terms)
};

// H -= the information of `t` at the window's slots (blocks of scans outside the window are
// skipped): the match information without a prior, or a solve's H without a term.
void remove_information(const Window& w, const LinearTerm& t, Eigen::MatrixXd& H);

// Gauss-Newton normal equations over all window slots (6 per slot, slot order), then the
// midpoints being solved (Window::blocks).
struct DenseSystem {
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  double cost = 0.0;
  double factor_cost = 0.0;  // the pair factors' part (>= 0; the linear terms' can be negative)
  // Linearization is additive over terms: the system of two sets of terms at the same poses.
  DenseSystem& operator+=(const DenseSystem& o) {
    H += o.H;
    g += o.g;
    cost += o.cost;
    factor_cost += o.factor_cost;
    return *this;
  }
};
DenseSystem linearize(const Window& window, const Terms& terms);
double total_cost(const Window& window, const std::vector<Pose>& poses, const Terms& terms);

struct SolveReport {
  int iterations = 0;
  int cost_evaluations = 0;  // trial steps evaluated (accepted or rejected)
  double initial_cost = 0.0;
  double final_cost = 0.0;
  bool stopped = false;      // ended by stop_after
};

// Levenberg-Marquardt on the poses of the slots with variable[slot] != 0 (and the midpoints
// with a block); the others stay fixed. Updates window.poses (and the midpoints) in place. `last`, when given, receives the last Gauss-Newton
// system built: at the final poses, or (after a converged or stopped last step) one step
// before them. `stop_after`, when given, is asked after each accepted iteration (with the
// number done) whether to end the solve there; the time budget's deadline uses it. `start`,
// when given, is linearize(window, terms) at the current poses, already built.
SolveReport solve(Window& window, const Terms& terms, const std::vector<char>& variable, int max_iterations,
                  DenseSystem* last = nullptr, const std::function<bool(int)>& stop_after = {},
                  const DenseSystem* start = nullptr);

}  // namespace form
