#pragma once
// PLY files: format ascii 1.0, binary_little_endian 1.0 and binary_big_endian 1.0. Reads the
// "vertex" element (x y z, optional ring/row/channel and time fields, see point_fields.hpp);
// elements before it are skipped, elements after it ignored.
#include <string>

#include "form_io/raw_cloud.hpp"

namespace form::io {

// Throws form::Error naming the file and the problem.
RawCloud read_ply(const std::string& path);

}  // namespace form::io
