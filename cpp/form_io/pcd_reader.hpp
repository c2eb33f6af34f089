#pragma once
// PCD files (v0.5 - v0.7): DATA ascii, binary and binary_compressed (LZF, fields stored one after
// another). Fields x y z, optional ring/row/channel and a time field (see point_fields.hpp).
// Organized files (HEIGHT > 1) keep their grid: rows = HEIGHT, cols = WIDTH.
#include <string>

#include "form_io/raw_cloud.hpp"

namespace form::io {

// Throws form::Error naming the file and the problem (bad header, truncated data, ...).
RawCloud read_pcd(const std::string& path);

}  // namespace form::io
