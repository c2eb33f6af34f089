#pragma once
// Shared by the libFuzzer targets: the input goes to a per-process temporary file (the readers
// take paths), and a reader may only answer with frames or a form::Error. Any other exception,
// a crash, a sanitizer report, a leak or a huge allocation is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "form/error.hpp"
#include "form_io/scan_source.hpp"

namespace form_fuzz {

// Writes the input to /tmp/form_fuzz_<pid>_<name> and returns that path.
inline std::string write_input(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("form_fuzz_" + std::to_string(::getpid()) + "_" + name)).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

// Pulls up to `max_frames` frames from a source and touches every cell, so that bad grids show
// up under the sanitizers.
inline void drain(form::io::ScanSource& source, int max_frames = 16) {
  (void)source.description();
  (void)source.size_hint();
  for (int i = 0; i < max_frames; ++i) {
    auto frame = source.next();
    if (!frame) return;
    const form::Scan& scan = frame->scan;
    volatile float sum = 0.0f;
    for (int k = 0; k < scan.size(); ++k) {
      if (scan.valid[static_cast<std::size_t>(k)]) sum = sum + scan.points[static_cast<std::size_t>(k)].x();
    }
    if (scan.has_times()) sum = sum + scan.times.back();
  }
}

// open_source(path, options) then drain(); false when a form::Error rejected the input.
inline bool open_and_drain(const std::string& path, const form::io::SourceOptions& options) {
  try {
    auto source = form::io::open_source(path, options);
    drain(*source);
    return true;
  } catch (const form::Error&) {
    return false;  // the only acceptable way to reject an input
  }
}

// The input saved as `name`, opened with `format` forced.
inline bool run_source(const std::uint8_t* data, std::size_t size, const std::string& name, const std::string& format) {
  form::io::SourceOptions options;
  options.format = format;
  return open_and_drain(write_input(data, size, name), options);
}

}  // namespace form_fuzz
