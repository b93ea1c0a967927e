// Hysteresis on the tour's first viewpoint against two viewpoints taking turns: each is the
// cheaper first from where driving towards the other leads (a detour the roadmap takes from one
// side of a narrow gap and not from the other), so the robot drives back and forth between two
// spots until its time runs out. When the first viewpoint is about to change back to the one it
// replaced not long ago, the current one is kept first for lock_s (or until it is no longer a
// candidate: reached, abandoned or unreachable).
#pragma once

#include <cstdint>
#include <deque>
#include <span>
#include <utility>

#include "core/common/time.h"

namespace vantage::planning {

class FirstLock {
 public:
  explicit FirstLock(double lock_s) : lock_s_(lock_s) {}

  // `keys` identify this cycle's candidates (viewpoint positions), `proposed` is the index the
  // tour starts with. Returns the index to start with; *locked_now is set when a lock begins.
  int choose(TimeNs now, std::span<const std::int64_t> keys, int proposed,
             bool* locked_now = nullptr);

 private:
  double lock_s_;
  std::deque<std::pair<TimeNs, std::int64_t>> history_;  // (since, first viewpoint)
  std::int64_t lock_key_ = 0;
  TimeNs lock_until_ = -1;
};

}  // namespace vantage::planning
