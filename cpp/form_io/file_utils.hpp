#pragma once
// Small filesystem helpers shared by the readers.
#include <cstdint>
#include <string>
#include <vector>

namespace form::io {

// Whole file as bytes. Throws form::Error naming the file when it cannot be read.
std::vector<std::uint8_t> read_file_bytes(const std::string& path);

// Files directly in `folder` whose extension (lower case, with the dot) is `extension`,
// in natural order ("2.pcd" before "10.pcd"). Throws form::Error when the folder is unreadable.
std::vector<std::string> list_files(const std::string& folder, const std::string& extension);

// Natural ("human") order of two names: digit runs compare by value.
bool natural_less(const std::string& a, const std::string& b);

// Lower-case extension with the dot (".pcd"), or "" when there is none.
std::string lower_extension(const std::string& path);

// One number per non-empty line (e.g. KITTI times.txt). Throws form::Error naming file and line.
std::vector<double> read_number_column(const std::string& path);

}  // namespace form::io
