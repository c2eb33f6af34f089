#pragma once
// Rows of a decoded sweep, the "Rows" rules of organize.hpp: from the ring field, an organized
// buffer, the beam table, or recovered from the storage order and the elevations.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "form_io/raw_cloud.hpp"

namespace form::io {

// Row of every point (row 0 the top scanline; -1 where none) into `row`, and the row count.
// `keep` marks the points the grid will hold; `rows_option` > 0 fixes the count. Throws
// form::Error naming cloud.origin on inconsistent input (a ring beyond the rows, ...).
int assign_rows(const RawCloud& cloud, const std::vector<std::uint8_t>& keep, int rows_option, std::vector<int>& row);

// Azimuth of each kept point (0 for the others).
std::vector<double> azimuths(const std::vector<Eigen::Vector3f>& xyz, const std::vector<std::uint8_t>& keep);

// The kept points of each of `rows` rows.
std::vector<std::vector<size_t>> rows_to_lists(const std::vector<int>& row, const std::vector<std::uint8_t>& keep, int rows);

// Throws form::Error "ORIGIN: problem" (or "point cloud: problem" without an origin).
[[noreturn]] void fail(const RawCloud& cloud, const std::string& problem);

}  // namespace form::io
