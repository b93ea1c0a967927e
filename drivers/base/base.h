// Velocity commands out: to the simulator or to DDS geometry_msgs/Twist on rt/cmd_vel (a Spot
// ROS 2 driver's input). Limits are applied here, before anything reaches a base.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "core/common/config_fields.h"
#include "core/sensors/odometry.h"

namespace vantage::base {

class BaseInterface {
 public:
  virtual ~BaseInterface() = default;
  // Returns false when the transport could not take the command (counted by the caller).
  virtual bool send(const VelocityCommand& cmd) = 0;
  virtual std::string describe() const = 0;
};

struct VelocityLimits {
  double max_forward_mps = 1.0;
  double max_backward_mps = 0.5;  // backward recovery drives in reverse
  double max_yaw_rate_radps = 0.6;
  double max_accel_mps2 = 1.0;        // |Δv| / Δt
  double max_yaw_accel_radps2 = 2.0;  // |Δω| / Δt
  double stale_after_s = 0.5;         // a command older than this (no new one) is replaced by stop
  double max_lateral_mps = 0.0;       // sideways (a legged base); 0: never sent sideways speed
  double max_lateral_accel_mps2 = 0.5;

  template <class V>
  void visit(V& v) {
    v.field("max_forward_mps", max_forward_mps, "forward speed limit", cfg::Range{0, 5}, "m/s");
    v.field("max_backward_mps", max_backward_mps, "reverse speed limit", cfg::Range{0, 5}, "m/s");
    v.field("max_yaw_rate_radps", max_yaw_rate_radps, "yaw rate limit", cfg::Range{0, 5}, "rad/s");
    v.field("max_accel_mps2", max_accel_mps2, "linear acceleration limit", cfg::Range{0.01, 20},
            "m/s^2");
    v.field("max_yaw_accel_radps2", max_yaw_accel_radps2, "yaw acceleration limit",
            cfg::Range{0.01, 50}, "rad/s^2");
    v.field("stale_after_s", stale_after_s, "hold time of a command before stopping",
            cfg::Range{0.01, 10}, "s");
    v.field("max_lateral_mps", max_lateral_mps, "sideways speed limit (0: none sent)",
            cfg::Range{0, 5}, "m/s");
    v.field("max_lateral_accel_mps2", max_lateral_accel_mps2, "sideways acceleration limit",
            cfg::Range{0.01, 20}, "m/s^2");
  }
  std::string validate() const;
};

struct BaseCounters {
  std::uint64_t sent = 0;
  std::uint64_t send_failed = 0;
  std::uint64_t not_finite = 0;      // NaN/Inf command replaced by a stop
  std::uint64_t speed_limited = 0;   // clamped to a speed limit
  std::uint64_t accel_limited = 0;   // clamped to an acceleration limit
  std::uint64_t time_backwards = 0;  // stamp older than the last command: treated as Δt = 0
};

// The only way commands reach a base: NaN/Inf → stop, then speed limits, then acceleration
// limits against the last command actually sent. Ordinary stops are rate-limited too (a legged
// base must not be jerked); emergencyStop() is not.
class LimitedBase final : public BaseInterface {
 public:
  LimitedBase(BaseInterface& inner, const VelocityLimits& limits);
  bool send(const VelocityCommand& cmd) override;
  // Zero velocity now, without acceleration limiting (the safety task's stop).
  bool emergencyStop(TimeNs stamp);
  std::string describe() const override { return "limited:" + inner_.describe(); }

  // What send() would pass on for `cmd` (pure; no state change).
  VelocityCommand limit(const VelocityCommand& cmd) const;
  const VelocityCommand& last() const { return last_; }
  const BaseCounters& counters() const { return counters_; }

 private:
  BaseInterface& inner_;
  VelocityLimits limits_;
  VelocityCommand last_;
  bool have_last_ = false;
  BaseCounters counters_;
};

}  // namespace vantage::base
