#include "tools/sim/robot.h"

#include <algorithm>
#include <cmath>

#include "tools/sim/random.h"

namespace vantage::sim {

RobotSim::RobotSim(const World& world, const RobotProfile& profile, const Pose2& start,
                   double physics_rate_hz, const OdometryNoiseConfig& noise, std::uint64_t seed)
    : world_(world),
      profile_(profile),
      dt_ns_(std::max<DurationNs>(1, static_cast<DurationNs>(std::llround(1e9 / physics_rate_hz)))),
      noise_(noise),
      seed_(seed),
      pose_(start) {
  history_.push(0, T_W_B());
}

OrientedBox RobotSim::bodyBox(const Pose2& p) const {
  OrientedBox b;
  const double z0 = profile_.ground_clearance_m, z1 = profile_.height_m;
  b.W_center = Vec3(p.x, p.y, 0.5 * (z0 + z1));
  b.R_W_box = Eigen::AngleAxisd(p.yaw, Vec3::UnitZ()).toRotationMatrix();
  b.half = Vec3(0.5 * profile_.length_m, 0.5 * profile_.width_m, 0.5 * (z1 - z0));
  return b;
}

std::optional<Contact> RobotSim::contactAt(const Pose2& p) const {
  return findContact(world_, bodyBox(p));
}

void RobotSim::step(TimeNs t, const VelocityCommand& cmd) {
  const double dt = toSec(dt_ns_);
  const double v_max = profile_.linear_speed_max_mps, w_max = profile_.angular_speed_max_radps;
  const double v_cmd = std::clamp(cmd.v_mps, -v_max, v_max);
  const double w_cmd = std::clamp(cmd.w_radps, -w_max, w_max);
  const double vy_max = profile_.lateral_speed_max_mps;
  const double vy_cmd = vy_max > 0.0 ? std::clamp(cmd.vy_mps, -vy_max, vy_max) : 0.0;
  while (t_ + dt_ns_ <= t) {
    // Acceleration-limited velocities, then one unicycle step (midpoint heading).
    // Slowing down may use the (stronger) braking deceleration.
    const bool braking = std::abs(v_cmd) < std::abs(v_) && v_cmd * v_ >= 0.0;
    const double dv = (braking ? std::max(profile_.linear_accel_mps2, profile_.linear_decel_mps2)
                               : profile_.linear_accel_mps2) *
                      dt;
    const double dw = profile_.angular_accel_radps2 * dt;
    const double dvy = profile_.lateral_accel_mps2 * dt;
    v_ += std::clamp(v_cmd - v_, -dv, dv);
    w_ += std::clamp(w_cmd - w_, -dw, dw);
    vy_ += std::clamp(vy_cmd - vy_, -dvy, dvy);
    Pose2 next = pose_;
    const double mid = pose_.yaw + 0.5 * w_ * dt;
    next.x += v_ * std::cos(mid) * dt - vy_ * std::sin(mid) * dt;
    next.y += v_ * std::sin(mid) * dt + vy_ * std::cos(mid) * dt;
    next.yaw = wrapAngle(pose_.yaw + w_ * dt);
    t_ += dt_ns_;
    ++steps_;
    const bool moving = std::abs(v_) > 1e-9 || std::abs(w_) > 1e-9 || std::abs(vy_) > 1e-9;
    std::optional<Contact> contact = moving ? contactAt(next) : std::nullopt;
    if (contact) {
      // The world pushes back: the base does not enter the obstacle and stops. A base that
      // keeps pushing creeps up in tiny accelerated steps and is refused again; contacts within
      // 0.5 s of the last refused step are one event.
      const bool same = last_contact_ns_ >= 0 && t_ - last_contact_ns_ <= kNsPerSec / 2 &&
                        !pending_.empty() && pending_.back().instance == contact->instance;
      if (same) {
        ++pending_.back().blocked_steps;
      } else if (!in_contact_ || pending_.empty()) {
        CollisionEvent e;
        e.stamp = t_;
        e.pose = next;
        e.instance = contact->instance;
        e.label = world_.instance(contact->instance).label;
        e.W_point = contact->W_point;
        pending_.push_back(e);
        ++collision_count_;
      }
      last_contact_ns_ = t_;
      in_contact_ = true;
      v_ = 0;
      w_ = 0;
      vy_ = 0;
    } else {
      in_contact_ = false;
      const double ds = std::hypot(next.x - pose_.x, next.y - pose_.y);
      distance_m_ += ds;
      if (ds > 0 && (noise_.translation_sigma_per_sqrt_m > 0 || noise_.yaw_sigma_per_sqrt_m > 0)) {
        const double s = std::sqrt(ds);
        drift_.x += noise_.translation_sigma_per_sqrt_m * s * gaussian(seed_, steps_, 1);
        drift_.y += noise_.translation_sigma_per_sqrt_m * s * gaussian(seed_, steps_, 2);
        drift_.yaw += noise_.yaw_sigma_per_sqrt_m * s * gaussian(seed_, steps_, 3);
      }
      pose_ = next;
    }
    history_.push(t_, T_W_B());
  }
}

Pose3 RobotSim::T_W_B_at(TimeNs t) const {
  if (t >= history_.newest().stamp) return history_.newest().T_W_B;
  if (t <= history_.oldest().stamp) return history_.oldest().T_W_B;
  return *history_.at(t);
}

Odometry RobotSim::odometry() const {
  Odometry o;
  o.stamp = t_;
  o.T_W_B = toPose3(drift_) * T_W_B();
  o.B_v = Vec3(v_, vy_, 0);
  o.B_w = Vec3(0, 0, w_);
  return o;
}

std::vector<CollisionEvent> RobotSim::takeCollisions() {
  std::vector<CollisionEvent> out;
  out.swap(pending_);
  return out;
}

}  // namespace vantage::sim
