#pragma once
// A robot that stays in one place while the mission explores: wedged where no motion is clear
// (the safety task's escapes undoing each other), or held for good by a sensor that never comes
// back. The status task fails the mission then, with the maps so far written, rather than let
// it spend the rest of max_mission_time_s there.

#include "core/common/time.h"
#include "core/geometry/types.h"

namespace vantage {

class StuckWatch {
 public:
  // timeout_s <= 0: never stuck.
  StuckWatch(double timeout_s, double radius_m)
      : timeout_(timeout_s > 0.0 ? fromSec(timeout_s) : -1), radius_m_(radius_m) {}

  // The robot's position at t. True once it has stayed within radius_m of the place where it
  // last arrived (the first position more than radius_m from the one before) for timeout_s.
  bool update(TimeNs t, const Vec2& p) {
    if (since_ < 0 || (p - anchor_).norm() > radius_m_) {
      anchor_ = p;
      since_ = t;
    }
    return timeout_ > 0 && t - since_ >= timeout_;
  }

  const Vec2& anchor() const { return anchor_; }

 private:
  TimeNs timeout_;
  double radius_m_;
  Vec2 anchor_ = Vec2::Zero();
  TimeNs since_ = -1;
};

}  // namespace vantage
