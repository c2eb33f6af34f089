// Trajectory readers (TUM, KITTI, evalio CSV) and format detection. Writers are in
// trajectory_writer.cpp.
#include "form_io/trajectory_io.hpp"

#include <Eigen/SVD>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "form/error.hpp"

namespace form::io {
namespace {

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

[[noreturn]] void fail_at(const std::string& path, std::size_t line, const std::string& what) {
  throw form::Error(path + ":" + std::to_string(line) + ": " + what);
}

// Whole-token number parse; rejects trailing junk, NaN and infinities.
bool parse_number(std::string_view token, double& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  return ec == std::errc() && end == token.data() + token.size() && std::isfinite(out);
}

std::vector<std::string_view> split_whitespace(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    tokens.push_back(trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return tokens;
}

// A data line with its 1-based line number.
struct Line {
  std::size_t number;
  std::string text;
};

std::vector<Line> read_data_lines(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw form::Error(path + ": cannot open file");
  std::vector<Line> lines;
  std::string raw;
  std::size_t number = 0;
  while (std::getline(file, raw)) {
    ++number;
    const std::string_view text = trim(raw);
    if (text.empty() || text.front() == '#') continue;
    lines.push_back({number, std::string(text)});
  }
  if (file.bad()) throw form::Error(path + ": read error");
  return lines;
}

std::vector<double> parse_numbers(const std::string& path, const Line& line,
                                  const std::vector<std::string_view>& tokens, std::size_t expected) {
  if (tokens.size() != expected) {
    fail_at(path, line.number,
            "expected " + std::to_string(expected) + " numbers, got " + std::to_string(tokens.size()));
  }
  std::vector<double> values(expected);
  for (std::size_t i = 0; i < expected; ++i) {
    if (!parse_number(tokens[i], values[i])) {
      fail_at(path, line.number, "field " + std::to_string(i + 1) + " is not a number: '" +
                                     std::string(tokens[i]) + "'");
    }
  }
  return values;
}

// [stamp, x, y, z, qx, qy, qz, qw] -> StampedPose, normalizing the quaternion.
StampedPose tum_pose(const std::string& path, const Line& line, const std::vector<double>& v) {
  Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
  const double norm = q.norm();
  if (norm < 1e-9) fail_at(path, line.number, "zero quaternion");
  q.coeffs() /= norm;
  StampedPose out;
  out.stamp = v[0];
  out.pose = form::Pose::Identity();
  out.pose.linear() = q.toRotationMatrix();
  out.pose.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
  return out;
}

// Row-major 3x4 [R|t]; R is projected onto SO(3) since files print few digits.
form::Pose kitti_pose(const std::string& path, const Line& line, const std::vector<double>& v) {
  Eigen::Matrix3d R;
  R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
  const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality > 1e-2 || R.determinant() <= 0.0) {
    fail_at(path, line.number, "the 3x3 block is not a rotation matrix");
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  form::Pose pose = form::Pose::Identity();
  pose.linear() = svd.matrixU() * svd.matrixV().transpose();
  pose.translation() = Eigen::Vector3d(v[3], v[7], v[11]);
  return pose;
}

void check_increasing(const std::string& path, const std::vector<Line>& lines, const Trajectory& t) {
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i].stamp > t[i - 1].stamp)) {
      fail_at(path, lines[i].number,
              "stamp " + format_stamp(t[i].stamp) + " does not increase (previous " +
                  format_stamp(t[i - 1].stamp) + ")");
    }
  }
}

Trajectory read_tum_or_csv(const std::string& path, bool csv) {
  const std::vector<Line> lines = read_data_lines(path);
  Trajectory trajectory;
  trajectory.reserve(lines.size());
  for (const Line& line : lines) {
    const auto tokens = csv ? split_commas(line.text) : split_whitespace(line.text);
    trajectory.push_back(tum_pose(path, line, parse_numbers(path, line, tokens, 8)));
  }
  check_increasing(path, lines, trajectory);
  return trajectory;
}

std::vector<double> read_times(const std::string& path) {
  std::vector<double> times;
  for (const Line& line : read_data_lines(path)) {
    times.push_back(parse_numbers(path, line, split_whitespace(line.text), 1)[0]);
  }
  return times;
}

