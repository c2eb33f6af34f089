// Sec. III-A feature extraction: validity masks, curvature, per-sector selection of
// planar and point features, then scan-only normals for the planar ones.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <memory>
#include <string>

#include "form/curvature.hpp"
#include "form/error.hpp"
#include "form/feature_selection.hpp"
#include "form/features.hpp"
#include "form/normal_estimation.hpp"

namespace form {
namespace {

void check_scan(const Scan& scan, const Config& config) {
  if (scan.rows <= 0 || scan.cols <= 0) {
    throw Error("extract_features: scan has an empty grid (" + std::to_string(scan.rows) + " x " +
                std::to_string(scan.cols) + ")");
  }
  const size_t n = static_cast<size_t>(scan.rows) * static_cast<size_t>(scan.cols);
  if (scan.points.size() != n || scan.valid.size() != n) {
    throw Error("extract_features: scan holds " + std::to_string(scan.points.size()) + " points and " +
                std::to_string(scan.valid.size()) + " validity flags, expected rows x cols = " + std::to_string(n));
  }
  const int min_cols = 2 * config.neighbor_points + 1;
  if (scan.cols < min_cols) {
    throw Error("extract_features: scan has " + std::to_string(scan.cols) +
                " columns, fewer than 2 * neighbor_points + 1 = " + std::to_string(min_cols));
  }
}

}  // namespace

// Runs in the caller's TBB arena (the pipeline limits threads with a task_arena).
Features extract_features(const Scan& scan, const Config& user_config) {
  validate(user_config);
  check_scan(scan, user_config);
  // A single-row scan has no adjacent scanline, so no normal can exist: planar
  // selection is skipped (it would only block columns) and the whole row is open to
  // point features.
  Config config = user_config;
  if (scan.rows < 2) config.planar_feats_per_sector = 0;
  const int rows = scan.rows;
  const int cols = scan.cols;
  const size_t n = static_cast<size_t>(scan.size());

  // Per-call buffers; every row works on its own slice, so rows run in parallel
  // without locks and the result does not depend on scheduling.
  std::vector<std::uint8_t> usable(n), planar_valid(n), point_valid(n), blocked(n);
  const auto candidates = std::make_unique_for_overwrite<PlanarCandidate[]>(n);
  const auto ints = std::make_unique_for_overwrite<int[]>(3 * n);
  std::vector<RowCounts> counts(static_cast<size_t>(rows));

  auto slice = [&](auto* data, int row) { return std::span(data + static_cast<size_t>(row) * cols, cols); };
  tbb::parallel_for(tbb::blocked_range<int>(0, rows), [&](const tbb::blocked_range<int>& range) {
    for (int r = range.begin(); r != range.end(); ++r) {
      compute_row_validity(scan, r, config, slice(usable.data(), r), slice(planar_valid.data(), r),
                           slice(point_valid.data(), r));
      const RowBuffers buffers{slice(planar_valid.data(), r), slice(point_valid.data(), r),
                               slice(blocked.data(), r),      slice(candidates.get(), r),
                               slice(ints.get(), r),          slice(ints.get() + n, r),
                               slice(ints.get() + 2 * n, r)};
      counts[static_cast<size_t>(r)] = select_row_features(scan, r, config, buffers);
    }
  });

  // Planar candidates in row, then column order; one result slot each.
  std::vector<int> planar_cand;
  size_t num_points = 0;
  for (int r = 0; r < rows; ++r) num_points += static_cast<size_t>(counts[static_cast<size_t>(r)].point);
  {
    size_t total = 0;
    for (int r = 0; r < rows; ++r) total += static_cast<size_t>(counts[static_cast<size_t>(r)].planar);
    planar_cand.reserve(total);
  }
  for (int r = 0; r < rows; ++r) {
    const auto cols_taken = slice(ints.get() + n, r).first(static_cast<size_t>(counts[static_cast<size_t>(r)].planar));
    for (const int c : cols_taken) planar_cand.push_back(scan.index(r, c));
  }

  const size_t num_cand = planar_cand.size();
  std::vector<Eigen::Vector3d> normals(num_cand);
  std::vector<std::uint8_t> ok(num_cand, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, num_cand, 64), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i != range.end(); ++i) {
      const int idx = planar_cand[i];
      const auto normal = estimate_normal(scan, usable, idx / cols, idx % cols, config);
      if (normal) {
        normals[i] = *normal;
        ok[i] = 1;
      }
    }
  });

  Features out;
  size_t num_planar = 0;
  for (const auto v : ok) num_planar += v;
  out.planar_points.reserve(num_planar);
  out.planar_normals.reserve(num_planar);
  out.planar_index.reserve(num_planar);
  for (size_t i = 0; i < num_cand; ++i) {
    if (!ok[i]) continue;  // dropped; its columns stay blocked for point features
    const int idx = planar_cand[i];
    out.planar_points.push_back(scan.points[static_cast<size_t>(idx)].cast<double>());
    out.planar_normals.push_back(normals[i]);
    out.planar_index.push_back(idx);
  }
  out.point_points.reserve(num_points);
  out.point_index.reserve(num_points);
  for (int r = 0; r < rows; ++r) {
    const auto taken = slice(ints.get() + 2 * n, r).first(static_cast<size_t>(counts[static_cast<size_t>(r)].point));
    for (const int c : taken) {
      const int idx = scan.index(r, c);
      out.point_points.push_back(scan.at(r, c).cast<double>());
      out.point_index.push_back(idx);
    }
  }
  return out;
}

}  // namespace form
