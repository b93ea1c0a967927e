// The Safe Aggressive Exploration State Machine (§IV-E, Algorithm 1) as the 100 Hz safety task
// runs it: exploring (waiting for the planner's next path) → executing when a path comes →
// recovering when the planner finds none (a pseudo-collision). Executing checks the path and
// its safe margin backwards, from the end towards the robot, against the newest map — occupied
// anywhere ahead is unsafe (→ exploring), and the robot may only advance through actual free
// space (conservatively: known free columns). Recovering retraces the last valid path
// backwards, extending until T_back, while the planner keeps exploring; a valid new path ends it.
// Every transition is an event with a reason. Pure: the map, pose and time come in.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/common/config_fields.h"
#include "core/common/time.h"
#include "core/mapping/low_obstacles.h"
#include "core/mapping/occupancy_map.h"
#include "core/planning/plan.h"
#include "core/robot/profile.h"

namespace vantage::planning {

enum class SaesmState { Exploring, Executing, Recovering };
const char* toString(SaesmState s);

struct SaesmEvent {
  TimeNs stamp = 0;
  SaesmState from = SaesmState::Exploring;
  SaesmState to = SaesmState::Exploring;
  std::string reason;
};

struct SaesmConfig {
  double safe_distance_m = 0.1;    // safe margin around the body along the path (§V-A)
  double t_back_m = 2.0;           // T_back: how far recovery retraces the last valid path
  double min_recovery_m = 0.6;     // … and at least how far before a new path may end it
  double trail_spacing_m = 0.1;    // the driven path is remembered at this spacing
  double trail_length_m = 40.0;    // … and this far back
  double goal_tolerance_m = 0.3;   // the path's end is reached this close
  double stall_timeout_s = 4.0;    // unverified space ahead that does not clear in this
                                   // long ends the execution
  double max_plan_offset_m = 1.0;  // plans made farther than this from the robot are stale
  double floor_z_m = 0.0;
  double obstacle_min_height_m = 0.1;   // the body band starts here above the floor
  double verified_free_fraction = 0.5;  // same rule as the planner's grid
  double start_free_radius_m = 1.2;     // around the first pose the low band the sensor cannot
                                        // see is taken as free (as the planner does)
  double partial_accept_m = 3.0;        // a plan blocked farther along than this is driven up to
                                        // the blockage (the planner re-routes meanwhile)
  double straight_turn_deg = 0.0;       // a path bending less than this at a vertex is driven
                                        // through it (pure pursuit): no turning circle there, as
                                        // at the planner's corridor nodes (20 with them; 0: a
                                        // circle at every vertex)

