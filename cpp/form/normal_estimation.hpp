#pragma once
// Normals of planar features from the scan alone (Sec. III-A, Eq. (2)).
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>

#include "form/config.hpp"
#include "form/scan.hpp"

namespace form {

// Eq. (2): Sigma = sum (p - f)(p - f)^T over `count` neighbourhood points, centred on
// the feature f rather than on the mean. Returns the unit eigenvector of the smallest
// eigenvalue, flipped to face the sensor (n . f <= 0), or nothing when
//  - count < min_points, or
//  - the neighbourhood is not a surface patch. With eigenvalues l0 <= l1 <= l2 we
//    require l1 > 4 l0 (the in-plane spread along the second axis is at least twice
//    the out-of-plane spread, so the normal axis is well separated) and
//    l1 > 1e-4 l2 (the second in-plane extent is at least 1% of the first, so
//    collinear points, e.g. a pole or a wire, never yield a normal).
std::optional<Eigen::Vector3d> normal_from_scatter(const Eigen::Matrix3d& sigma, int count, int min_points,
                                                   const Eigen::Vector3d& f);

// The neighbourhood of the feature at (row, col), with N = neighbor_points:
//  - on its own row, the points +-1..+-N walking outwards while they are usable and
//    closer than `radius` to f (a walk stops at the first that is not);
//  - on each adjacent row (row - 1, row + 1), the nearest usable point q to f among
//    the columns col +- normal_search_columns (whole row if <= 0; clamped, no wrap)
//    with ||q - f|| < normal_adjacent_reach x radius (the authors have no gate here),
//    plus q's own row neighbours walked the same way but within `radius` of q.
// Fails when neither adjacent row gives a q, or as normal_from_scatter().
// `usable` is the full-scan mask (rows * cols) from compute_row_validity().
std::optional<Eigen::Vector3d> estimate_normal(const Scan& scan, std::span<const std::uint8_t> usable, int row,
                                               int col, const Config& config);

}  // namespace form
