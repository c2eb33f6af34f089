#pragma once
// Velodyne packet captures (VLP-16, VLP-16 Hi-Res, VLP-32C, HDL-32E, HDL-64E). The model comes
// from the factory byte, checked against the packet timing; strongest or last return
// (SourceOptions::last_return picks the last one in dual mode). Rotations are split where the
// firing azimuth wraps past 0; partial rotations (under half a turn) at the ends are skipped.
// Rows are the lasers sorted by nominal elevation (top first); columns are azimuth bins of the
// firing angle (cols from the option, else from the firing rate: VLP-16 @ 20 Hz -> 1024);
// per-point times from the block timing; frame stamp = capture time of the first firing.
#include <memory>
#include <string>

#include "form_io/scan_source.hpp"

namespace form::io {

// Throws form::Error naming the file on an unreadable capture or a corrupt data packet.
std::unique_ptr<ScanSource> open_velodyne_pcap(const std::string& path, const SourceOptions& options);

}  // namespace form::io
