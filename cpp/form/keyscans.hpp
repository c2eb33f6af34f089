#pragma once
// Sec. III-C keyscan management: which window scans stay (recent scans, keyscans) and
// which are marginalized. Pure bookkeeping on match counts, so it is testable alone.
#include <deque>
#include <functional>
#include <vector>

#include "form/config.hpp"

namespace form {

class KeyscanManager {
 public:
  explicit KeyscanManager(const Config& config);

  // Number of matches from scan `from` (the query) to scan `to`, and keypoints of a scan.
  using MatchCount = std::function<int(int from, int to)>;
  using KeypointCount = std::function<int(int scan)>;

  // Adds the newest scan and returns the scans to marginalize, in increasing id order.
  // `max_keyscans` > 0 lowers N_key for this step (the time budget's last lever).
  std::vector<int> step(int scan, const MatchCount& matches, const KeypointCount& keypoints, int max_keyscans = 0);

  const std::deque<int>& recent() const { return recent_; }
  std::vector<int> keyscans() const;
  bool is_keyscan(int scan) const;

 private:
  struct Keyscan {
    int scan;
    int unused_steps;
  };
  int connections_from_recent(int scan, const MatchCount& matches) const;

  int max_recent_;
  int max_keyscans_;
  int max_unused_;
  double ratio_;
  std::deque<int> recent_;
  std::vector<Keyscan> keyscans_;  // oldest first
};

}  // namespace form
