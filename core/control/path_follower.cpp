#include "core/control/path_follower.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace vantage::control {

VelocityCommand limitCommand(const VelocityCommand& want, const VelocityCommand& last,
                             const RobotProfile& robot, double dt_s) {
  VelocityCommand out = want;
  const double vmax = robot.linear_speed_max_mps;
  const double wmax = robot.angular_speed_max_radps;
  out.v_mps = std::clamp(out.v_mps, -vmax, vmax);
  out.w_radps = std::clamp(out.w_radps, -wmax, wmax);
  const double dv = robot.linear_accel_mps2 * dt_s;
  const double dw = robot.angular_accel_radps2 * dt_s;
  out.v_mps = std::clamp(out.v_mps, last.v_mps - dv, last.v_mps + dv);
  out.w_radps = std::clamp(out.w_radps, last.w_radps - dw, last.w_radps + dw);
  // Sideways only where the base can step sideways.
  const double vymax = robot.lateral_speed_max_mps;
  const double dvy = robot.lateral_accel_mps2 * dt_s;
  out.vy_mps =
      std::clamp(std::clamp(out.vy_mps, -vymax, vymax), last.vy_mps - dvy, last.vy_mps + dvy);
  if (vymax <= 0.0) out.vy_mps = 0.0;
  return out;
}

double cornerSpeed(double turn_rad, const FollowerConfig& config, const RobotProfile& robot) {
  const double inf = std::numeric_limits<double>::infinity();
  if (!(config.corner_deviation_m > 0.0)) return inf;
  const double turn = std::abs(turn_rad);
  if (turn > config.turn_in_place_deg * kPi / 180.0) return 0.5 * robot.linear_speed_min_mps;
  // An arc of radius R tangent to both legs passes its vertex at R (1 / cos(turn / 2) - 1).
  const double bulge = 1.0 / std::cos(0.5 * turn) - 1.0;
  if (bulge < 1e-9) return inf;
  return std::max(0.5 * robot.linear_speed_min_mps,
                  robot.angular_speed_max_radps * config.corner_deviation_m / bulge);
}

PathFollower::PathFollower(const FollowerConfig& config, const RobotProfile& robot)
    : config_(config), robot_(robot) {}

bool sameHeadings(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) != std::isnan(b[i]) || (!std::isnan(a[i]) && a[i] != b[i])) return false;
  }
  return true;
}

void PathFollower::setPath(std::vector<Vec2> W_path, bool reverse, std::vector<double> yaw,
                           bool steps) {
  path_ = std::move(W_path);
  yaw_ = yaw.size() == path_.size() ? std::move(yaw) : std::vector<double>{};
  reverse_ = reverse;
  steps_ = steps;
  segment_ = 0;
  turning_ = false;
  cumulative_.assign(path_.size(), 0.0);
  for (std::size_t i = 1; i < path_.size(); ++i) {
    cumulative_[i] = cumulative_[i - 1] + (path_[i] - path_[i - 1]).norm();
  }
  // The bend at each inner waypoint, between the legs either side of it that have a length
  // (none without corner speeds: step() then has no bends to look at).
  corner_mps_.clear();
  if (!(config_.corner_deviation_m > 0.0)) return;
  corner_mps_.assign(path_.size(), std::numeric_limits<double>::infinity());
  for (std::size_t i = 1; i + 1 < path_.size(); ++i) {
    const Vec2 in = path_[i] - path_[i - 1], out = path_[i + 1] - path_[i];
    if (in.norm() < 1e-6 || out.norm() < 1e-6) continue;
    const double turn = std::atan2(in.x() * out.y() - in.y() * out.x(), in.dot(out));
    corner_mps_[i] = cornerSpeed(turn, config_, robot_);
  }
}

void PathFollower::clear() {
  steps_ = false;
  path_.clear();
  yaw_.clear();
  cumulative_.clear();
  corner_mps_.clear();
  segment_ = 0;
  turning_ = false;
}

