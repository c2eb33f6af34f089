#include "form/marginalization.hpp"

#include <Eigen/Cholesky>
#include <algorithm>

namespace form {

LinearTerm marginalize(const Window& window, const Terms& terms, const std::vector<int>& remove) {
  const int n = window.size();
  std::vector<char> involved(static_cast<size_t>(n), 0), removed(static_cast<size_t>(n), 0);
  for (const PairFactor* f : terms.factors) {
    const int a = window.slot(f->query_scan), b = window.slot(f->map_scan);
    if (a < 0 || b < 0) continue;
    // A linked sweep's keypoints also move with the other nodes of its curve (joint deskew).
    for (int side : {a, b})
      for (int s : curve_slots(window, side))
        if (s >= 0) involved[static_cast<size_t>(s)] = 1;
  }
  for (const LinearTerm* t : terms.linear) {
    for (int id : t->scans) {
      const int s = window.slot(id);
      if (s >= 0) involved[static_cast<size_t>(s)] = 1;
    }
  }
  for (int id : remove) {
    const int s = window.slot(id);
    if (s >= 0) removed[static_cast<size_t>(s)] = 1;
  }
  std::vector<int> keep, drop;
  for (int s = 0; s < n; ++s) {
    if (removed[static_cast<size_t>(s)]) drop.push_back(s);
    else if (involved[static_cast<size_t>(s)]) keep.push_back(s);
  }
  LinearTerm prior;
  if (keep.empty()) return prior;

  const DenseSystem sys = linearize(window, terms);
  const int d = 6 * static_cast<int>(drop.size());
  auto gather = [&](const std::vector<int>& rows, const std::vector<int>& cols) {
    Eigen::MatrixXd out(6 * static_cast<int>(rows.size()), 6 * static_cast<int>(cols.size()));
    for (size_t i = 0; i < rows.size(); ++i)
      for (size_t j = 0; j < cols.size(); ++j)
        out.block<6, 6>(6 * static_cast<int>(i), 6 * static_cast<int>(j)) = sys.H.block<6, 6>(6 * rows[i], 6 * cols[j]);
    return out;
  };
  auto gather_g = [&](const std::vector<int>& rows) {
    Eigen::VectorXd out(6 * static_cast<int>(rows.size()));
    for (size_t i = 0; i < rows.size(); ++i) out.segment<6>(6 * static_cast<int>(i)) = sys.g.segment<6>(6 * rows[i]);
    return out;
  };
  Eigen::MatrixXd Hkk = gather(keep, keep);
  Eigen::VectorXd gk = gather_g(keep);
  if (d > 0) {
    Eigen::MatrixXd Hdd = gather(drop, drop);
    // A leaving scan without constraints has a zero block; the tiny floor keeps the
    // elimination defined and leaves the kept information unchanged.
    Hdd.diagonal().array() += 1e-9;
    const Eigen::MatrixXd Hkd = gather(keep, drop);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(Hdd);
    Hkk -= Hkd * ldlt.solve(Hkd.transpose());
    gk -= Hkd * ldlt.solve(gather_g(drop));
  }
  prior.H = 0.5 * (Hkk + Hkk.transpose());
  prior.b = gk;
  for (int s : keep) {
    prior.scans.push_back(window.ids[static_cast<size_t>(s)]);
    prior.lin.push_back(window.poses[static_cast<size_t>(s)]);
  }
  return prior;
}

}  // namespace form
