#include "form/feature_selection.hpp"

#include <algorithm>
#include <bit>

#include "form/curvature.hpp"

namespace form {

ColumnRange sector_columns(int cols, int num_sectors, int sector) {
  const int width = cols / num_sectors;
  ColumnRange range{sector * width, (sector + 1) * width};
  if (sector == num_sectors - 1) range.end = cols;
  return range;
}

void block_columns(std::span<std::uint8_t> blocked, int col, int n) {
  const int size = static_cast<int>(blocked.size());
  const int lo = std::max(0, col - (n - 1));
  const int hi = std::min(size - 1, col + (n - 1));
  for (int c = lo; c <= hi; ++c) blocked[c] = 1;
}

std::uint64_t planar_key(double score, int col) {
  const float f = static_cast<float>(score);
  return (static_cast<std::uint64_t>(std::bit_cast<std::uint32_t>(f)) << 32) | static_cast<std::uint32_t>(col);
}

int select_planar_in_sector(std::span<std::uint64_t> keys, int cap, int n, std::span<std::uint8_t> blocked,
                            std::span<int> out) {
  std::sort(keys.begin(), keys.end());
  int taken = 0;
  for (const std::uint64_t key : keys) {
    if (taken >= cap) break;
    const int col = key_column(key);
    if (blocked[col]) continue;
    out[taken++] = col;
    block_columns(blocked, col, n);
  }
  return taken;
}

int select_points_upstream(std::span<const int> eligible, int n_point, int n, std::span<std::uint8_t> blocked,
                           std::span<int> out) {
  if (n_point <= 0 || eligible.empty()) return 0;
  const size_t size = eligible.size();
  const size_t factor = 1 + size / static_cast<size_t>(n_point);
  int taken = 0;
  for (size_t offset = 0; offset < factor; ++offset) {
    for (size_t i = offset; i < size; i += factor) {
      const int col = eligible[i];
      if (!blocked[col]) {
        out[taken++] = col;
        block_columns(blocked, col, n);
      }
      // The authors test the cap after every step, but it only leaves this pass:
      // every later pass can still take its first unblocked column.
      if (taken > n_point) break;
    }
  }
  return taken;
}

int select_points_even(std::span<const int> eligible, int n_point, int n, std::span<std::uint8_t> blocked,
                       std::span<int> out) {
  if (n_point <= 0 || eligible.empty()) return 0;
  const size_t size = eligible.size();
  int taken = 0;
  for (int k = 0; k < n_point; ++k) {
    const size_t begin = size * static_cast<size_t>(k) / static_cast<size_t>(n_point);
    const size_t end = size * static_cast<size_t>(k + 1) / static_cast<size_t>(n_point);
    for (size_t i = begin; i < end; ++i) {
      const int col = eligible[i];
      if (blocked[col]) continue;
      out[taken++] = col;
      block_columns(blocked, col, n);
      break;
    }
  }
  return taken;
}

RowCounts select_row_features(const Scan& scan, int row, const Config& config, const RowBuffers& buf) {
  const int n = config.neighbor_points;
  std::fill(buf.blocked.begin(), buf.blocked.end(), std::uint8_t{0});
  RowCounts counts;
  for (int s = 0; s < config.num_sectors; ++s) {
    const ColumnRange range = sector_columns(scan.cols, config.num_sectors, s);
    int num_cand = 0;
    for (int c = range.begin; c < range.end; ++c) {
      if (!buf.planar_valid[c]) continue;  // invalid points count as +inf: never planar
      const double score = planar_score(scan, row, c, n, buf.usable);
      if (score < config.planar_threshold) buf.candidates[num_cand++] = planar_key(score, c);
    }
    counts.planar += select_planar_in_sector(buf.candidates.subspan(0, num_cand), config.planar_feats_per_sector, n,
                                             buf.blocked, buf.planar_out.subspan(counts.planar));
  }
  std::sort(buf.planar_out.begin(), buf.planar_out.begin() + counts.planar);

  // Point features "where planar features are absent": planar picks (kept or not)
  // stay blocked, so points keep N columns from them.
  for (int s = 0; s < config.num_sectors && config.point_feats_per_sector > 0; ++s) {
    const ColumnRange range = sector_columns(scan.cols, config.num_sectors, s);
    int num_eligible = 0;
    for (int c = range.begin; c < range.end; ++c) {
      if (buf.point_valid[c] && !buf.blocked[c]) buf.eligible[num_eligible++] = c;
    }
    const auto eligible = buf.eligible.subspan(0, num_eligible);
    const auto out = buf.point_out.subspan(counts.point);
    counts.point += config.upstream_point_selection
                        ? select_points_upstream(eligible, config.point_feats_per_sector, n, buf.blocked, out)
                        : select_points_even(eligible, config.point_feats_per_sector, n, buf.blocked, out);
  }
  std::sort(buf.point_out.begin(), buf.point_out.begin() + counts.point);
  return counts;
}

}  // namespace form
