#pragma once
// Scan sources backed by robotics bag files (implemented by the bag readers).
#include <memory>
#include <string>

#include "form_io/scan_source.hpp"

namespace form::io {

std::unique_ptr<ScanSource> open_rosbag_source(const std::string& path, const SourceOptions& options);
std::unique_ptr<ScanSource> open_ros2_source(const std::string& path, const SourceOptions& options);
std::unique_ptr<ScanSource> open_mcap_source(const std::string& path, const SourceOptions& options);

}  // namespace form::io
