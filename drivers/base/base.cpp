// Velocity limiting before a base sees a command.
#include "drivers/base/base.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vantage::base {

std::string VelocityLimits::validate() const {
  for (double v : {max_forward_mps, max_backward_mps, max_yaw_rate_radps, max_accel_mps2,
                   max_yaw_accel_radps2, stale_after_s, max_lateral_mps, max_lateral_accel_mps2}) {
    if (!std::isfinite(v) || v < 0) return "velocity limits must be finite and non-negative";
  }
  if (max_accel_mps2 <= 0) return "max_accel_mps2: must be positive";
  if (max_yaw_accel_radps2 <= 0) return "max_yaw_accel_radps2: must be positive";
  if (max_lateral_accel_mps2 <= 0) return "max_lateral_accel_mps2: must be positive";
  return "";
}

LimitedBase::LimitedBase(BaseInterface& inner, const VelocityLimits& limits)
    : inner_(inner), limits_(limits) {
  const std::string problem = limits_.validate();
  if (!problem.empty()) throw std::invalid_argument("base limits: " + problem);
}

VelocityCommand LimitedBase::limit(const VelocityCommand& cmd) const {
  VelocityCommand out = cmd;
  if (!std::isfinite(out.v_mps) || !std::isfinite(out.w_radps) || !std::isfinite(out.vy_mps)) {
    out.v_mps = 0;
    out.w_radps = 0;
    out.vy_mps = 0;
  }
  out.v_mps = std::clamp(out.v_mps, -limits_.max_backward_mps, limits_.max_forward_mps);
  out.w_radps = std::clamp(out.w_radps, -limits_.max_yaw_rate_radps, limits_.max_yaw_rate_radps);
  out.vy_mps = std::clamp(out.vy_mps, -limits_.max_lateral_mps, limits_.max_lateral_mps);
  if (have_last_) {
    double dt = toSec(cmd.stamp - last_.stamp);
    if (dt < 0) dt = 0;
    // A base that has been silent longer than the hold time has stopped by itself.
    const bool stale = dt > limits_.stale_after_s;
    const double v0 = stale ? 0.0 : last_.v_mps, w0 = stale ? 0.0 : last_.w_radps;
    const double vy0 = stale ? 0.0 : last_.vy_mps;
    const double span = stale ? limits_.stale_after_s : dt;
    const double dv = limits_.max_accel_mps2 * span;
    const double dw = limits_.max_yaw_accel_radps2 * span;
    const double dvy = limits_.max_lateral_accel_mps2 * span;
    out.v_mps = std::clamp(out.v_mps, v0 - dv, v0 + dv);
    out.w_radps = std::clamp(out.w_radps, w0 - dw, w0 + dw);
    out.vy_mps = std::clamp(out.vy_mps, vy0 - dvy, vy0 + dvy);
  } else {
    // First command: from standstill, allow one nominal 10 Hz step of acceleration.
    const double dv = limits_.max_accel_mps2 * 0.1, dw = limits_.max_yaw_accel_radps2 * 0.1;
    const double dvy = limits_.max_lateral_accel_mps2 * 0.1;
    out.v_mps = std::clamp(out.v_mps, -dv, dv);
    out.w_radps = std::clamp(out.w_radps, -dw, dw);
    out.vy_mps = std::clamp(out.vy_mps, -dvy, dvy);
  }
  return out;
}

bool LimitedBase::send(const VelocityCommand& cmd) {
  const bool finite =
      std::isfinite(cmd.v_mps) && std::isfinite(cmd.w_radps) && std::isfinite(cmd.vy_mps);
  if (!finite) ++counters_.not_finite;
  if (have_last_ && cmd.stamp < last_.stamp) ++counters_.time_backwards;
  if (finite && (cmd.v_mps > limits_.max_forward_mps || cmd.v_mps < -limits_.max_backward_mps ||
                 std::abs(cmd.w_radps) > limits_.max_yaw_rate_radps ||
                 std::abs(cmd.vy_mps) > limits_.max_lateral_mps))
    ++counters_.speed_limited;
  const VelocityCommand out = limit(cmd);
  // Acceleration limiting changed it beyond what the speed limits alone would have.
  VelocityCommand speed_only = cmd;
  if (!finite) speed_only.v_mps = speed_only.w_radps = speed_only.vy_mps = 0;
  speed_only.v_mps =
      std::clamp(speed_only.v_mps, -limits_.max_backward_mps, limits_.max_forward_mps);
  speed_only.w_radps =
      std::clamp(speed_only.w_radps, -limits_.max_yaw_rate_radps, limits_.max_yaw_rate_radps);
  speed_only.vy_mps =
      std::clamp(speed_only.vy_mps, -limits_.max_lateral_mps, limits_.max_lateral_mps);
  if (out.v_mps != speed_only.v_mps || out.w_radps != speed_only.w_radps ||
      out.vy_mps != speed_only.vy_mps)
    ++counters_.accel_limited;

  VelocityCommand sent = out;
  if (have_last_ && sent.stamp < last_.stamp) sent.stamp = last_.stamp;
  const bool ok = inner_.send(sent);
  if (ok) {
    ++counters_.sent;
    last_ = sent;
    have_last_ = true;
  } else {
    ++counters_.send_failed;
  }
  return ok;
}

bool LimitedBase::emergencyStop(TimeNs stamp) {
  VelocityCommand stop;
  stop.stamp = have_last_ ? std::max(stamp, last_.stamp) : stamp;
  const bool ok = inner_.send(stop);
  if (ok) {
    ++counters_.sent;
    last_ = stop;
    have_last_ = true;
  } else {
    ++counters_.send_failed;
  }
  return ok;
}

}  // namespace vantage::base
