#include "form_io/covariance_io.hpp"

#include <charconv>
#include <sstream>

#include "form/error.hpp"
#include "form_io/trajectory_io.hpp"

namespace form::io {
namespace {

std::string header() {
  std::string h = "stamp";
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) {
      h += ",c";
      h += static_cast<char>('0' + r);
      h += static_cast<char>('0' + c);
    }
  return h;
}

}  // namespace

CovarianceWriter::CovarianceWriter(const std::string& path) : path_(path), file_(path) {
  if (!file_) throw Error(path + ": cannot write");
  file_ << header() << '\n' << std::flush;
}

void CovarianceWriter::write(double stamp, const Matrix6d& P) {
  std::string line = format_stamp(stamp);
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) {
      line += ',';
      line += format_shortest(P(r, c));
    }
  file_ << line << '\n' << std::flush;
  if (!file_) throw Error(path_ + ": write failed");
}

std::vector<StampedCovariance> read_covariances(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot read");
  std::string line;
  if (!std::getline(in, line) || line != header()) throw Error(path + ": not a covariance file (bad header)");
  std::vector<StampedCovariance> out;
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      double x = 0;
      const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), x);
      if (r.ec != std::errc() || r.ptr != cell.data() + cell.size())
        throw Error(path + ":" + std::to_string(number) + ": not a number: '" + cell + "'");
      v.push_back(x);
    }
    if (v.size() != 22) throw Error(path + ":" + std::to_string(number) + ": expected 22 values, got " + std::to_string(v.size()));
    StampedCovariance s;
    s.stamp = v[0];
    size_t i = 1;
    for (int r = 0; r < 6; ++r)
      for (int c = r; c < 6; ++c) s.covariance(r, c) = s.covariance(c, r) = v[i++];
    out.push_back(s);
  }
  return out;
}

}  // namespace form::io
