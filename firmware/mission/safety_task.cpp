#include "firmware/mission/safety_task.h"

#include <cmath>
#include <cstdio>

#include "firmware/task_table.h"

namespace vantage {

SafetyController::SafetyController(const VantageConfig& cfg, EventLog& events)
    : cfg_(cfg),
      events_(events),
      dt_s_(1.0 / (cfg.scheduler.safety_task.rate_hz > 0 ? cfg.scheduler.safety_task.rate_hz
                                                         : findTask("safety")->rate_hz)),
      saesm_(cfg.safety.saesm, cfg.robot),
      follower_(cfg.safety.follower, cfg.robot),
      body_(planning::BodyBox::of(cfg.robot, cfg.safety.saesm.obstacle_min_height_m)) {}

std::optional<Vec3> SafetyController::bodyHits(const MapSnapshot& map, const Pose2& pose,
                                               double margin_m) const {
  if (auto k = planning::bodyHitsOccupied(*map.occupancy, pose, body_, margin_m,
                                          cfg_.safety.saesm.floor_z_m)) {
    return map.occupancy->centerOf(*k);
  }
  if (map.low) return planning::footprintHitsLow(*map.low, pose, body_, margin_m);
  return std::nullopt;
}

std::optional<Vec3> SafetyController::sweepHits(const MapSnapshot& map, const Pose2& pose,
                                                const VelocityCommand& u, double margin_m) const {
  const double speed = std::hypot(u.v_mps, u.vy_mps);
  if (speed < 1e-3 && std::abs(u.w_radps) < 1e-3) return std::nullopt;
  // At least the time it takes to brake to a stop from this speed, and the distance covered.
  const double stop_s = speed / cfg_.robot.linear_decel_mps2;
  const double horizon = std::max(cfg_.safety.stop_lookahead_s, stop_s + 0.2);
  const int steps = std::max(6, static_cast<int>(std::ceil(speed * horizon / 0.1)));
  for (int k = 1; k <= steps; ++k) {
    const double t = horizon * k / steps;
    Pose2 q = pose;
    const double yaw = pose.yaw + u.w_radps * t;
    const double mid = 0.5 * (pose.yaw + yaw);
    // Forward and (a legged base) sideways in the body frame at the mean heading.
    q.x += u.v_mps * t * std::cos(mid) - u.vy_mps * t * std::sin(mid);
    q.y += u.v_mps * t * std::sin(mid) + u.vy_mps * t * std::cos(mid);
    q.yaw = yaw;
    if (auto hit = bodyHits(map, q, margin_m)) return hit;
  }
  return std::nullopt;
}

void SafetyController::hold(TimeNs now, const std::string& why, SafetyStatus& st, bool emergency) {
  st.hold = true;
  st.stop = why;
  RobotProfile braking = cfg_.robot;
  if (emergency) {
    braking.linear_accel_mps2 = cfg_.robot.linear_decel_mps2;
    braking.angular_accel_radps2 *= 2.0;
    braking.lateral_accel_mps2 *= 2.0;
  }
  st.cmd = control::limitCommand({now, 0, 0}, last_cmd_, braking, dt_s_);
  // Each distinct stop once, the same one again at most every 5 s.
  if (!why.empty() && (why != last_stop_ || now - last_stop_logged_ > 5 * kNsPerSec)) {
    events_.add(now, "safety", "stop: " + why);
    last_stop_ = why;
    last_stop_logged_ = now;
  }
}

std::optional<VelocityCommand> SafetyController::escape(const MapSnapshot& map, const Pose2& pose,
                                                        const Vec3& hit, double margin_m,
                                                        TimeNs now) const {
  const double v = 0.5 * cfg_.robot.linear_speed_min_mps;
  const double w = 0.5 * cfg_.robot.angular_speed_min_radps;
  const VelocityCommand cands[] = {{now, v, 0},  {now, -v, 0},  {now, v, w}, {now, v, -w},
                                   {now, -v, w}, {now, -v, -w}, {now, 0, w}, {now, 0, -w}};
  const Vec2 h(hit.x(), hit.y());
  const double d_now = (Vec2(pose.x, pose.y) - h).norm();
  // Pass 1: motions whose sweep is clear. Pass 2, when the map already puts the obstacle's cell
  // under the body (a 0.1 m cell is coarser than the contact): a body 0.1 m smaller, and only
  // motions that take it away from the cell — the only way out.
  for (const double m : {margin_m, -0.1}) {
    std::optional<VelocityCommand> best;
    double best_d = -1.0;
    for (const VelocityCommand& u : cands) {
      // Where the body's centre is after a second of it, and how far that is from the obstacle.
      const double yaw = pose.yaw + u.w_radps;
      const Vec2 c(pose.x + u.v_mps * std::cos(0.5 * (pose.yaw + yaw)),
                   pose.y + u.v_mps * std::sin(0.5 * (pose.yaw + yaw)));
      const double d = (c - h).norm();
      if (m < 0.0 && d < d_now + 0.05) continue;
      if (sweepHits(map, pose, u, m)) continue;
      if (d > best_d + 1e-9) {
        best_d = d;
        best = u;
      }
    }
    if (best) return best;
  }
  return std::nullopt;
}

bool SafetyController::canBackAlong(const MapSnapshot& map, const Pose2& pose,
                                    const planning::SaesmOutput& out, double margin_m,
                                    TimeNs now) const {
  if (!cfg_.safety.back_along_path || out.reverse || out.steps || !out.yaw.empty() ||
      follower_.reverse() || out.path.size() < 2)
    return false;
  // The direction the path leads off in: to its first point 0.3 m or more from the robot.
  const Vec2 r(pose.x, pose.y);
  const Vec2* ahead = nullptr;
  for (const Vec2& q : out.path) {
    if ((q - r).norm() >= 0.3) {
      ahead = &q;
      break;
    }
  }
  if (!ahead) return false;
  const Vec2 d = *ahead - r;
  if (std::abs(wrapAngle(std::atan2(d.y(), d.x()) - pose.yaw)) < 2.0 * kPi / 3.0) return false;
  const VelocityCommand back{now, -cfg_.robot.linear_speed_min_mps, 0.0};
  return !sweepHits(map, pose, back, margin_m);
}

void SafetyController::logSaesm(TimeNs now, const std::vector<planning::SaesmEvent>& events) {
  for (const auto& e : events) {
    events_.add(now, "safety",
                std::string(planning::toString(e.from)) + " -> " + planning::toString(e.to) + ": " +
                    e.reason);
  }
}

SafetyStatus SafetyController::step(TimeNs now, const Odometry* o, const MapSnapshot* snap,
                                    const planning::Plan* p, const TimeNs* scan_t) {
  SafetyStatus st;
  st.stamp = now;
  st.state = saesm_.state();
  st.recoveries = saesm_.recoveries();
  if (!o || !snap || !snap->occupancy) {
    hold(now, "waiting for odometry and a map", st, true);
  } else if (now - o->stamp > static_cast<TimeNs>(cfg_.safety.odom_timeout_ms * 1e6)) {
    hold(now, "odometry is " + std::to_string((now - o->stamp) / kNsPerMs) + " ms old", st, true);
  } else if (!scan_t || now - *scan_t > static_cast<TimeNs>(cfg_.safety.lidar_timeout_ms * 1e6)) {
    hold(now,
         scan_t ? "LiDAR is " + std::to_string((now - *scan_t) / kNsPerMs) + " ms old"
                : "no LiDAR scan yet",
         st, true);
  } else {
    if (p && p->sequence != last_plan_seq_) {
      saesm_.onPlan(*p);
      last_plan_seq_ = p->sequence;
    }
    const Pose2 pose = toPose2(o->T_W_B);
    saesm_.setLowObstacles(snap->low);
    planning::SaesmOutput out = saesm_.update(now, pose, *snap->occupancy);
    logSaesm(now, out.events);
    st.state = out.state;
    st.recoveries = saesm_.recoveries();
    st.exploration_complete = out.exploration_complete;
    st.refused_plan = saesm_.lastRefusedSequence();
    st.path = out.path;
    if (!backed_path_.empty() && backed_path_ != out.path) backed_path_.clear();
    const bool reverse = out.reverse || !backed_path_.empty();
    st.reverse = reverse;  // what the follower is given: the SAESM's, or the safety task's own
    if (out.path != follower_.path() || reverse != follower_.reverse() ||
        out.steps != follower_.steps() || !control::sameHeadings(out.yaw, follower_.yaw())) {
      if (out.path.empty()) {
        follower_.clear();
      } else {
        follower_.setPath(out.path, reverse, out.yaw, out.steps);
      }
    }
    // A robot that keeps moving without getting anywhere (an escape and the follower undoing
    // each other, a turn it cannot finish) is as stuck as a blocked one.
    if (out.state != planning::SaesmState::Exploring && !out.path.empty()) {
      const Vec2 r(pose.x, pose.y), goal = out.path.back();
      const double d = (goal - r).norm();
      if (progress_t_ < 0 || (goal - progress_goal_).norm() > 0.5 || d < progress_best_m_ - 0.2 ||
          (r - progress_from_).norm() > 0.3) {
        progress_goal_ = goal;
        progress_best_m_ = d;
        progress_from_ = r;
        progress_t_ = now;
      } else if (now - progress_t_ > static_cast<TimeNs>(cfg_.safety.no_progress_s * 1e9)) {
        char b[128];
        std::snprintf(b, sizeof b, "no progress towards (%.2f, %.2f) for %.0f s", goal.x(),
                      goal.y(), cfg_.safety.no_progress_s);
        logSaesm(now, saesm_.pathBlocked(now, b, *snap->occupancy, pose));
        follower_.clear();
        escape_until_ = -1;
        progress_t_ = -1;
        st.state = saesm_.state();
        hold(now, "", st, false);
        last_cmd_ = st.cmd;
        return st;
      }
    } else {
      progress_t_ = -1;
    }
    if (out.hold || out.path.empty()) {
      hold(now, "", st, false);
    } else {
      // Never faster than what stops the robot within the verified-free distance ahead.
      const double a = cfg_.robot.linear_accel_mps2;
      const double ahead = std::max(0.0, out.free_distance_m - out.progress_m);
      double limit = std::min(cfg_.robot.linear_speed_max_mps,
                              std::sqrt(2.0 * a * std::max(0.0, ahead - 0.05)));
      limit = std::max(limit, cfg_.safety.unknown_speed_mps > 0
                                  ? cfg_.safety.unknown_speed_mps
                                  : 0.3 * cfg_.robot.linear_speed_min_mps);
      // Slow (the profile's tight-place speed) when anything occupied is near the body.
      if (bodyHits(*snap, pose, cfg_.safety.slow_margin_m)) {
        limit = std::min(limit, cfg_.robot.linear_speed_min_mps);
      }
      const control::FollowResult fr = follower_.step(pose, last_cmd_, dt_s_, limit);
      st.cmd = fr.cmd;
      st.hold = false;
      // Last resort: the body, a margin larger, along the commanded motion must not meet an
      // occupied cell of the newest map.
      // Already within the margin (e.g. after a corner cut): only contact blocks, so the robot
      // can move away.
      const bool inside = bodyHits(*snap, pose, cfg_.safety.stop_margin_m).has_value();
      const double margin = inside ? 0.0 : cfg_.safety.stop_margin_m;
      const auto hit = sweepHits(*snap, pose, st.cmd, margin);
      // An escape under way continues while its sweep stays clear.
      if (now < escape_until_ && !sweepHits(*snap, pose, escape_cmd_, margin)) {
        st.cmd = control::limitCommand({now, escape_cmd_.v_mps, escape_cmd_.w_radps}, last_cmd_,
                                       cfg_.robot, dt_s_);
      } else if (hit &&
                 std::hypot(last_cmd_.v_mps, last_cmd_.vy_mps) > cfg_.robot.linear_speed_min_mps) {
        // Fast: brake at the emergency deceleration first (the sweep reaches past the braking
        // distance). Turning towards the path or escaping changes the speed at the normal
        // acceleration, which stops a slow robot within the margin but not a fast one.
        escape_until_ = -1;
        const Vec3 w = *hit;
        char b[128];
        std::snprintf(b, sizeof b, "obstacle at (%.2f, %.2f, %.2f) ahead: braking", w.x(), w.y(),
                      w.z());
        hold(now, b, st, true);
      } else if (hit) {
        escape_until_ = -1;
        // Turning on the spot towards the path may still be clear: the follower realigns.
        const VelocityCommand turn{now, 0.0, st.cmd.w_radps};
        const Vec3 hit_w = *hit;
        std::optional<VelocityCommand> esc;
        if (std::abs(turn.w_radps) > 1e-3 && !sweepHits(*snap, pose, turn, margin)) {
          st.cmd = control::limitCommand(turn, last_cmd_, cfg_.robot, dt_s_);
        } else if (canBackAlong(*snap, pose, out, margin, now)) {
          // No room to turn towards a path that leads off behind: drive it backwards (escaping
          // forwards and back, or turning a little each way, gets nowhere).
          backed_path_ = out.path;
          follower_.setPath(out.path, true, out.yaw, out.steps);
          char b[128];
          std::snprintf(b, sizeof b, "no room to turn at (%.2f, %.2f): driving the path backwards",
                        pose.x, pose.y);
          events_.add(now, "safety", b);
          hold(now, "", st, false);
        } else if ((esc = escape(*snap, pose, hit_w, margin, now))) {
          // Boxed in: move a little away from the obstacle, then the follower tries again.
          escape_cmd_ = *esc;
          escape_until_ = now + static_cast<TimeNs>(0.8 * kNsPerSec);
          char b[160];
          std::snprintf(b, sizeof b,
                        "obstacle at (%.2f, %.2f, %.2f) blocks the motion: escaping with v %.2f "
                        "m/s, w %.2f rad/s",
                        hit_w.x(), hit_w.y(), hit_w.z(), esc->v_mps, esc->w_radps);
          if (std::string(b) != last_stop_ || now - last_stop_logged_ > 5 * kNsPerSec) {
            events_.add(now, "safety", b);
            last_stop_ = b;
            last_stop_logged_ = now;
          }
          st.cmd = control::limitCommand(*esc, last_cmd_, cfg_.robot, dt_s_);
        } else {
          const Vec3 w = *hit;
          char b[128];
          std::snprintf(b, sizeof b, "obstacle at (%.2f, %.2f, %.2f) within the safe distance",
                        w.x(), w.y(), w.z());
          hold(now, b, st, true);
          if (blocked_since_ < 0) blocked_since_ = now;
          if (now - blocked_since_ > static_cast<TimeNs>(cfg_.safety.blocked_replan_s * 1e9)) {
            logSaesm(now, saesm_.pathBlocked(now, b, *snap->occupancy, pose));
            follower_.clear();
            blocked_since_ = -1;
          }
        }
      } else {
        blocked_since_ = -1;
      }
    }
  }
  last_cmd_ = st.cmd;
  return st;
}

}  // namespace vantage