FollowResult PathFollower::step(const Pose2& W_pose, const VelocityCommand& last, double dt_s,
                                double speed_limit_mps) {
  FollowResult r;
  r.cmd.stamp = last.stamp;
  if (path_.empty()) {
    r.cmd = limitCommand({last.stamp, 0.0, 0.0}, last, robot_, dt_s);
    r.reached = true;
    return r;
  }
  const Vec2 p(W_pose.x, W_pose.y);
  const double heading = reverse_ ? wrapAngle(W_pose.yaw + kPi) : W_pose.yaw;

  // Progress along the path never goes back: search the current and following segments for
  // the closest point.
  double best_d = std::numeric_limits<double>::max();
  double best_s = cumulative_.empty() ? 0.0 : cumulative_[segment_];
  std::size_t best_seg = segment_;
  const std::size_t last_seg = path_.size() >= 2 ? path_.size() - 2 : 0;
  // A lattice path may come back over itself (in and out of a gap): the robot is on its step
  // until it reaches the step's end, and then on the next.
  auto along = [&](std::size_t i, double* d) {
    const Vec2 a = path_[i], ab = path_[i + 1] - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 1e-12 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 1.0;
    *d = (a + t * ab - p).norm();
    return t;
  };
  for (std::size_t i = segment_; steps_ && i <= last_seg && path_.size() >= 2; ++i) {
    double d = 0.0;
    const double t = along(i, &d);
    best_seg = i;
    best_d = d;
    best_s = cumulative_[i] + t * (cumulative_[i + 1] - cumulative_[i]);
    if (i == last_seg || (t < 1.0 - 1e-9 && (path_[i + 1] - p).norm() > 0.5 * kStepEnd_m)) break;
  }
  for (std::size_t i = segment_; !steps_ && i <= last_seg && path_.size() >= 2; ++i) {
    const Vec2 a = path_[i], b = path_[i + 1];
    const Vec2 ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 1e-12 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d = (a + t * ab - p).norm();
    if (d < best_d - 1e-9) {
      best_d = d;
      best_seg = i;
      best_s = cumulative_[i] + t * std::sqrt(len2);
    }
    // Stop once segments are clearly further away than the best one (path loops back later).
    if (d > best_d + 2.0 * config_.lookahead_m) break;
  }
  if (path_.size() == 1) best_d = (path_[0] - p).norm();
  segment_ = best_seg;
  r.segment = segment_;
  r.cross_track_m = best_d;
  const double total = cumulative_.back();
  const double dist_goal = (path_.back() - p).norm();
  r.remaining_m = std::max(total - best_s, dist_goal);

  // A lattice path's end (a place the body only just fits, the view scored there) is reached
  // closer than a path's.
  const double tol =
      steps_ ? std::min(config_.goal_tolerance_m, kStepEnd_m) : config_.goal_tolerance_m;
  if (dist_goal <= tol && total - best_s <= tol) {
    r.reached = true;
    r.cmd = limitCommand({last.stamp, 0.0, 0.0}, last, robot_, dt_s);
    return r;
  }

  const double v_cruise = speed_limit_mps > 0
                              ? std::min(speed_limit_mps, robot_.linear_speed_max_mps)
                              : robot_.linear_speed_max_mps;
  // A sideways step ahead: its start is where the robot stops and turns. Within a stopping
  // tolerance of it (or past it), the step begins.
  std::size_t step_at = path_.size();
  for (std::size_t i = segment_; i + 1 < path_.size(); ++i) {
    if (sideways(i)) {
      step_at = i;
      break;
    }
  }
  if (step_at < path_.size() && step_at > segment_ &&
      ((path_[step_at] - p).norm() <= kStepStart_m || best_s >= cumulative_[step_at] - 1e-6)) {
    segment_ = step_at;
    r.segment = segment_;
  }
  if (sideways(segment_)) {
    VelocityCommand want = stepSideways(W_pose, best_s, r.remaining_m, v_cruise);
    want.stamp = last.stamp;
    r.cmd = limitCommand(want, last, robot_, dt_s);
    return r;
  }
  // Driving towards a step: the leg ends at its start.
  const double s_end = step_at < path_.size() ? cumulative_[step_at] : total;
  const double remaining_leg = step_at < path_.size()
                                   ? std::max(s_end - best_s, (path_[step_at] - p).norm())
                                   : r.remaining_m;

  // Lookahead point: arc length best_s + L, shorter when slow.
  const double L = std::clamp(
      config_.lookahead_m * std::abs(last.v_mps) / std::max(1e-3, robot_.linear_speed_max_mps) +
          config_.min_lookahead_m,
      config_.min_lookahead_m, config_.lookahead_m);
  Vec2 target = step_at < path_.size() ? path_[step_at] : path_.back();
  const double s_target = step_at < path_.size() ? std::min(best_s + L, s_end) : best_s + L;
  for (std::size_t i = segment_; i + 1 < path_.size() && i < step_at; ++i) {
    if (cumulative_[i + 1] >= s_target) {
      const double seg = cumulative_[i + 1] - cumulative_[i];
      const double t = seg > 1e-12 ? (s_target - cumulative_[i]) / seg : 0.0;
      target = path_[i] + t * (path_[i + 1] - path_[i]);
      break;
    }
  }
  if ((target - p).norm() < 1e-6) target = step_at < path_.size() ? path_[step_at] : path_.back();
  const Vec2 to = target - p;
  const double alpha = wrapAngle(std::atan2(to.y(), to.x()) - heading);
  const double dir = reverse_ ? -1.0 : 1.0;

  VelocityCommand want{last.stamp, 0.0, 0.0};
  const double wmax = robot_.angular_speed_max_radps;
  // Turn on the spot first: driving with a large heading error sweeps the body sideways. Once
  // turning, or starting from rest, until nearly aligned.
  const bool at_rest = std::abs(last.v_mps) < kRest_mps;
  const bool aligning = config_.turn_align_deg > 0.0 && (turning_ || at_rest);
  const double align =
      (aligning ? config_.turn_align_deg : config_.turn_in_place_deg) * kPi / 180.0;
  turning_ = std::abs(alpha) > align && robot_.can_turn_in_place;
  if (turning_) {
    want.v_mps = 0.0;
    want.w_radps = std::clamp(config_.heading_gain * alpha, -wmax, wmax);
  } else {
    const double dist = std::max(to.norm(), 1e-3);
    const double kappa = 2.0 * std::sin(alpha) / dist;
    double v = v_cruise * std::max(0.2, std::cos(alpha));
    // Respect the yaw-rate limit on curves and slow down before the goal.
    if (std::abs(kappa) > 1e-6) v = std::min(v, wmax / std::abs(kappa));
    const double ramp = std::clamp(remaining_leg / config_.slow_down_distance_m, 0.0, 1.0);
    v = std::min(v, std::max(robot_.linear_speed_min_mps * 0.5, v_cruise * ramp));
    v = std::min(v, std::sqrt(2.0 * robot_.linear_accel_mps2 * remaining_leg));
    // Bends ahead: never faster than what slows to each one's corner speed in time. Pure
    // pursuit starts turning when the lookahead point passes the vertex, so that is where the
    // corner speed must be reached.
    const double a = robot_.linear_accel_mps2;
    const double horizon = v * v / (2.0 * a) + L;
    for (std::size_t i = segment_ + 1; i + 1 < corner_mps_.size(); ++i) {
      const double d = cumulative_[i] - best_s;
      if (d > horizon) break;
      if (d < 0.0 || !std::isfinite(corner_mps_[i])) continue;
      const double vc = corner_mps_[i];
      v = std::min(v, std::sqrt(vc * vc + 2.0 * a * std::max(0.0, d - L)));
    }
    want.v_mps = dir * v;
    want.w_radps = std::clamp(kappa * v, -wmax, wmax);
  }
  r.cmd = limitCommand(want, last, robot_, dt_s);
  return r;
}