  template <class V>
  void visit(V& v) {
    v.field("safe_distance_m", safe_distance_m, "safe margin around the body on the path",
            cfg::Range{0, 2}, "m");
    v.field("t_back_m", t_back_m, "T_back: distance the recovery retraces", cfg::Range{0.1, 50},
            "m");
    v.field("min_recovery_m", min_recovery_m, "retraced before a new path may end a recovery",
            cfg::Range{0, 50}, "m");
    v.field("trail_spacing_m", trail_spacing_m, "spacing of the remembered driven path",
            cfg::Range{0.02, 1}, "m");
    v.field("trail_length_m", trail_length_m, "length of the remembered driven path",
            cfg::Range{1, 1000}, "m");
    v.field("goal_tolerance_m", goal_tolerance_m, "distance at which the path end is reached",
            cfg::Range{0.02, 5}, "m");
    v.field("stall_timeout_s", stall_timeout_s, "time unverified space ahead may block the path",
            cfg::Range{0.1, 600}, "s");
    v.field("max_plan_offset_m", max_plan_offset_m, "plans starting farther away are stale",
            cfg::Range{0.1, 50}, "m");
    v.field("floor_z_m", floor_z_m, "height of the floor", cfg::Range{-100, 100}, "m");
    v.field("obstacle_min_height_m", obstacle_min_height_m, "body band start above the floor",
            cfg::Range{0, 1}, "m");
    v.field("verified_free_fraction", verified_free_fraction,
            "share of a column's band that must be free to count as free", cfg::Range{0, 1}, "");
    v.field("start_free_radius_m", start_free_radius_m, "start area taken as free",
            cfg::Range{0, 10}, "m");
    v.field("partial_accept_m", partial_accept_m,
            "plans blocked beyond this are driven up to the blockage", cfg::Range{0.5, 1000}, "m");
    v.field("straight_turn_deg", straight_turn_deg,
            "bends below this need no turning circle (the robot drives through)", cfg::Range{0, 90},
            "deg");
  }
};

struct SaesmOutput {
  SaesmState state = SaesmState::Exploring;
  std::vector<Vec2> path;  // what to follow now (recovering: the trail, backwards)
  // Per vertex of `path`: the heading the segment ending there is stepped sideways at, NaN for
  // one driven along (Plan's PathPoint::sideways); empty when no segment is stepped.
  std::vector<double> yaw;
  bool steps = false;            // each held segment is a step of its own (Plan::lattice)
  bool reverse = false;          // drive it backwards (recovering)
  double progress_m = 0.0;       // robot's arc length along `path`
  double free_distance_m = 0.0;  // how far the robot may advance along `path` (verified free)
  bool hold = true;              // stop: nothing safe to follow
  bool exploration_complete = false;
  std::vector<SaesmEvent> events;  // transitions during this update
};

class Saesm {
 public:
  Saesm(const SaesmConfig& config, const RobotProfile& robot);

  // The planning task's newest plan; the next update() takes it.
  void onPlan(const Plan& plan);
  // Obstacles below the body band (the newest snapshot's; null: none): their columns count as
  // occupied in the path checks from the next update() on.
  void setLowObstacles(std::shared_ptr<const mapping::LowObstacleSet> low) {
    low_ = std::move(low);
  }
  // One tick of Algorithm 1 against the newest map.
  SaesmOutput update(TimeNs now, const Pose2& robot, const mapping::OccupancyMap& map);
  // The safety task's last-resort check found the body blocked along the path (a pseudo-
  // collision the corridor check did not see, e.g. the follower cutting a corner): the robot
  // retraces its last valid path (recovering) while a new plan is sought; blocked while
  // recovering, it explores again. Returns the transitions.
  std::vector<SaesmEvent> pathBlocked(TimeNs now, const std::string& reason,
                                      const mapping::OccupancyMap& map, const Pose2& robot);

  SaesmState state() const { return state_; }
  std::size_t recoveries() const { return recoveries_; }
  std::size_t rejectedPlans() const { return rejected_plans_; }
  // Sequence of the newest plan refused while looking for one (exploring or recovering), or
  // being driven when the safety task found the path blocked or the backward check unsafe.
  std::uint64_t lastRefusedSequence() const { return last_refused_seq_; }
  const std::deque<Vec2>& trail() const { return trail_; }

 private:
  // The columns the body sweeps along a path, each with the arc length it is first needed at,
  // and their band cell counts, kept current from the map's journal.
  struct Column {
    double s = 0.0;
    int x = 0, y = 0;  // its grid column (for what a refusal says)
    int occupied = 0;
    int free = 0;
    bool low = false;        // a low obstacle (counted in `occupied`)
    bool driven = false;     // under the robot or already driven over: free by evidence
    bool tolerated = false;  // occupied, already within the robot's safe margin (not its body)
                             // where the plan was accepted, and not ahead of the motion: the
                             // plan leads away from it (the safety task's contact check guards)
  };
  struct Corridor {
    std::vector<Vec2> path;
    std::vector<double> yaw;  // as SaesmOutput::yaw (empty: none stepped)
    std::vector<double> s;    // cumulative arc length at each vertex
    std::unordered_map<std::uint64_t, Column> columns;
    std::vector<const Column*> backward;  // the columns by arc length, from the path's end
    std::uint64_t map_version = 0;
    std::uint64_t low_version = 0;
    bool valid = false;
    double goal_tolerance_m = 0.0;  // > 0: the plan's (Plan::goal_tolerance_m), else the config's
    bool steps = false;             // Plan::lattice
  };

