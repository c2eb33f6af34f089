#pragma once
// Pairing an estimate with ground truth the way evalio does (`stats.align`, v0.5.0):
//
// 1. Leading poses of each trajectory that precede the other's first stamp are dropped,
//    keeping the neighbour nearer in time (estimate first, then ground truth).
// 2. The trajectory with the smaller mean period (last - first) / count is the "dense"
//    one (the estimate when equal). For every stamp of the other ("sparse") one, in
//    order, the nearest dense stamp is chosen with a pointer that only moves forward;
//    on a tie the earlier dense stamp wins. Once the last dense pose is used, the
//    remaining sparse poses are dropped.
// 3. Every estimated pose is left-multiplied by gt_0 * est_0^-1, making the first
//    matched poses equal.
//
// There is no interpolation and no maximum time offset; `max_abs_dt` reports the worst
// offset so callers can warn about it.
#include <cstddef>
#include <vector>

#include "form/lie.hpp"
#include "form_io/trajectory_io.hpp"

namespace form::eval {

struct Aligned {
  std::vector<form::Pose> gt, est;  // matched pairs; est already aligned to gt
  std::vector<double> stamps;       // ground-truth stamp of each pair [s]
  std::vector<double> est_stamps;   // estimate stamp of each pair [s]
  double max_abs_dt = 0.0;          // max |stamps - est_stamps| [s]
  std::size_t size() const { return gt.size(); }
};

// Throws form::Error when either trajectory is empty or they do not overlap in time.
Aligned match_and_align(const io::Trajectory& gt, const io::Trajectory& est);

// evalio's `-l/--length N`: keeps the first n pairs (all when n == 0 or n >= size).
Aligned first_pairs(const Aligned& aligned, std::size_t n);

}  // namespace form::eval
