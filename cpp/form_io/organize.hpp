#pragma once
// Turns a decoded sweep (RawCloud) into the organized rows x cols grid the core needs.
//
// Rows: from cloud.ring when given (flipped if ring 0 is the lowest beam, so row 0 is always the
// top scanline); else from an organized buffer (cloud.rows * cloud.cols == points, row-major);
// else the nearest beam of cloud.beam_elevation when the beam table is known; else recovered
// from the storage order (a new scanline where the azimuth, measured from the sweep start in
// the spin direction, wraps: the KITTI rule; with the row count known and rings missing, the
// empty ones go where the elevation gaps are too wide, else above the top), else by clustering
// elevations.
// Columns: from cloud.column when given; else the rank in the scanline when every scanline holds
// exactly `cols` points; else azimuth bins (column_binning.hpp: one column per firing, from the
// median azimuth step; each scanline centred in its cells), with the spin direction voted by
// the data and the sweep start at the earliest scanline start (the first stored point of each
// row, confirmed by a second row) or at the earliest point time.
// A cell hit twice keeps the closest point. Cells without a return stay invalid.
// Times: from cloud.time when given, else the azimuth fraction of the sweep period (1 / rate).
#include <Eigen/Core>
#include <vector>

#include "form/scan.hpp"
#include "form_io/raw_cloud.hpp"

namespace form::io {

struct OrganizeOptions {
  int rows = 0;            // 0 = from the cloud, else inferred
  int cols = 0;            // 0 = from the cloud, else inferred (column_binning.hpp)
  double rate_hz = 10.0;   // sweep rate, for per-point times taken from the azimuth
  double min_range = 0.0;  // points closer than this [m] become invalid cells (0 = no limit)
  double max_range = 0.0;  // points farther than this [m] become invalid cells (0 = no limit)
};

// Throws form::Error naming cloud.origin on inconsistent input (field sizes, ring >= rows, ...).
form::Scan organize(const RawCloud& cloud, const OrganizeOptions& options);

// Points organize() would put in the grid: finite, non-zero, with a finite time (when the cloud
// has times), within options' range limits. 0 means the sweep is readable but empty.
size_t count_usable_points(const RawCloud& cloud, const OrganizeOptions& options);

// Converts cloud.time to offsets from the sweep start and moves cloud.stamp to the sweep start:
// absolute stamps (first time > 1e5 s) become relative to cloud.stamp first, then a negative
// minimum (times relative to the sweep end, or to its middle) shifts stamp and times so the
// earliest point is at 0. Times whose span over the real returns exceeds 1 s are first
// rescaled by 1e-3, 1e-6 or 1e-9, whichever brings the span into (1 ms, 1 s] (a float time
// field in ms, us or ns). Call it before organize() when a format's point times may be absolute.
void normalize_times(RawCloud& cloud);

// Scanline per point recovered from the storage order: az = azimuth from the first valid point in
// the spin direction, a new ring wherever az[i] - az[i-1] < -pi; segments shorter than
// `min_segment` points are merged into the previous one. When the first ring starts late (no
// return straight ahead), the earlier-starting heads of the other rings first land at the tail
// of the ring above; each such tail is handed back to the ring below where its elevation says so.
// Invalid points (zero / non-finite) get -1.
std::vector<int> rings_from_azimuth_wraps(const std::vector<Eigen::Vector3f>& xyz, int min_segment = 10);

// Scanline per point from elevation clusters (row 0 = highest). With rows > 0, splits at the
// rows - 1 widest elevation gaps; else at every gap wider than 0.25 degrees. Invalid points get -1.
std::vector<int> rings_from_elevation(const std::vector<Eigen::Vector3f>& xyz, int rows = 0);

// Columns for a scanline with `median_points_per_ring` returns, when a sweep has too few returns
// to see its firing step (column_binning.hpp): the next power of two when it is within 25 % of
// the median, else the median rounded up to a multiple of 256.
int infer_columns(double median_points_per_ring);

}  // namespace form::io