  void transition(SaesmState to, TimeNs now, std::string reason, SaesmOutput& out);
  // `margin_m`: around the body (< 0: the safe distance).
  // `turns`: the robot turns on the spot at the path's vertices (a planned path), as opposed to
  // a driven trail whose vertices it rounded smoothly.
  // `yaw`: as Corridor::yaw; a segment stepped sideways sweeps the body box holding its heading.
  void buildCorridor(Corridor& c, const std::vector<Vec2>& path, const mapping::OccupancyMap& map,
                     const Pose2& robot, bool turns = true, double margin_m = -1.0,
                     const std::vector<double>& yaw = {});
  void syncCorridor(Corridor& c, const mapping::OccupancyMap& map);
  double progressOn(const Corridor& c, const Vec2& p) const;
  // Backward check: walks the columns from the path's end towards the robot; returns false and
  // the arc length of the occupied column nearest the robot when one is ahead of it. Sets
  // `first_unverified` to the smallest arc length ahead whose column is not known free, and
  // `occupied_at` to the occupied column's centre.
  bool backwardCheck(const Corridor& c, double progress, double* occupied_s,
                     double* first_unverified, Vec2* occupied_at = nullptr) const;
  bool acceptPlan(const Plan& plan, const mapping::OccupancyMap& map, const Pose2& robot,
                  TimeNs now, SaesmOutput& out);
  void recordTrail(const Pose2& robot);
  // Marks the corridor's occupied columns the robot is already within the safe margin of, and
  // that the path's first segment does not head towards (see Column::tolerated).
  void tolerateMarginAtStart(Corridor& c, const Pose2& robot) const;
  void startRecovery(const mapping::OccupancyMap& map, const Pose2& robot);
  std::uint64_t columnKey(int x, int y) const {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) |
           static_cast<std::uint32_t>(y);
  }
  Vec2 columnCenter(std::uint64_t key) const {
    const int x = static_cast<int>(static_cast<std::int32_t>(key >> 32));
    const int y = static_cast<int>(static_cast<std::int32_t>(key & 0xffffffffu));
    return Vec2((x + 0.5) * res_, (y + 0.5) * res_);
  }
  bool columnFree(const Column& col) const {
    if (col.tolerated) return true;
    return col.occupied == 0 && (col.driven || col.free >= min_free_cells_);
  }

  SaesmConfig config_;
  RobotProfile robot_;
  int band_lo_ = 0, band_hi_ = 0, min_free_cells_ = 1;
  std::shared_ptr<const mapping::LowObstacleSet> low_;
  double res_ = 0.1;      // the map's resolution: a column's edge
  double front_m_ = 0.5;  // half body length + margin: how far the body reaches ahead
  SaesmState state_ = SaesmState::Exploring;
  bool has_plan_ = false;
  Plan pending_;
  std::uint64_t last_sequence_ = 0;
  Corridor corridor_;
  bool reverse_ = false;  // the accepted plan is driven backwards (an exit)
  bool complete_ = false;
  TimeNs stalled_since_ = -1;
  TimeNs recovery_started_ = 0;
  double recovery_start_progress_ = 0.0;
  std::deque<Vec2> trail_;
  std::deque<double> trail_yaw_;  // per trail point: the heading held while stepping sideways to
                                  // it (a legged base), NaN where the robot moved along it
  bool has_start_ = false;
  Vec2 start_ = Vec2::Zero();
  std::size_t recoveries_ = 0;
  std::size_t rejected_plans_ = 0;
  std::uint64_t last_refused_seq_ = 0;
  std::uint64_t accepted_seq_ = 0;  // sequence of the plan the corridor was built from
  bool reject_reported_ = false;    // a refused plan was logged since the last transition
  std::vector<mapping::CellChange> changes_;
};

}  // namespace vantage::planning
