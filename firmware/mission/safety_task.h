// The safety task's logic (100 Hz): it owns the SAESM state (§IV-E), turns the path into
// velocity commands with the follower, and stops the robot when the sensors are stale or the
// body would meet an obstacle. Plain inputs in, a command out: testable without a scheduler.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "core/control/path_follower.h"
#include "core/planning/footprint.h"
#include "core/planning/plan.h"
#include "core/planning/saesm.h"
#include "firmware/mission/events.h"
#include "firmware/mission/mission_state.h"
#include "firmware/mission/pipeline.h"
#include "firmware/settings.h"

namespace vantage {

class SafetyController {
 public:
  SafetyController(const VantageConfig& cfg, EventLog& events);

  // One control step at `now` (every 1/rate_hz). Null inputs mean "none yet".
  SafetyStatus step(TimeNs now, const Odometry* odom, const MapSnapshot* map,
                    const planning::Plan* plan, const TimeNs* last_scan_time);

  std::size_t recoveries() const { return saesm_.recoveries(); }
  planning::SaesmState state() const { return saesm_.state(); }

 private:
  // Where the body (a margin larger) at `pose` meets an occupied cell of the map or a blocked
  // low-obstacle column: the cell's centre, or the column's at the floor.
  std::optional<Vec3> bodyHits(const MapSnapshot& map, const Pose2& pose, double margin_m) const;
  // The first hit of the body swept along `u` for the stopping horizon.
  std::optional<Vec3> sweepHits(const MapSnapshot& map, const Pose2& pose, const VelocityCommand& u,
                                double margin_m) const;
  // Brakes to a stop: with the profile's deceleration, or the emergency one for a fault or an
  // obstacle.
  void hold(TimeNs now, const std::string& why, SafetyStatus& st, bool emergency);
  // SAESM transitions (and refusals) into the event log.
  void logSaesm(TimeNs now, const std::vector<planning::SaesmEvent>& events);
  // Boxed in where the follower's motion (and turning on the spot) would meet `hit`: the
  // slow motion among a few candidates (forward, back, arcs, the other turn) whose sweep is
  // clear and that takes the body farthest from it; none clear → nullopt.
  std::optional<VelocityCommand> escape(const MapSnapshot& map, const Pose2& pose, const Vec3& hit,
                                        double margin_m, TimeNs now) const;
  // With safety.back_along_path, where turning on the spot towards the path is blocked:
  // whether the path leads off behind
  // the robot (more than 120° off its heading) with backing up clear, so that it can be driven
  // backwards. Paths with held headings (lattice paths, sideways steps) are left as they are.
  bool canBackAlong(const MapSnapshot& map, const Pose2& pose, const planning::SaesmOutput& out,
                    double margin_m, TimeNs now) const;

  const VantageConfig& cfg_;
  EventLog& events_;
  double dt_s_;
  planning::Saesm saesm_;
  control::PathFollower follower_;
  planning::BodyBox body_;
  std::uint64_t last_plan_seq_ = 0;
  VelocityCommand last_cmd_;
  std::string last_stop_;
  TimeNs last_stop_logged_ = -1;
  TimeNs blocked_since_ = -1;
  // Progress watchdog: the goal, the best distance to it and where the robot was since then.
  Vec2 progress_goal_ = Vec2::Zero();
  double progress_best_m_ = 0.0;
  Vec2 progress_from_ = Vec2::Zero();
  TimeNs progress_t_ = -1;
  VelocityCommand escape_cmd_;  // the escape being driven, until escape_until_
  TimeNs escape_until_ = -1;
  // The SAESM's path that the safety task drives backwards (canBackAlong), while it keeps it.
  std::vector<Vec2> backed_path_;
};

}  // namespace vantage