Trajectory read_kitti(const std::string& path, const std::string& times_path) {
  const std::vector<Line> lines = read_data_lines(path);
  Trajectory trajectory;
  trajectory.reserve(lines.size());
  for (const Line& line : lines) {
    const auto values = parse_numbers(path, line, split_whitespace(line.text), 12);
    trajectory.push_back({0.1 * static_cast<double>(trajectory.size()), kitti_pose(path, line, values)});
  }

  std::string times_file = times_path;
  if (times_file.empty()) {
    const auto beside = std::filesystem::path(path).parent_path() / "times.txt";
    if (std::filesystem::exists(beside)) times_file = beside.string();
  }
  if (!times_file.empty()) {
    const std::vector<double> times = read_times(times_file);
    if (times.size() != trajectory.size()) {
      throw form::Error(times_file + ": " + std::to_string(times.size()) + " times for " +
                        std::to_string(trajectory.size()) + " poses in " + path);
    }
    for (std::size_t i = 0; i < times.size(); ++i) trajectory[i].stamp = times[i];
    for (std::size_t i = 1; i < times.size(); ++i) {
      if (!(times[i] > times[i - 1])) {
        throw form::Error(times_file + ": time " + std::to_string(i + 1) + " does not increase");
      }
    }
  }
  return trajectory;
}

}  // namespace

TrajectoryFormat parse_trajectory_format(const std::string& name) {
  if (name == "tum") return TrajectoryFormat::Tum;
  if (name == "kitti") return TrajectoryFormat::Kitti;
  if (name == "csv" || name == "evalio") return TrajectoryFormat::EvalioCsv;
  throw form::Error("unknown trajectory format '" + name + "' (expected tum, kitti or csv)");
}

std::string to_string(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::Tum: return "tum";
    case TrajectoryFormat::Kitti: return "kitti";
    case TrajectoryFormat::EvalioCsv: return "csv";
  }
  return "?";
}

TrajectoryFormat detect_trajectory_format(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw form::Error(path + ": cannot open file");
  std::string raw;
  bool csv_header = false;
  while (std::getline(file, raw)) {
    const std::string_view text = trim(raw);
    if (text.empty()) continue;
    if (text.front() == '#') {
      csv_header = csv_header || text.find("timestamp,") != std::string_view::npos;
      continue;
    }
    if (text.find(',') != std::string_view::npos) return TrajectoryFormat::EvalioCsv;
    const std::size_t fields = split_whitespace(text).size();
    if (fields == 8) return TrajectoryFormat::Tum;
    if (fields == 12) return TrajectoryFormat::Kitti;
    throw form::Error(path + ": cannot tell the trajectory format: first data line has " +
                      std::to_string(fields) +
                      " fields (expected 8 for TUM, 12 for KITTI, or commas for evalio CSV)");
  }
  if (csv_header) return TrajectoryFormat::EvalioCsv;
  throw form::Error(path + ": no poses in file");
}

Trajectory read_trajectory(const std::string& path) {
  return read_trajectory(path, detect_trajectory_format(path));
}

Trajectory read_trajectory(const std::string& path, TrajectoryFormat format,
                           const std::string& kitti_times_path) {
  switch (format) {
    case TrajectoryFormat::Tum: return read_tum_or_csv(path, false);
    case TrajectoryFormat::EvalioCsv: return read_tum_or_csv(path, true);
    case TrajectoryFormat::Kitti: return read_kitti(path, kitti_times_path);
  }
  throw form::Error(path + ": unknown trajectory format");
}

std::vector<std::pair<std::string, std::string>> read_csv_metadata(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw form::Error(path + ": cannot open file");
  std::vector<std::pair<std::string, std::string>> entries;
  std::string raw;
  while (std::getline(file, raw)) {
    std::string_view text = trim(raw);
    if (text.empty()) continue;
    if (text.front() != '#') break;  // metadata only precedes the rows
    text.remove_prefix(1);
    if (!text.empty() && text.front() == ' ') text.remove_prefix(1);
    if (text.empty() || text.front() == ' ' || text.front() == '-') continue;  // nested YAML
    if (text.starts_with("timestamp,")) continue;
    const auto colon = text.find(':');
    if (colon == std::string_view::npos) continue;
    std::string value(trim(text.substr(colon + 1)));
    if (value.size() >= 2 && (value.front() == '\'' || value.front() == '"') && value.back() == value.front()) {
      value = value.substr(1, value.size() - 2);
    }
    entries.emplace_back(std::string(trim(text.substr(0, colon))), value);
  }
  return entries;
}

double parse_stamp(std::string_view text) {
  double stamp = 0.0;
  if (!parse_number(trim(text), stamp)) throw form::Error("bad stamp '" + std::string(text) + "'");
  return stamp;
}

}  // namespace form::io
