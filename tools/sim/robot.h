// The simulated base: unicycle kinematics on the floor plane (plus sideways steps for a base
// whose profile allows them) with speed and acceleration limits from the robot profile,
// integrated at the physics rate; before every step the body box is checked against the world,
// and a step that would touch it is refused (the base stops) and reported as a collision event.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "core/common/time.h"
#include "core/geometry/pose_history.h"
#include "core/geometry/types.h"
#include "core/robot/profile.h"
#include "core/sensors/odometry.h"
#include "tools/sim/collision.h"
#include "tools/sim/world.h"

namespace vantage::sim {

struct CollisionEvent {
  TimeNs stamp = 0;  // first physics step of the contact
  Pose2 pose;        // the pose the base tried to move to
  int instance = kNoInstance;
  std::string label;  // label of the touched instance
  Vec3 W_point = Vec3::Zero();
  int blocked_steps = 1;  // physics steps refused while the base kept pushing on it
};

struct OdometryNoiseConfig {
  double translation_sigma_per_sqrt_m = 0.0;  // random-walk drift of position, m/√m
  double yaw_sigma_per_sqrt_m = 0.0;          // random-walk drift of heading, rad/√m

  template <class V>
  void visit(V& v) {
    v.field("translation_sigma_per_sqrt_m", translation_sigma_per_sqrt_m,
            "position drift per square-root metre travelled", cfg::Range{0, 1}, "m/sqrt(m)");
    v.field("yaw_sigma_per_sqrt_m", yaw_sigma_per_sqrt_m,
            "heading drift per square-root metre travelled", cfg::Range{0, 1}, "rad/sqrt(m)");
  }
};

class RobotSim {
 public:
  RobotSim(const World& world, const RobotProfile& profile, const Pose2& start,
           double physics_rate_hz, const OdometryNoiseConfig& noise, std::uint64_t seed);

  // Integrates from the current time to t with the command held; t must not go backwards.
  void step(TimeNs t, const VelocityCommand& cmd);

  TimeNs time() const { return t_; }
  const Pose2& pose() const { return pose_; }
  Pose3 T_W_B() const { return toPose3(pose_); }
  double v() const { return v_; }
  double w() const { return w_; }
  double vy() const { return vy_; }
  // Body pose at time t from the recorded trajectory (interpolated; clamped to its ends).
  Pose3 T_W_B_at(TimeNs t) const;
  Odometry odometry() const;  // ground truth plus drift, stamped now
  std::vector<CollisionEvent> takeCollisions();
  std::size_t collisionCount() const { return collision_count_; }
  double distanceTravelled() const { return distance_m_; }
  // The body box at a planar pose (shared with ground truth and tests).
  OrientedBox bodyBox(const Pose2& p) const;
  // Whether the body box at p touches the world.
  std::optional<Contact> contactAt(const Pose2& p) const;

 private:
  const World& world_;
  RobotProfile profile_;
  DurationNs dt_ns_;
  OdometryNoiseConfig noise_;
  std::uint64_t seed_;
  TimeNs t_ = 0;
  Pose2 pose_;
  double v_ = 0, w_ = 0, vy_ = 0;
  double distance_m_ = 0;
  std::uint64_t steps_ = 0;
  Pose2 drift_;  // odometry error (applied as T_drift · T_W_B)
  PoseHistory history_{10 * kNsPerSec};
  std::vector<CollisionEvent> pending_;
  bool in_contact_ = false;
  TimeNs last_contact_ns_ = -1;  // refused steps this close together belong to one contact
  std::size_t collision_count_ = 0;
};

}  // namespace vantage::sim
