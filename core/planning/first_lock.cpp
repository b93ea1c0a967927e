#include "core/planning/first_lock.h"

namespace vantage::planning {

int FirstLock::choose(TimeNs now, std::span<const std::int64_t> keys, int proposed,
                      bool* locked_now) {
  if (locked_now) *locked_now = false;
  const int n = static_cast<int>(keys.size());
  if (!(lock_s_ > 0.0) || proposed < 0 || proposed >= n) return proposed;
  const auto indexOf = [&](std::int64_t key) {
    for (int k = 0; k < n; ++k) {
      if (keys[static_cast<std::size_t>(k)] == key) return k;
    }
    return -1;
  };
  int first = proposed;
  if (lock_until_ >= 0 && lock_until_ <= now) {
    // A lock that ran out starts afresh: the tour's choice stands until turns are taken again.
    lock_until_ = -1;
    history_.clear();
  }
  const int locked = lock_until_ > now ? indexOf(lock_key_) : -1;
  if (locked >= 0) {
    first = locked;
  } else if (!history_.empty() && history_.back().second != keys[static_cast<std::size_t>(first)]) {
    // Changing from the previous first back to the one it replaced within 2·lock_s?
    const std::int64_t prev = history_.back().second;
    const int prev_index = indexOf(prev);
    std::int64_t before = prev;
    for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
      if (now - it->first > fromSec(2.0 * lock_s_)) break;
      if (it->second == prev) continue;
      before = it->second;
      break;
    }
    if (prev_index >= 0 && before == keys[static_cast<std::size_t>(first)]) {
      first = prev_index;
      lock_key_ = prev;
      lock_until_ = now + fromSec(lock_s_);
      if (locked_now) *locked_now = true;
    }
  }
  const std::int64_t key = keys[static_cast<std::size_t>(first)];
  if (history_.empty() || history_.back().second != key) history_.push_back({now, key});
  while (history_.size() > 32) history_.pop_front();
  return first;
}

}  // namespace vantage::planning
