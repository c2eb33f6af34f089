// Trajectory writers (TUM, KITTI, evalio CSV), stamp formatting and evalio's metadata
// header. Readers are in trajectory_io.cpp.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "form/error.hpp"
#include "form_io/trajectory_io.hpp"

namespace form::io {
namespace {

std::string fixed(double value, int digits) {
  char buffer[512];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, digits);
  return std::string(buffer, result.ptr);
}

// Quaternion of a pose with w >= 0, so equal rotations print equally.
Eigen::Quaterniond quaternion(const form::Pose& pose) {
  Eigen::Quaterniond q(pose.linear());
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

std::string tum_fields(const StampedPose& p, char separator) {
  const Eigen::Vector3d t = p.pose.translation();
  const Eigen::Quaterniond q = quaternion(p.pose);
  const double values[7] = {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
  std::string line = format_stamp(p.stamp);
  for (double v : values) {
    line += separator;
    line += format_shortest(v);
  }
  return line;
}

std::string kitti_fields(const StampedPose& p) {
  const Eigen::Matrix3d R = p.pose.linear();
  const Eigen::Vector3d t = p.pose.translation();
  std::string line;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (!line.empty()) line += ' ';
      line += format_shortest(c < 3 ? R(r, c) : t(r));
    }
  }
  return line;
}

const char* const kCsvColumns = "# timestamp, x, y, z, qx, qy, qz, qw";

// evalio writes its YAML block with every line prefixed "# " and a trailing "# " line.
std::string csv_header(const std::vector<std::string>& metadata) {
  std::string header;
  for (const std::string& line : metadata) header += "# " + line + "\n";
  if (!metadata.empty()) header += "# \n";
  header += kCsvColumns;
  header += '\n';
  return header;
}

// YAML plain scalar when safe, else single-quoted (as yaml.safe_dump would).
std::string yaml_string(const std::string& s) {
  const bool plain =
      !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/' || c == '.' || c == '-';
      }) &&
      !std::isdigit(static_cast<unsigned char>(s.front())) && s.front() != '-' && s.front() != '.' &&
      s != "true" && s != "false" && s != "null" && s != "yes" && s != "no" && s != "on" && s != "off";
  if (plain) return s;
  std::string quoted = "'";
  for (char c : s) quoted += (c == '\'') ? std::string("''") : std::string(1, c);
  return quoted + "'";
}

std::string yaml_float(double value) {
  if (value < 0.0) return "null";
  std::string s = format_shortest(value);
  if (s.find('.') == std::string::npos) {
    const auto e = s.find('e');
    s.insert(e == std::string::npos ? s.size() : e, ".0");
  }
  return s;
}

}  // namespace

std::string format_shortest(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string format_stamp(double stamp) {
  if (!std::isfinite(stamp)) throw form::Error("cannot write a non-finite stamp");
  // Shortest fixed-notation text that reads back as `stamp`, then padded to ns.
  char buffer[512];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), stamp, std::chars_format::fixed);
  std::string text(buffer, result.ptr);
  auto dot = text.find('.');
  if (dot == std::string::npos) {
    text += '.';
    dot = text.size() - 1;
  }
  const std::size_t digits = text.size() - dot - 1;
  if (digits > 9) return fixed(stamp, 9);  // finer than a nanosecond: round
  return text + std::string(9 - digits, '0');
}

struct TrajectoryWriter::Impl {
  std::string path;
  TrajectoryFormat format;
  std::ofstream file;
};

TrajectoryWriter::TrajectoryWriter(const std::string& path, TrajectoryFormat format)
    : TrajectoryWriter(path, format, {}) {}

TrajectoryWriter::TrajectoryWriter(const std::string& path, TrajectoryFormat format,
                                   const std::vector<std::string>& csv_metadata)
    : impl_(new Impl{path, format, std::ofstream(path, std::ios::out | std::ios::trunc)}) {
  if (!impl_->file) {
    delete impl_;
    throw form::Error(path + ": cannot open for writing");
  }
  if (format == TrajectoryFormat::EvalioCsv) impl_->file << csv_header(csv_metadata);
  flush();
}

TrajectoryWriter::~TrajectoryWriter() { delete impl_; }

void TrajectoryWriter::write(const StampedPose& pose) {
  switch (impl_->format) {
    case TrajectoryFormat::Tum: impl_->file << tum_fields(pose, ' ') << '\n'; break;
    case TrajectoryFormat::EvalioCsv: impl_->file << tum_fields(pose, ',') << '\n'; break;
    case TrajectoryFormat::Kitti: impl_->file << kitti_fields(pose) << '\n'; break;
  }
  flush();
}

void TrajectoryWriter::flush() {
  impl_->file.flush();
  if (!impl_->file) throw form::Error(impl_->path + ": write failed");
}

void write_trajectory(const std::string& path, const Trajectory& trajectory, TrajectoryFormat format) {
  write_trajectory(path, trajectory, format, {});
}

void write_trajectory(const std::string& path, const Trajectory& trajectory, TrajectoryFormat format,
                      const std::vector<std::string>& csv_metadata) {
  TrajectoryWriter writer(path, format, csv_metadata);
  for (const StampedPose& pose : trajectory) writer.write(pose);
}

void write_kitti_times(const std::string& path, const Trajectory& trajectory) {
  std::ofstream file(path);
  if (!file) throw form::Error(path + ": cannot open for writing");
  for (const StampedPose& pose : trajectory) file << format_stamp(pose.stamp) << '\n';
  file.flush();
  if (!file) throw form::Error(path + ": write failed");
}

std::vector<std::string> evalio_ground_truth_metadata(const std::string& sequence) {
  return {"sequence: " + yaml_string(sequence), "type: ground_truth"};
}

std::vector<std::string> evalio_experiment_metadata(const EvalioExperiment& e) {
  std::vector<std::string> lines;
  lines.push_back("max_step_elapsed: " + yaml_float(e.max_step_elapsed));
  lines.push_back("name: " + yaml_string(e.name));
  lines.push_back("pipeline: " + yaml_string(e.pipeline));
  if (e.pipeline_params.empty()) {
    lines.push_back("pipeline_params: {}");
  } else {
    auto params = e.pipeline_params;
    std::sort(params.begin(), params.end());
    lines.push_back("pipeline_params:");
    for (const auto& [key, value] : params) lines.push_back("  " + key + ": " + value);
  }
  lines.push_back("pipeline_version: " + yaml_string(e.pipeline_version));
  lines.push_back("sequence: " + yaml_string(e.sequence));
  lines.push_back("sequence_length: " + std::to_string(e.sequence_length));
  lines.push_back("status: " + yaml_string(e.status));
  lines.push_back("total_elapsed: " + yaml_float(e.total_elapsed));
  lines.push_back("type: experiment");
  return lines;
}

void rewrite_csv_metadata(const std::string& path, const std::vector<std::string>& csv_metadata) {
  std::ifstream in(path);
  if (!in) throw form::Error(path + ": cannot open file");
  std::string body, line;
  bool in_header = true;
  while (std::getline(in, line)) {
    if (in_header && (line.empty() || line.front() == '#')) continue;
    in_header = false;
    body += line + "\n";
  }
  in.close();
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::out | std::ios::trunc);
    out << csv_header(csv_metadata) << body;
    out.flush();
    if (!out) throw form::Error(tmp + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace form::io
