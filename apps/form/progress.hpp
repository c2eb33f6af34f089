#pragma once
// Progress on stderr: a live bar on a terminal, a plain line every ~10 % otherwise.
#include <chrono>
#include <optional>
#include <string>

namespace form::cli {

class Progress {
 public:
  Progress(std::string label, std::optional<size_t> total, bool quiet);
  // `hz` is the processing rate excluding I/O.
  void update(size_t done, double hz);
  void finish();

 private:
  std::string label_;
  std::optional<size_t> total_;
  bool quiet_;
  bool tty_;
  size_t last_plain_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace form::cli
