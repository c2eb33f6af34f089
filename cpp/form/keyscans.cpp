#include "form/keyscans.hpp"

#include <algorithm>

namespace form {

KeyscanManager::KeyscanManager(const Config& c)
    : max_recent_(c.max_num_recent_scans),
      max_keyscans_(c.max_num_keyscans),
      max_unused_(c.max_steps_unused_keyscan),
      ratio_(c.keyscan_match_ratio) {}

int KeyscanManager::connections_from_recent(int scan, const MatchCount& matches) const {
  int total = 0;
  for (int r : recent_) {
    if (r != scan) total += matches(r, scan);
  }
  return total;
}

std::vector<int> KeyscanManager::step(int scan, const MatchCount& matches, const KeypointCount& keypoints,
                                      int max_keyscans) {
  std::vector<int> out;
  if (keyscans_.empty() && recent_.empty()) {
    keyscans_.push_back({scan, 0});  // the first scan anchors the map
    return out;
  }
  recent_.push_back(scan);
  if (static_cast<int>(recent_.size()) > max_recent_) {
    const int oldest = recent_.front();
    recent_.pop_front();
    // Eq. (5): matches the remaining recent scans made to it, per recent scan and keypoint.
    const int kp = std::max(1, keypoints(oldest));
    const double score = static_cast<double>(connections_from_recent(oldest, matches)) /
                         (static_cast<double>(recent_.size()) * static_cast<double>(kp));
    if (score > ratio_) {
      keyscans_.push_back({oldest, 0});
    } else {
      out.push_back(oldest);
    }
  }
  // Keyscans no recent scan has matched for more than N_marg steps leave.
  std::vector<Keyscan> kept;
  for (Keyscan k : keyscans_) {
    k.unused_steps = connections_from_recent(k.scan, matches) > 0 ? 0 : k.unused_steps + 1;
    if (k.unused_steps > max_unused_) out.push_back(k.scan);
    else kept.push_back(k);
  }
  keyscans_.swap(kept);
  const int cap = max_keyscans > 0 ? std::min(max_keyscans, max_keyscans_) : max_keyscans_;
  while (static_cast<int>(keyscans_.size()) > cap) {
    out.push_back(keyscans_.front().scan);
    keyscans_.erase(keyscans_.begin());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<int> KeyscanManager::keyscans() const {
  std::vector<int> ids;
  for (const Keyscan& k : keyscans_) ids.push_back(k.scan);
  return ids;
}

bool KeyscanManager::is_keyscan(int scan) const {
  return std::any_of(keyscans_.begin(), keyscans_.end(), [&](const Keyscan& k) { return k.scan == scan; });
}

}  // namespace form
