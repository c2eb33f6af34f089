// Sec. III-A feature extraction: validity masks, curvature, per-sector selection of
// planar and point features, then scan-only normals for the planar ones.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <chrono>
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

// One row's working buffers, reused for every row a thread handles.
struct RowScratch {
  std::vector<std::uint8_t> planar_valid, point_valid, blocked;
  std::vector<std::uint64_t> candidates;
  std::vector<int> eligible, planar_out, point_out;

  explicit RowScratch(size_t cols)
      : planar_valid(cols), point_valid(cols), blocked(cols), candidates(cols), eligible(cols),
        planar_out(cols), point_out(cols) {}
};

}  // namespace

// Runs in the caller's TBB arena (the pipeline limits threads with a task_arena).
Features extract_features(const Scan& scan, const Config& user_config) {
  return extract_features(scan, user_config, nullptr);
}

Features extract_features(const Scan& scan, const Config& user_config, ExtractTimes* times) {
  using Clock = std::chrono::steady_clock;
  const auto ms_between = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  const auto t_start = Clock::now();
  validate(user_config);
  check_scan(scan, user_config);
  // A single-row scan has no adjacent scanline, so no normal can exist: planar
  // selection is skipped (it would only block columns) and the whole row is open to
  // point features.
  Config config = user_config;
  if (scan.rows < 2) config.planar_feats_per_sector = 0;
  const int rows = scan.rows;
  const int cols = scan.cols;

  // Features on a row are >= N columns apart, so a row holds at most this many
  // (planar picks first, then point picks). Rows write disjoint slots: parallel
  // and deterministic.
  const size_t stride = static_cast<size_t>((cols - 1) / config.neighbor_points + 1);
  std::vector<std::uint8_t> usable(static_cast<size_t>(scan.size()));
  std::vector<int> picks(stride * static_cast<size_t>(rows));
  std::vector<RowCounts> counts(static_cast<size_t>(rows));
  tbb::enumerable_thread_specific<RowScratch> scratch([cols] { return RowScratch(static_cast<size_t>(cols)); });

  tbb::parallel_for(tbb::blocked_range<int>(0, rows), [&](const tbb::blocked_range<int>& range) {
    RowScratch& s = scratch.local();
    for (int r = range.begin(); r != range.end(); ++r) {
      const auto usable_row = std::span(usable).subspan(static_cast<size_t>(r) * cols, static_cast<size_t>(cols));
      compute_row_validity(scan, r, config, usable_row, s.planar_valid, s.point_valid);
      const RowBuffers buffers{s.planar_valid, s.point_valid, s.blocked,  s.candidates,
                               s.eligible,     s.planar_out,  s.point_out, usable_row};
      const RowCounts k = select_row_features(scan, r, config, buffers);
      if (static_cast<size_t>(k.planar + k.point) > stride) {
        throw Error("extract_features: internal error, features closer than neighbor_points on a row");
      }
      int* out = picks.data() + static_cast<size_t>(r) * stride;
      out = std::copy_n(s.planar_out.begin(), k.planar, out);
      std::copy_n(s.point_out.begin(), k.point, out);
      counts[static_cast<size_t>(r)] = k;
    }
  });

  size_t num_cand = 0;
  size_t num_points = 0;
  for (const RowCounts& k : counts) {
    num_cand += static_cast<size_t>(k.planar);
    num_points += static_cast<size_t>(k.point);
  }

  // Planar candidates in row, then column order; each gets its result slot, filled in
  // parallel, then the failures are compacted out in order.
  Features out;
  out.planar_index.reserve(num_cand);
  out.point_index.reserve(num_points);
  for (int r = 0; r < rows; ++r) {
    const int* row_picks = picks.data() + static_cast<size_t>(r) * stride;
    const RowCounts& k = counts[static_cast<size_t>(r)];
    for (int i = 0; i < k.planar; ++i) out.planar_index.push_back(scan.index(r, row_picks[i]));
    for (int i = k.planar; i < k.planar + k.point; ++i) out.point_index.push_back(scan.index(r, row_picks[i]));
  }
  const auto t_normals = Clock::now();
  out.planar_normals.resize(num_cand);
  std::vector<std::uint8_t> ok(num_cand, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, num_cand, 64), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i != range.end(); ++i) {
      const int idx = out.planar_index[i];
      const auto normal = estimate_normal(scan, usable, idx / cols, idx % cols, config);
      if (normal) {
        out.planar_normals[i] = *normal;
        ok[i] = 1;
      }
    }
  });

  // Dropped candidates keep their columns blocked for point features (as upstream).
  size_t kept = 0;
  for (size_t i = 0; i < num_cand; ++i) {
    if (!ok[i]) continue;
    out.planar_index[kept] = out.planar_index[i];
    out.planar_normals[kept] = out.planar_normals[i];
    ++kept;
  }
  out.planar_index.resize(kept);
  out.planar_normals.resize(kept);
  out.planar_points.reserve(kept);
  for (const int idx : out.planar_index) out.planar_points.push_back(scan.points[static_cast<size_t>(idx)].cast<double>());
  out.point_points.reserve(num_points);
  for (const int idx : out.point_index) out.point_points.push_back(scan.points[static_cast<size_t>(idx)].cast<double>());
  if (times != nullptr) {
    const auto t_end = Clock::now();
    times->ms_select = ms_between(t_start, t_normals);
    times->ms_normals = ms_between(t_normals, t_end);
  }
  return out;
}

}  // namespace form
