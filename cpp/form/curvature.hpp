#pragma once
// Scanline validity and LOAM curvature for feature extraction (Sec. III-A, Eq. (1)).
#include <cstdint>
#include <span>

#include "form/config.hpp"
#include "form/scan.hpp"

namespace form {

// True when the cell holds a real return whose range lies in [min_range, max_range].
// NaN and infinite points are never usable, whatever scan.valid says.
bool is_usable(const Scan& scan, int index, const Config& config);

// Fills the three masks of one row; each span is that row's slice (scan.cols long).
//  usable:       is_usable().
//  planar_valid: usable, at least N = neighbor_points columns from both row ends, both
//                row neighbours usable, and at most max_invalid_neighbor_pairs of the
//                pairs (i-j, i+j), 1 < j <= N, with an unusable cell (0: none within
//                +-N, the paper's rule).
//  point_valid:  usable and at least N columns from both row ends (no neighbour masking).
void compute_row_validity(const Scan& scan, int row, const Config& config, std::span<std::uint8_t> usable,
                          std::span<std::uint8_t> planar_valid, std::span<std::uint8_t> point_valid);

// Eq. (1): kappa = || (1/N) sum_{0<j<=N} (p_{i+j} - 2 p_i + p_{i-j}) ||, in double.
// The caller guarantees N <= col < cols - N.
double curvature(const Scan& scan, int row, int col, int n);

// The quantity the planar test thresholds: (N * kappa)^2, i.e. the squared norm of the
// unnormalised LOAM sum. This is the authors' unit (m^2), so planar_threshold values
// from evalio configs carry over unchanged. Monotone in kappa, so it also sorts.
double planar_score(const Scan& scan, int row, int col, int n);
// The same over the pairs (col - j, col + j) whose cells are both usable (`usable` is the
// row's mask), scaled by N / pairs: the score a planar_valid cell is selected by.
double planar_score(const Scan& scan, int row, int col, int n, std::span<const std::uint8_t> usable);

}  // namespace form
