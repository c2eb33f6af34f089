#pragma once
// Choosing planar and point features per (scanline, sector) (Sec. III-A).
// All functions work on column indices of one row and a per-row "blocked" mask:
// taking a feature at column c blocks c-(N-1)..c+(N-1), so any two features on a row
// are at least N = neighbor_points columns apart and point features never sit within
// N-1 columns of a planar one. Outputs go to caller-provided spans (no allocation).
#include <cstdint>
#include <span>

#include "form/config.hpp"
#include "form/scan.hpp"

namespace form {

struct ColumnRange {
  int begin = 0;
  int end = 0;  // one past the last column
};

// Sector `sector` of a row of `cols` columns: cols / num_sectors columns each, the
// last sector absorbing the remainder (no wrap-around at the azimuth seam).
ColumnRange sector_columns(int cols, int num_sectors, int sector);

// Blocks columns col-(n-1)..col+(n-1), clamped to the row.
void block_columns(std::span<std::uint8_t> blocked, int col, int n);

// Sort key of a planar candidate: its score (planar_score(), already known to be
// below the threshold) rounded to float in the high 32 bits, since non-negative floats
// order like their bit patterns, and the column in the low 32 bits. One integer sort
// then orders by score with ties broken by column (deterministic).
std::uint64_t planar_key(double score, int col);
inline int key_column(std::uint64_t key) { return static_cast<int>(key & 0xffffffffu); }

// Sorts the keys of one sector's candidates and walks from the smallest score: a
// candidate is taken if its column is unblocked, until `cap` are taken. Writes taken
// columns to `out` (size >= min(cap, keys)) and returns how many.
int select_planar_in_sector(std::span<std::uint64_t> keys, int cap, int n, std::span<std::uint8_t> blocked,
                            std::span<int> out);

// Point features, authors' behaviour (upstream notes 2.13.1). `eligible` are the
// candidate columns in increasing order. With factor = 1 + |U| / n_point, passes
// offset = 0..factor-1 each walk U[offset], U[offset + factor], ...; an unblocked
// column is taken, and a pass stops (only that pass) once more than n_point were taken
// in the sector. Hence up to about |U| / N points, not n_point. `out` needs |U| slots.
int select_points_upstream(std::span<const int> eligible, int n_point, int n, std::span<std::uint8_t> blocked,
                           std::span<int> out);

// Point features, paper's text: at most n_point, spread evenly over U. U is cut into
// n_point consecutive chunks (stride |U| / n_point) and the first unblocked column of
// each chunk is taken. `out` needs n_point slots.
int select_points_even(std::span<const int> eligible, int n_point, int n, std::span<std::uint8_t> blocked,
                       std::span<int> out);

// Per-row scratch and output slices, each scan.cols long.
struct RowBuffers {
  std::span<const std::uint8_t> planar_valid;
  std::span<const std::uint8_t> point_valid;
  std::span<std::uint8_t> blocked;
  std::span<std::uint64_t> candidates;
  std::span<int> eligible;
  std::span<int> planar_out;
  std::span<int> point_out;
  std::span<const std::uint8_t> usable;  // the row's is_usable() mask
};

struct RowCounts {
  int planar = 0;
  int point = 0;
};

// Runs planar selection on every sector of `row`, then point selection on every
// sector (eligible = point_valid and not blocked by a planar pick). Both outputs are
// sorted by column. Planar picks still need a normal; a failed normal keeps its block.
RowCounts select_row_features(const Scan& scan, int row, const Config& config, const RowBuffers& buffers);

}  // namespace form
