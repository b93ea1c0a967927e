// Path following for the safety task: pure pursuit on the planned polyline with heading control,
// turning in place where the heading error is large, within the robot profile's speed and
// acceleration limits, and slowing before each bend to the speed it can be driven through at
// (cornerSpeed) so that the robot stays on the path the SAESM verified. Forwards, or backwards
// along a path for backward recovery (SAESM).
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "core/common/config_fields.h"
#include "core/geometry/types.h"
#include "core/robot/profile.h"
#include "core/sensors/odometry.h"

namespace vantage::control {

struct FollowerConfig {
  double lookahead_m = 0.8;  // pure-pursuit lookahead at cruise speed
  double min_lookahead_m = 0.4;
  double goal_tolerance_m = 0.15;  // the path's end counts as reached within this distance
  double turn_in_place_deg = 50;   // heading errors above this turn on the spot first
  // > 0: a turn on the spot, and a start from rest, go on until the heading error is below this
  // (not above turn_in_place_deg). Driving off with a heading error swings the body's front
  // corner across the side of the corridor the SAESM verified (a Husky that drove off some 38°
  // off its path, beside a forklift, met a tine's tip that way). 0: off, the default: with 10°
  // the factory (seed 1) observed 82 of 88 sectors in 2218.8 s instead of 87 in 1666.8 s, the
  // warehouse 55 of 62 in 2147.3 s instead of 56 in 1744.3 s, and the construction site (seeds
  // 1–4) 136 of 160 instead of 142 (docs/experiments.md, "The path follower").
  double turn_align_deg = 0;
  double heading_gain = 2.0;          // yaw rate per rad of heading error when turning in place
  double slow_down_distance_m = 1.0;  // ramp down over this distance before the goal
  // A bend of the path is taken no faster than an arc at the yaw-rate limit that stays this
  // close to its vertex; a bend sharper than turn_in_place_deg is reached at a creep and turned
  // on the spot. The SAESM verified the path with a turning circle at every vertex; a Husky at
  // 2.2 m/s overshoots a 90° vertex by a metre and leaves that corridor (with lookahead_m 1.2
  // and 0.1 here it keeps within 0.17 m, see the tests). 0 = no corner speeds, the default: on
  // the missions it measured no better (docs/experiments.md, "The path follower").
  double corner_deviation_m = 0.0;

  template <class V>
  void visit(V& v) {
    v.field("lookahead_m", lookahead_m, "pure pursuit lookahead", cfg::Range{0.1, 5}, "m");
    v.field("min_lookahead_m", min_lookahead_m, "smallest lookahead", cfg::Range{0.05, 5}, "m");
    v.field("goal_tolerance_m", goal_tolerance_m, "goal reached within", cfg::Range{0.02, 2}, "m");
    v.field("turn_in_place_deg", turn_in_place_deg, "turn on the spot above this heading error",
            cfg::Range{5, 180}, "deg");
    v.field("turn_align_deg", turn_align_deg,
            "a turn on the spot or a start from rest aligns to within this heading error (0: off)",
            cfg::Range{0, 180}, "deg");
    v.field("heading_gain", heading_gain, "yaw rate per heading error", cfg::Range{0.1, 20}, "1/s");
    v.field("slow_down_distance_m", slow_down_distance_m, "deceleration distance before goal",
            cfg::Range{0.05, 10}, "m");
    v.field("corner_deviation_m", corner_deviation_m,
            "a bend is driven no faster than an arc this close to its vertex (0 = off)",
            cfg::Range{0, 5}, "m");
  }
  std::string validate() const {
    if (min_lookahead_m > lookahead_m) return "min_lookahead_m must not exceed lookahead_m";
    if (turn_align_deg > turn_in_place_deg)
      return "turn_align_deg must not exceed turn_in_place_deg";
    return "";
  }
};

struct FollowResult {
  VelocityCommand cmd;
  bool reached = false;      // within goal tolerance of the path's end
  std::size_t segment = 0;   // index of the path segment the robot is on
  double remaining_m = 0;    // path length left
  double cross_track_m = 0;  // distance from the path
};

class PathFollower {
 public:
  PathFollower(const FollowerConfig& config, const RobotProfile& robot);

