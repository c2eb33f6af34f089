#include "form_eval/match.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include "form/error.hpp"

namespace form::eval {
namespace {

// Steps `i` back by one when the previous stamp is at least as near to `s` (ties go to
// the earlier stamp).
std::size_t prefer_earlier_on_tie(const io::Trajectory& t, double s, std::size_t i) {
  if (i > 0 && std::abs(t[i - 1].stamp - s) <= std::abs(t[i].stamp - s)) return i - 1;
  return i;
}

// Index of the first pose to keep so that `t` starts near `first_stamp`.
std::size_t first_kept(const io::Trajectory& t, double first_stamp, const char* which) {
  std::size_t i = 0;
  while (i < t.size() && t[i].stamp < first_stamp) ++i;
  if (i == t.size()) {
    throw form::Error(std::string("the ") + which + " ends before the other trajectory starts");
  }
  return prefer_earlier_on_tie(t, first_stamp, i);
}

double mean_period(const io::Trajectory& t) {
  return (t.back().stamp - t.front().stamp) / static_cast<double>(t.size());
}

}  // namespace

Aligned match_and_align(const io::Trajectory& gt_in, const io::Trajectory& est_in) {
  if (gt_in.empty()) throw form::Error("the ground truth has no poses");
  if (est_in.empty()) throw form::Error("the estimate has no poses");
  // Matching walks both in time order; unsorted input would pair the wrong poses silently.
  for (const auto* t : {&gt_in, &est_in}) {
    for (size_t i = 1; i < t->size(); ++i) {
      if (!((*t)[i].stamp > (*t)[i - 1].stamp)) {
        throw form::Error(std::string(t == &gt_in ? "the ground truth" : "the estimate") +
                          " stamps do not increase at pose " + std::to_string(i));
      }
    }
  }

  // 1. Trim leading poses: first the estimate against gt_0, then gt against the new est_0.
  const io::Trajectory est(est_in.begin() + static_cast<std::ptrdiff_t>(
                                                first_kept(est_in, gt_in.front().stamp, "estimate")),
                           est_in.end());
  const io::Trajectory gt(gt_in.begin() + static_cast<std::ptrdiff_t>(
                                              first_kept(gt_in, est.front().stamp, "ground truth")),
                          gt_in.end());

  // 2. Subsample the denser trajectory at the stamps of the sparser one.
  const bool est_is_dense = !(mean_period(est) > mean_period(gt));
  const io::Trajectory& dense = est_is_dense ? est : gt;
  const io::Trajectory& sparse = est_is_dense ? gt : est;

  Aligned out;
  out.gt.reserve(sparse.size());
  out.est.reserve(sparse.size());
  std::size_t j = 0;
  for (const io::StampedPose& s : sparse) {
    while (j + 1 < dense.size() && dense[j].stamp < s.stamp) ++j;
    j = prefer_earlier_on_tie(dense, s.stamp, j);
    const io::StampedPose& g = est_is_dense ? s : dense[j];
    const io::StampedPose& e = est_is_dense ? dense[j] : s;
    out.gt.push_back(g.pose);
    out.est.push_back(e.pose);
    out.stamps.push_back(g.stamp);
    out.est_stamps.push_back(e.stamp);
    out.max_abs_dt = std::max(out.max_abs_dt, std::abs(g.stamp - e.stamp));
    if (j + 1 >= dense.size()) break;  // dense one exhausted: drop the rest of the sparse
  }

  // 3. Align: est_k <- (gt_0 est_0^-1) est_k.
  const form::Pose delta = out.gt.front() * out.est.front().inverse();
  for (form::Pose& pose : out.est) pose = delta * pose;
  return out;
}

Aligned first_pairs(const Aligned& aligned, std::size_t n) {
  if (n == 0 || n >= aligned.size()) return aligned;
  Aligned out;
  const auto count = static_cast<std::ptrdiff_t>(n);
  out.gt.assign(aligned.gt.begin(), aligned.gt.begin() + count);
  out.est.assign(aligned.est.begin(), aligned.est.begin() + count);
  out.stamps.assign(aligned.stamps.begin(), aligned.stamps.begin() + count);
  out.est_stamps.assign(aligned.est_stamps.begin(), aligned.est_stamps.begin() + count);
  for (std::size_t i = 0; i < n; ++i) {
    out.max_abs_dt = std::max(out.max_abs_dt, std::abs(out.stamps[i] - out.est_stamps[i]));
  }
  return out;
}

}  // namespace form::eval
