#pragma once
// Ouster packet captures with their sensor metadata JSON (see ouster_metadata.hpp): legacy
// packets and the RNG19_RFL8_SIG16_NIR16 (single), RNG19_RFL8_SIG16_NIR16_DUAL and
// RNG15_RFL8_NIR8 (low bandwidth) profiles. A frame is one frame_id; pixels are destaggered with
// pixel_shift_by_row so columns align, and converted to xyz in the sensor frame.
#include <memory>
#include <string>

#include "form_io/scan_source.hpp"

namespace form::io {

// Metadata from options.metadata, else the .json beside the capture whose name shares the
// longest prefix with it. Throws form::Error naming the file.
std::unique_ptr<ScanSource> open_ouster_pcap(const std::string& path, const SourceOptions& options);

// The metadata file open_ouster_pcap would pick for `pcap_path` ("" if none).
std::string find_ouster_metadata(const std::string& pcap_path);

}  // namespace form::io