  // Starts a new path (world x/y waypoints). reverse = drive it backwards (body facing away
  // from the direction of travel). A path of one point is a goal to turn towards and reach.
  // `yaw` (empty, or one per waypoint): a finite yaw[i] makes the segment ending at waypoint i
  // a sideways step (a base with RobotProfile::lateral_speed_max_mps > 0): the robot stops at
  // the segment's start, turns to that heading (or the opposite one, the nearer), and
  // translates along the segment holding it.
  // `steps` (a lattice path): each held segment is a step of its own, stopped at and turned to,
  // also where the next one holds the same heading but goes the other way; without it,
  // consecutive held segments are one step (a sideways step split where it enters known space,
  // a recovery stepping back along a trail).
  void setPath(std::vector<Vec2> W_path, bool reverse = false, std::vector<double> yaw = {},
               bool steps = false);
  void clear();
  bool active() const { return !path_.empty(); }
  const std::vector<Vec2>& path() const { return path_; }
  const std::vector<double>& yaw() const { return yaw_; }
  bool reverse() const { return reverse_; }
  bool steps() const { return steps_; }

  // One control step: the command for the next dt_s given the current pose and the command
  // sent last step (for acceleration limits). speed_limit_mps caps the forward speed (e.g. the
  // safety task slows down in tight places); <= 0 means the profile's cruise speed.
  FollowResult step(const Pose2& W_pose, const VelocityCommand& last, double dt_s,
                    double speed_limit_mps = 0.0);

 private:
  // A sideways step starts within this of its first point; the robot turns to the step's
  // heading there until within kStepAlign_rad of it.
  static constexpr double kStepStart_m = 0.1;
  static constexpr double kStepAlign_rad = 0.1;
  // A lattice path (setPath's `steps`) ends this close to its last point.
  static constexpr double kStepEnd_m = 0.03;
  // On a lattice path, the time the commanded motion may run before it passes the step's end or
  // its heading: at least the safety task's look-ahead along the motion (stop_lookahead_s).
  static constexpr double kStepLookahead_s = 0.8;
  // Slower than this (the last command) the robot is starting from rest.
  static constexpr double kRest_mps = 0.05;

  FollowerConfig config_;
  RobotProfile robot_;
  // The command on a sideways segment (segment_ is one): turn to its heading, then translate.
  VelocityCommand stepSideways(const Pose2& W_pose, double best_s, double remaining_m,
                               double v_cruise) const;
  bool sideways(std::size_t segment) const {
    return segment + 1 < yaw_.size() && std::isfinite(yaw_[segment + 1]);
  }

  std::vector<Vec2> path_;
  std::vector<double> yaw_;         // per waypoint, NaN: driven along (see setPath)
  std::vector<double> cumulative_;  // arc length at each waypoint
  std::vector<double> corner_mps_;  // the speed each waypoint may be passed at (inf: any; empty:
                                    // no corner speeds)
  std::size_t segment_ = 0;
  bool reverse_ = false;
  bool steps_ = false;
  bool turning_ = false;  // turning on the spot until within turn_align_deg
};

// The speed at which a path bending by `turn_rad` at a vertex may be driven through it: the
// yaw-rate limit's arc of radius v / w_max then stays within `deviation_m` of the vertex. Above
// turn_in_place_deg the robot creeps up (half its slowest speed) and turns on the spot.
double cornerSpeed(double turn_rad, const FollowerConfig& config, const RobotProfile& robot);

// Whether two per-waypoint heading lists (PathFollower::setPath's `yaw`) are the same, NaN
// equal to NaN.
bool sameHeadings(const std::vector<double>& a, const std::vector<double>& b);

// Clamps a command to the profile's limits and the acceleration limits over dt_s.
VelocityCommand limitCommand(const VelocityCommand& want, const VelocityCommand& last,
                             const RobotProfile& robot, double dt_s);

}  // namespace vantage::control
