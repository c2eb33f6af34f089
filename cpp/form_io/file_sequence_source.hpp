#pragma once
// A ScanSource over a sorted list of scan files (KITTI .bin, PCD, PLY), one scan per file.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "form_io/scan_source.hpp"

namespace form::io {

struct FileSequence {
  std::string kind;                // "KITTI folder", "PCD folder", ...
  std::string root;                // the path the user gave
  std::vector<std::string> files;  // in scan order
  std::function<RawCloud(const std::string&)> read;
  // Sweep-start stamps, one per file (times.txt); empty = from the point times, else index / rate.
  std::vector<double> stamps;
  std::vector<form::Pose> poses;  // reference poses, one per scan (may be fewer); empty = none
};

// Reads the first scan at once, so the description knows the grid and a bad first file fails
// early. Throws form::Error.
std::unique_ptr<ScanSource> make_file_sequence_source(FileSequence sequence, const SourceOptions& options);

}  // namespace form::io
