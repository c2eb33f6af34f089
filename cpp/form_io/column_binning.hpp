#pragma once
// Columns of an unorganized sweep: how many, and which one each point falls in.
//
// A rotating head fires all its beams once per azimuth step, so a scanline's returns sit one
// step apart, with whole steps missing where nothing came back. The grid must have one column
// per firing: more columns than firings leave an empty cell every few cells, which breaks
// every scanline into pieces too short for the curvature windows (a VLP-16 at 900 firings in
// 1024 columns kept no planar feature at all); fewer columns drop returns.
#include <cstddef>
#include <vector>

#include "form_io/azimuth.hpp"

namespace form::io {

// `azimuth[i]` is point i's azimuth [rad] (for example atan2(y, x), or a packet's firing
// azimuth); `per_row` lists the points of each scanline.
//
// Firings per turn from the median azimuth step between neighbouring returns of the same
// scanline (returns sorted by azimuth; steps under 1e-4 degrees are second echoes of one
// firing): round(2 pi / step). Dropped returns make steps of two or more firings, which the
// median ignores while most neighbours are adjacent. 0 when fewer than 32 steps were seen.
int columns_from_azimuth_step(const std::vector<double>& azimuth, const std::vector<std::vector<size_t>>& per_row,
                              const Spin& spin);

// Column of each point of `per_row` in a grid of `cols` columns starting at spin.start: each
// scanline's returns are centred in their cells by that scanline's own phase (the circular
// mean of where they fall within a column), so beams with their own azimuth offset (HDL-64E)
// do not straddle cell edges. Points past the last column stay in it. Others keep their value.
void bin_columns(const std::vector<double>& azimuth, const std::vector<std::vector<size_t>>& per_row, const Spin& spin,
                 int cols, std::vector<int>& col);

// Per scanline, the points that share a cell with an earlier point of it in a grid of `cols`
// columns binned as above. A scanline holds one return per firing, so a recovered scanline
// that is really two beams merged shows up as many shared cells.
std::vector<size_t> shared_cells(const std::vector<double>& azimuth, const std::vector<std::vector<size_t>>& per_row,
                                 int cols);

}  // namespace form::io
