#include "progress.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace form::cli {

Progress::Progress(std::string label, std::optional<size_t> total, bool quiet)
    : label_(std::move(label)),
      total_(total),
      quiet_(quiet),
      tty_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void Progress::update(size_t done, double hz) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (tty_) {
    if (now - last_draw_ < std::chrono::milliseconds(100) && !(total_ && done == *total_)) return;
    last_draw_ = now;
    std::string line;
    if (total_ && *total_ > 0) {
      const double frac = std::min(1.0, static_cast<double>(done) / static_cast<double>(*total_));
      const int width = 30, fill = static_cast<int>(frac * width);
      const double eta = done > 0 ? elapsed / static_cast<double>(done) * static_cast<double>(*total_ - done) : 0.0;
      line = fmt::format("{} [{}{}] {}/{} scans {:5.1f} Hz  ETA {:.0f}:{:02.0f}", label_, std::string(fill, '='),
                         std::string(width - fill, ' '), done, *total_, hz, std::floor(eta / 60), std::fmod(eta, 60));
    } else {
      line = fmt::format("{} {} scans {:5.1f} Hz  {:.0f} s", label_, done, hz, elapsed);
    }
    fmt::print(stderr, "\r{}\033[K", line);
    std::fflush(stderr);
  } else {
    const size_t step = total_ && *total_ >= 10 ? *total_ / 10 : 100;
    if (done >= last_plain_ + step) {
      last_plain_ = done;
      if (total_) fmt::print(stderr, "{}: {}/{} scans, {:.1f} Hz\n", label_, done, *total_, hz);
      else fmt::print(stderr, "{}: {} scans, {:.1f} Hz\n", label_, done, hz);
    }
  }
}

void Progress::finish() {
  if (!quiet_ && tty_) fmt::print(stderr, "\n");
}

}  // namespace form::cli