VelocityCommand PathFollower::stepSideways(const Pose2& W_pose, double best_s, double remaining_m,
                                           double v_cruise) const {
  VelocityCommand want{0, 0.0, 0.0, 0.0};
  const Vec2 p(W_pose.x, W_pose.y);
  const std::size_t i = segment_;
  // The body box is the same either way round: the nearer of the heading and its opposite.
  double heading = yaw_[i + 1];
  if (std::abs(wrapAngle(heading - W_pose.yaw)) > 0.5 * kPi) heading = wrapAngle(heading + kPi);
  const double e = wrapAngle(heading - W_pose.yaw);
  const double wmax = robot_.angular_speed_max_radps;
  // On a lattice path the body fits only just: no faster than what the safety task's look-ahead
  // along the motion (kStepLookahead_s) keeps within the turn and the step checked.
  const double gain =
      steps_ ? std::min(config_.heading_gain, 1.0 / kStepLookahead_s) : config_.heading_gain;
  want.w_radps = std::clamp(gain * e, -wmax, wmax);
  // At the step's start: turn to the heading first (the robot can turn there).
  if (std::abs(e) > kStepAlign_rad && best_s - cumulative_[i] < kStepStart_m) return want;
  // The lookahead point along the step (and the steps that continue it at the same heading: at
  // a new heading the robot stops and turns first).
  std::size_t end = i + 1;
  auto continues = [&](std::size_t k) {  // segment k goes on the way segment k - 1 went
    if (!steps_) return sideways(k);
    const Vec2 a = path_[k] - path_[k - 1], b = path_[k + 1] - path_[k];
    return sideways(k) && yaw_[k + 1] == yaw_[i + 1] && a.dot(b) >= 0.999 * a.norm() * b.norm();
  };
  while (end + 1 < path_.size() && continues(end)) ++end;
  const double step_left =
      steps_ && end + 1 < path_.size() ? std::max(0.0, cumulative_[end] - best_s) : remaining_m;
  const double s_target = std::min(best_s + config_.min_lookahead_m, cumulative_[end]);
  Vec2 target = path_[end];
  for (std::size_t k = i; k < end; ++k) {
    if (cumulative_[k + 1] >= s_target) {
      const double seg = cumulative_[k + 1] - cumulative_[k];
      const double t = seg > 1e-12 ? (s_target - cumulative_[k]) / seg : 0.0;
      target = path_[k] + t * (path_[k + 1] - path_[k]);
      break;
    }
  }
  const Vec2 to = target - p;
  const double dist = to.norm();
  if (dist < 1e-6) return want;
  const double c = std::cos(W_pose.yaw), s = std::sin(W_pose.yaw);
  const double bx = (c * to.x() + s * to.y()) / dist, by = (-s * to.x() + c * to.y()) / dist;
  const double vy_max = robot_.lateral_speed_max_mps;
  if (!(vy_max > 0.0)) {
    // A base that cannot step sideways holds a heading along the step (a lattice path): it
    // drives forwards or backwards, steering at the lookahead point so as not to drift off the
    // line, and holds the heading over the last few centimetres.
    const double sign = bx >= 0.0 ? 1.0 : -1.0;
    if (dist > 0.5 * config_.min_lookahead_m) {
      const double aim = std::atan2(sign * to.y(), sign * to.x());
      want.w_radps = std::clamp(gain * wrapAngle(aim - W_pose.yaw), -wmax, wmax);
    }
    double v = v_cruise * std::max(0.0, std::abs(bx));
    const double ramp = std::clamp(step_left / config_.slow_down_distance_m, 0.0, 1.0);
    v = std::min(v, std::max(0.5 * robot_.linear_speed_min_mps, v * ramp));
    v = std::min(v, std::sqrt(2.0 * robot_.linear_accel_mps2 * step_left));
    if (steps_) v = std::min(v, step_left / kStepLookahead_s);
    want.v_mps = sign * v;
    return want;
  }
  // The fastest the body's forward and sideways limits allow in that direction, slowing down
  // to the step's end.
  double v = std::min({v_cruise / std::max(std::abs(bx), 1e-3),
                       vy_max / std::max(std::abs(by), 1e-3), std::hypot(v_cruise, vy_max)});
  const double slowest = 0.5 * std::min(robot_.linear_speed_min_mps, vy_max);
  const double ramp = std::clamp(step_left / config_.slow_down_distance_m, 0.0, 1.0);
  v = std::min(v, std::max(slowest, v * ramp));
  v = std::min(v, std::sqrt(2.0 * robot_.lateral_accel_mps2 * step_left));
  if (steps_) v = std::min(v, step_left / kStepLookahead_s);
  want.v_mps = v * bx;
  want.vy_mps = v * by;
  return want;
}

}  // namespace vantage::control
