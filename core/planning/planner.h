// The hierarchical planner (§IV-C, §IV-D, the SAESM's exploring state): the firmware's
// `planning` task calls plan() once per cycle with the newest map snapshot, the object
// summaries, the robot pose and the time; one cycle syncs the planner's map mirror from the
// change journal (frontiers included), maintains the dense PRM (AGC sampling, pruning inside the
// LPH), refreshes stale information gains and semantic viewpoints, runs PDLS in the active
// regions of the LPH, orders all selected viewpoints with the ATSP and returns the A* path to
// the first one. Pure: no threads, clocks or I/O; deterministic for a given seed and input.
//
// `planner:` selects the method on the same components: ours (PDLS + ATSP), lgs (the paper's
// local greedy-gain sampler ablation), nbv (next-best-view: the single best gain per travel
// time, no ATSP), frontier (TARE/FUEL-style geometric coverage + ATSP, no semantic viewpoints).
// `aggressive: false` is the No-AGC ablation (PRM in known free space only).
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "core/common/config_fields.h"
#include "core/common/time.h"
#include "core/mapping/low_obstacles.h"
#include "core/mapping/object_summary.h"
#include "core/mapping/occupancy_map.h"
#include "core/planning/atsp.h"
#include "core/planning/first_lock.h"
#include "core/planning/lattice.h"
#include "core/planning/pdls.h"
#include "core/planning/plan.h"
#include "core/planning/planning_grid.h"
#include "core/planning/prm.h"
#include "core/planning/rng.h"
#include "core/planning/semantic.h"
#include "core/robot/profile.h"
#include "core/sensors/panorama.h"

namespace vantage::planning {

struct SensorModelConfig {
  double range_m = 8.0;    // effective LiDAR range used for information gain (§V-A)
  double vfov_deg = 45.0;  // vertical field of view (OS-1-128: 45°)
  int ig_azimuths = 60;    // coarse IG rays around
  int ig_elevations = 6;   // … and across the vertical field of view

  template <class V>
  void visit(V& v) {
    v.field("range_m", range_m, "effective sensor range for information gain", cfg::Range{0.5, 100},
            "m");
    v.field("vfov_deg", vfov_deg, "vertical field of view", cfg::Range{1, 180}, "deg");
    v.field("ig_azimuths", ig_azimuths, "information-gain rays around", cfg::Range{4, 4096}, "");
    v.field("ig_elevations", ig_elevations, "information-gain rays across the vertical FOV",
            cfg::Range{1, 512}, "");
  }
};

struct GeometricConfig {
  double spacing_m = 1.5;        // controlled density of geometric viewpoints (upper PRM level)
  double reach_m = 0.6;          // a viewpoint counts as visited this close
  int ig_budget_per_cycle = 60;  // IG ray casts per cycle at most (nearest stale first)
  double ig_refresh_fraction = 0.25;  // recompute IG when this share of it may have changed …
  double ig_refresh_min_cells = 20;   // … and at least this many cells became known near it
  int frontier_max_attempts = 2;      // visits that left a frontier bin unresolved before it is
                                      // deemed unobservable (V_res)

  template <class V>
  void visit(V& v) {
    v.field("spacing_m", spacing_m, "spacing of geometric viewpoints sub-sampled from the PRM",
            cfg::Range{0.2, 20}, "m");
    v.field("reach_m", reach_m, "distance at which a viewpoint counts as visited",
            cfg::Range{0.05, 5}, "m");
    v.field("ig_budget_per_cycle", ig_budget_per_cycle, "IG ray casts per cycle",
            cfg::Range{1, 1e6}, "");
    v.field("ig_refresh_fraction", ig_refresh_fraction, "IG share that triggers a recompute",
            cfg::Range{0, 1}, "");
    v.field("ig_refresh_min_cells", ig_refresh_min_cells, "newly known cells that trigger one",
            cfg::Range{0, 1e9}, "cells");
    v.field("frontier_max_attempts", frontier_max_attempts,
            "visits before an unresolved frontier bin is dropped", cfg::Range{1, 100}, "");
  }
};

struct RegionConfig {
  double grid_size_m = 15.0;  // exploration region edge (15 m large scenes, 5 m construction,
                              // 10 m lobby; §V-A)
  double lph_half_m = 10.0;   // Local Planning Horizon: a box of ± this around the robot

  template <class V>
  void visit(V& v) {
    v.field("grid_size_m", grid_size_m, "exploration region edge", cfg::Range{1, 500}, "m");
    v.field("lph_half_m", lph_half_m, "half-size of the local planning horizon", cfg::Range{1, 500},
            "m");
  }
};

struct GlobalConfig {
  double time_cost_c = 1.0;      // c in C_ij = c · ‖VP_i − VP_j‖ / v
  double hysteresis = 0.15;      // the previous first viewpoint's C_0k is discounted by this share
  double link_m = 1.0;           // a non-PRM viewpoint links to PRM nodes this close
  double semantic_link_m = 2.5;  // … a semantic one this close (it may stand in a narrow gap)
  // Semantic viewpoints may stand where the robot cannot turn (a gap narrower than its turning
  // circle between an object and a wall): they need the body clearance only, are reached
  // straight from their PRM node, and left by an exit.
  bool narrow_viewpoints = true;
  double exit_max_m = 3.0;    // an exit drives straight at most this far to where it can turn
  double exit_min_m = 0.5;    // ... and at least this far (the SAESM goal tolerance is 0.3 m)
  double exit_turn_deg = 50;  // ... taken when the path would start with a larger turn
  // Where it cannot turn and its path leads off behind it (within exit_turn_deg of straight
  // back), the robot drives the path backwards rather than straight along its heading: in a
  // corridor narrower than its turning circle a body standing askew would meet the wall on a
  // straight line; on the path it is steered back to the corridor's middle. Off by default:
  // alone it measured worse on the construction site (VP 132/160 over seeds 1-4 against 139,
  // 262 s against 237 s a mission); with prm.corridor_nodes and safety.saesm.straight_turn_deg
  // 141 against 139, but 318 s a mission.
  bool reverse_along_path = false;
  // A robot that steps sideways (RobotProfile::lateral_speed_max_mps > 0, Spot) reaches a
  // narrow semantic viewpoint no straight drive gets to — a strip beside an object that the
  // body fits only lengthwise, open on its long side — by turning where it can (at most
  // exit_max_m away) and stepping in holding that heading, the body box swept along the step
  // checked against the map; and it leaves such a place stepping out the same way. Wheeled
  // bases never do. Over seeds 1–4 Spot observed 142 of 160 sectors on the construction site
  // (139 without) in 299 s a mission (237 s), and 296 of 316 in the lobby (289) in 594 s
  // (565 s).
  bool sidestep = true;
  double sidestep_tolerance_m = 0.15;  // a sideways step's end is reached this close (the
                                       // follower's goal tolerance: the strip is narrow)
  int refused_plans = 3;               // a viewpoint whose plans the SAESM refused this often is
                                       // abandoned (the roadmap and the body check disagree there)
  int unreachable_cycles = 20;         // a viewpoint unreachable this many cycles is abandoned …
  int min_component_nodes = 30;        // … while the robot reaches at least this many PRM nodes
  double pocket_m = 3.0;  // ... and it lies this close to a node the robot reaches (a pocket)
  // Boxed in (no viewpoint reachable) this long in all, through the SAESM's recoveries and
  // exits (time with a path counts back at half the rate), the robot abandons the viewpoints
  // it cannot reach: where recovering does not mend
  // the roadmap, the mission ends rather than loop until its time limit. 0 = never.
  double stuck_abandon_s = 60.0;
  // The first viewpoint of the tour whose path has not become 0.5 m shorter in this long is
  // abandoned: the robot goes back and forth without getting there (exits in turns, a gap
  // it enters and leaves). 0 = never.
  double chase_timeout_s = 45.0;
  // A viewpoint that becomes the first again soon after it was replaced (two viewpoints taking
  // turns) is kept first this long. 0 = never.
  double flip_lock_s = 30.0;
  // Before exploration is declared complete, a sector whose viewpoint was abandoned (not
  // reachable, not getting closer, refused) is tried again this many times, from a candidate
  // the roadmap reaches now: it was often abandoned early, on a map that showed the way to it
  // half seen. 0 = never.
  int revive_abandoned = 1;
  // … for at most this long after they were tried again: then what is still not observed is
  // given up and exploration is complete.
  double revive_timeout_s = 120.0;
  // A robot boxed in (its roadmap component below min_component_nodes) when the abandoned
  // sectors are due to be tried again would find that the roadmap reaches none of them and give
  // them all up at once: they wait (the SAESM recovering) while it stays boxed in, at most this
  // long, and are then tried from wherever it is. 0 = never wait.
  double revive_wait_s = 60.0;
  // A region outside the LPH keeps its last selection; a viewpoint abandoned there leaves it.
  // With this, a region left with nothing gets a stand-in the tour heads to at once (an
  // abandoned stand-in gives up the region's frontier and sectors). Without it (the default)
  // the region waits until the robot passes by, and gets its stand-in only when nothing else
  // is left to visit. Measured when the abandoned viewpoint still stayed in the selection, the
  // waiting was faster (office 1539 s against 1731 s, factory VP 73/88 against 60/88 at its
  // limit, lobby 413.8 s against 415.3 s; construction and warehouse identical).
  bool reroute_abandoned_regions = false;
  AtspConfig atsp = plannerAtsp();  // re-solved every cycle: a smaller kick budget suffices

  static AtspConfig plannerAtsp() {
    AtspConfig a;
    a.max_kicks = 400;
    return a;
  }

  template <class V>
  void visit(V& v) {
    v.field("time_cost_c", time_cost_c, "time-cost coefficient c of viewpoint-to-viewpoint costs",
            cfg::Range{0.01, 100}, "");
    v.field("hysteresis", hysteresis, "discount on the previous first viewpoint",
            cfg::Range{0, 0.9}, "");
    v.field("link_m", link_m, "viewpoints link to PRM nodes this close", cfg::Range{0.1, 10}, "m");
    v.field("semantic_link_m", semantic_link_m, "semantic viewpoints link to PRM nodes this close",
            cfg::Range{0.1, 10}, "m");
    v.field("narrow_viewpoints", narrow_viewpoints,
            "semantic viewpoints need the body clearance only (reached and left straight)");
    v.field("exit_max_m", exit_max_m,
            "a robot that cannot turn where it stands drives straight this far at most",
            cfg::Range{0, 20}, "m");
    v.field("exit_turn_deg", exit_turn_deg,
            "a path starting with a larger turn where the robot cannot turn begins with an exit",
            cfg::Range{0, 180}, "deg");
    v.field("exit_min_m", exit_min_m, "shortest exit drive", cfg::Range{0, 5}, "m");
    v.field("reverse_along_path", reverse_along_path,
            "a robot that cannot turn drives a path leading off behind it backwards");
    v.field("sidestep", sidestep,
            "a base that steps sideways reaches narrow viewpoints (and leaves them) sideways");
    v.field("sidestep_tolerance_m", sidestep_tolerance_m, "a sideways step ends this close",
            cfg::Range{0.02, 1}, "m");
    v.field("refused_plans", refused_plans,
            "refusals by the safety task after which a viewpoint is abandoned", cfg::Range{1, 1e6},
            "");
    v.field("unreachable_cycles", unreachable_cycles,
            "cycles before an unreachable viewpoint is abandoned", cfg::Range{1, 1e6}, "");
    v.field("min_component_nodes", min_component_nodes,
            "PRM nodes the robot must reach for viewpoints to be abandoned", cfg::Range{1, 1e6},
            "");
    v.field("pocket_m", pocket_m,
            "an unreachable viewpoint is abandoned only this close to a reachable node",
            cfg::Range{0.1, 100}, "m");
    v.field(
        "chase_timeout_s", chase_timeout_s,
        "the first viewpoint is abandoned when its path got no shorter in this long (0 = never)",
        cfg::Range{0, 1e6}, "s");
    v.field("revive_abandoned", revive_abandoned,
            "times an abandoned sector is tried again before exploration is complete",
            cfg::Range{0, 100}, "");
    v.field("revive_timeout_s", revive_timeout_s,
            "sectors tried again and still not observed after this long are given up",
            cfg::Range{0, 1e6}, "s");
    v.field("revive_wait_s", revive_wait_s,
            "abandoned sectors wait at most this long for a boxed-in robot to get free before "
            "they are tried again (0 = never wait)",
            cfg::Range{0, 1e6}, "s");
    v.field("stuck_abandon_s", stuck_abandon_s,
            "boxed in this long without a path, unreachable viewpoints are abandoned (0 = never)",
            cfg::Range{0, 1e6}, "s");
    v.field("reroute_abandoned_regions", reroute_abandoned_regions,
            "a region outside the LPH whose kept selection was abandoned gets a stand-in at "
            "once (else only when nothing else is left to visit)");
    v.section("atsp", atsp);
  }
};

// The last sweep (core/planning/lattice.h): when exploration is otherwise complete, each sector
// of a model still not observed is tried once more on the (x, y, heading) lattice, which turns
// part of the way where the whole turning circle does not fit, drives in and backs out, and
// (Spot) steps sideways: the robot drives on the roadmap to where the lattice starts, then
// along the lattice path into the sector's observation space. It only adds to a mission: the
// exploration before it is the same.
struct SweepConfig {
  bool enabled = false;
  double window_m = 1.5;   // the search window: the observation spaces and this far beyond
  double margin_m = 0.05;  // a goal stands this far inside the observation space
  // A goal deeper inside is better: one depth_m further in is worth depth_cost_s of the
  // lattice's time (the model's box, and so its spaces, is only as good as a voxel; the robot
  // stops within tolerance_m of the goal).
  double depth_m = 0.3;
  double depth_cost_s = 4.0;
  int deeper = 2;  // after a dwell in vain at the end, tries that go this much deeper each
  double deeper_m = 0.1;
  // A sector the model counts observed only from places nearer than this to its space's edges
  // is tried too, after all the others, for a goal this much deeper (0: not). The model's box is
  // only as good as a voxel, and with it the space's bounding rays.
  double edge_m = 0.0;
  double tolerance_m = 0.05;  // the lattice path's end is reached this close
  // A lattice move where the body box grown by clearance_m meets a blocked column costs
  // (1 + clearance_cost) times its time (LatticeBody; 0: not): the path keeps off the obstacles
  // where there is room, so that a cell the map adds beside it does not have it refused.
  double clearance_m = 0.1;
  double clearance_cost = 0.0;
  // An attempt (the way there and the lattice path) ends after this, or once a lattice path it
  // drives has had half as long again as the lattice's time for it, and dwell_s, if later, and
  // the robot got no further along it in stall_s.
  double timeout_s = 60.0;
  double stall_s = 15.0;  // … or when the way there got no shorter for this long
  // The whole sweep ends once it has held the plan this long, tried or not: the time exploration
  // takes over in between (something new to see turned up) does not count. (A mission's time
  // limit must not catch it: deadline_s.)
  double budget_s = 150.0;
  int attempts = 1;  // per sector
  // Where no goal with at most semantic.max_occluded_fraction of the model hidden is reached (or
  // none is there), the goals may hide up to this much of it (0: off). Between a desk's panels
  // the view of a chair is a gap in them; the detector needs only part of it (a sector counts
  // observed from any valid detection).
  double fallback_occluded_fraction = 0.0;
  // Columns that turn occupied in the map's changes after the sweep began block the lattice
  // too, not only those occupied when it solves (false): a cell that flickers between two solves
  // had the safety task refuse a lattice path through it. Off: it reached the office's chair 12's
  // sector 0 but lost more than it gained (docs/experiments.md).
  bool keep_flickers = false;
  // Where the lattice from the robot reaches none of a sector's goal places from the roadmap,
  // solve once more on a lattice half a cell over in x and y (the roadmap takes the robot to
  // where the lattice starts, wherever that is): the lattice's points lie at multiples of its
  // resolution from the robot, and where the body fits into the space only along a strip
  // narrower than that, all of them may miss it (the office's chair 13, sector 2).
  bool entry_shift = false;
  int solves_per_cycle = 2;    // lattice searches one planning cycle may run at most
  double reach_robot_m = 5.0;  // a robot this close to the window is taken into it
  // Not a setting: the mission time (PlanInput::stamp) by which the sweep ends, 0: none. The
  // firmware sets it a minute before mission.max_mission_time_s.
  double deadline_s = 0.0;

  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled,
            "when exploration is done, try the sectors left on the (x, y, heading) lattice");
    v.field("window_m", window_m, "lattice window beyond the observation spaces", cfg::Range{0, 10},
            "m");
    v.field("margin_m", margin_m, "a lattice goal stands this far inside the observation space",
            cfg::Range{0, 2}, "m");
    v.field("depth_m", depth_m, "a lattice goal this much deeper inside is preferred",
            cfg::Range{0, 2}, "m");
    v.field("depth_cost_s", depth_cost_s, "what depth_m deeper is worth of the lattice's time",
            cfg::Range{0, 100}, "s");
    v.field("deeper", deeper, "after a dwell in vain, lattice paths this many times deeper",
            cfg::Range{0, 10}, "");
    v.field("deeper_m", deeper_m, "how much deeper each of those goes", cfg::Range{0, 1}, "m");
    v.field("edge_m", edge_m, "sectors observed only this near their space's edges are tried too",
            cfg::Range{0, 1}, "m");
    v.field("tolerance_m", tolerance_m, "a lattice path's end is reached this close",
            cfg::Range{0.02, 1}, "m");
    v.field("clearance_m", clearance_m,
            "lattice moves with less room than this about the body cost clearance_cost more",
            cfg::Range{0, 1}, "m");
    v.field("clearance_cost", clearance_cost,
            "what a lattice move short of clearance_m costs more, a share of its time",
            cfg::Range{0, 100}, "");
    v.field("timeout_s", timeout_s, "an attempt on the lattice ends after this",
            cfg::Range{1, 3600}, "s");
    v.field("stall_s", stall_s, "an attempt ends when its way there got no shorter this long",
            cfg::Range{1, 3600}, "s");
    v.field(
        "budget_s", budget_s,
        "the whole sweep ends once it held the plan this long (exploration's turns not counted)",
        cfg::Range{1, 36000}, "s");
    v.field("attempts", attempts, "lattice attempts per sector", cfg::Range{1, 10}, "");
    v.field("fallback_occluded_fraction", fallback_occluded_fraction,
            "where no goal hiding less of the model is reached, goals may hide this much (0: off)",
            cfg::Range{0, 1}, "");
    v.field("keep_flickers", keep_flickers,
            "columns that turn occupied between two lattice solves block the next one too");
    v.field("entry_shift", entry_shift,
            "where the lattice reaches no goal from the roadmap, one more half a cell over");
    v.field("solves_per_cycle", solves_per_cycle, "lattice searches per planning cycle",
            cfg::Range{1, 100}, "");
    v.field("reach_robot_m", reach_robot_m, "a robot this close to the window is taken into it",
            cfg::Range{0, 100}, "m");
  }
};

struct PlannerConfig {
  std::string planner = "ours";      // ours | lgs | nbv | frontier
  bool aggressive = true;            // AGC; false = the No-AGC ablation
  double safe_distance_m = 0.1;      // §V-A
  double expected_speed_mps = 0.0;   // v (0 = the robot profile's cruise maximum)
  double expected_turn_radps = 0.0;  // ω (0 = the profile's fast turn rate)
  double start_free_radius_m = 1.2;  // the start footprint the sensor cannot see is assumed free
  double semantic_weight = 200.0;    // lgs/nbv: IG cells a pending sector is worth
  std::uint64_t seed = 1;
  GridConfig grid;
  PrmConfig prm;
  SensorModelConfig sensor;
  GeometricConfig geometric;
  SemanticConfig semantic;
  PdlsConfig pdls;
  RegionConfig regions;
  GlobalConfig global;
  SweepConfig sweep;

  template <class V>
  void visit(V& v) {
    v.field("planner", planner, "method", cfg::Choices{"ours", "lgs", "nbv", "frontier"});
    v.field("aggressive", aggressive, "aggressive graph construction (AGC)");
    v.field("safe_distance_m", safe_distance_m, "safe distance around the body", cfg::Range{0, 2},
            "m");
    v.field("expected_speed_mps", expected_speed_mps, "v: expected speed (0 = profile)",
            cfg::Range{0, 10}, "m/s");
    v.field("expected_turn_radps", expected_turn_radps, "omega: expected turn rate (0 = profile)",
            cfg::Range{0, 10}, "rad/s");
    v.field("start_free_radius_m", start_free_radius_m,
            "start area assumed free (below the sensor's view)", cfg::Range{0, 10}, "m");
    v.field("semantic_weight", semantic_weight, "lgs/nbv: gain of a pending sector",
            cfg::Range{0, 1e9}, "cells");
    v.field("seed", seed, "seed of the PRM sampling and ATSP kicks", cfg::Range{0, 1e18}, "");
    v.section("grid", grid);
    v.section("prm", prm);
    v.section("sensor", sensor);
    v.section("geometric", geometric);
    v.section("semantic", semantic);
    v.section("pdls", pdls);
    v.section("regions", regions);
    v.section("global", global);
    v.section("sweep", sweep);
  }
  std::string validate() const {
    // Cells change only within sensor range of the robot; a horizon at least that large makes
    // every region whose frontier changed one that PDLS samples again.
    if (regions.lph_half_m < sensor.range_m)
      return "regions.lph_half_m must be at least sensor.range_m";
    if (semantic.sectors.count < 1) return "semantic.sectors.count must be at least 1";
    return "";
  }
};

struct PlanInput {
  // Newest map snapshot; null when the caller fed changes through applyChanges() instead.
  const mapping::OccupancyMap* map = nullptr;
  // Obstacles below the body band (null: none known); blocked columns count as occupied.
  const mapping::LowObstacleSet* low = nullptr;
  std::span<const mapping::ObjectSummary> objects;
  Pose2 robot;
  double speed_mps = 0.0;  // forward speed (odometry B_v.x): turning away from the motion first
                           // costs the time to stop
  TimeNs stamp = 0;
  // The safety task's SAESM refused plans up to this sequence (its path check found the path
  // blocked where the roadmap thought it clear): their first viewpoints count a refusal each.
  std::uint64_t refused_plan = 0;
};

class Planner {
 public:
  Planner(const PlannerConfig& config, const RobotProfile& robot, const PanoramaModel& pano = {},
          double map_resolution_m = 0.1);

  Plan plan(const PlanInput& in);
  // Feeds map changes to the mirror directly (tests, replays).
  void applyChanges(std::span<const CellChange> changes) { applyToGrid(changes); }

  const PlannerConfig& config() const { return config_; }
  const PlanningGrid& grid() const { return grid_; }
  PlanningGrid& mutableGrid() { return grid_; }
  const Prm& prm() const { return prm_; }
  double speed() const { return v_; }
  double turnRate() const { return w_; }
  // T along a path (Eq. 5): heading change / ω + distance / v, from heading yaw0.
  double travelTime(const std::vector<Vec2>& path, double yaw0, double speed0 = 0.0) const;

 private:
  struct GeoVp {
    int node = -1;
    bool computed = false;
    double ig = 0.0;
    std::vector<int> bins;
    std::uint64_t known_sum = 0;
    bool spent = false;
    double ig_at_spent = 0.0;
  };
  struct SectorState {
    std::optional<SemanticViewpoint> vp;
    int attempts = 0;
    // Robot currently within reach (attempts count on entry; with semantic.visit_in_space on
    // entering the observation space, or after 2 · dwell_s outside it).
    bool inside = false;
    TimeNs inside_since = 0;
    bool in_space = false;    // this visit stood inside the sector's observation space
    int visits_in_space = 0;  // visits that did
    bool announced = false;   // removal reported
    int abandoned = 0;        // times its viewpoint was abandoned
    int revived = 0;          // times it was tried again since (global.revive_abandoned)
  };
  struct ObjectState {
    int observations = -1;
    Aabb3 box;
    TimeNs sampled_at = 0;
    std::vector<SectorState> sectors;
  };
  struct Target {
    PlanViewpoint vp;
    int node = -1;  // PRM node the path goes through
    // A narrow semantic viewpoint far from every node: where the robot can turn on the way in
    // straight from it (node → approach → viewpoint).
    std::optional<Vec2> approach;
    // With global.sidestep: the heading the robot turns to at the approach point and holds
    // while it steps from there to the viewpoint.
    std::optional<double> sidestep_yaw;
    int geo_cell = -1;  // geometric viewpoint cell, or -1
    std::vector<int> bins;
  };
  struct Region {
    std::vector<Target> selection;
    bool sampled = false;
    // Outside the LPH, its kept selection lost its last viewpoint to abandon(): no stand-in
    // until nothing else is left to visit (or the robot passes by and samples it again).
    bool waiting = false;
    bool revisit = false;  // has its stand-in from waiting: abandoned, it gives the sectors up
  };

  void syncMap(const PlanInput& in, Plan& plan);
  // Brings the mirror's low-obstacle columns to in.low (all again after a rescan).
  void syncLow(const PlanInput& in);
  void bookkeepVisits(const Vec2& robot, TimeNs stamp, Plan& plan);
  void updateGeometric(const Vec2& robot, const Vec2& lo, const Vec2& hi, Plan& plan);
  void updateSemantic(std::span<const mapping::ObjectSummary> objects, const Vec2& robot,
                      TimeNs stamp, const PrmTree& tree, Plan& plan);
  // Gives abandoned sectors their next try (global.revive_abandoned); true when any.
  bool reviveAbandoned(TimeNs stamp, Plan& plan);
  // Whether reviveAbandoned would give this sector (any sector) a next try.
  bool revivable(const SectorState& s) const;
  bool anyRevivable() const;
  std::vector<SemanticTarget> semanticTargets() const;
  // p stands in sector m's observation space of an object with this model box, narrowed by a
  // voxel at both radii (innerSectors): where a view counts for the model, so for the object.
  bool inSectorSpace(const Aabb3& box, const Vec2& p, int m) const;
  std::uint64_t knownSumAround(const Vec2& p) const;
  double computeIg(const Vec2& p, std::vector<int>* bins) const;
  int regionOf(const Vec2& p) const;
  Vec2 regionLo(int r) const;
  Vec2 regionHi(int r) const;
  void liveFrontier(int region, std::vector<FrontierBin>& out) const;
  // The reachable PRM node within radius_m (0: global.link_m) linked to p by a valid edge.
  int linkNode(const Vec2& p, const PrmTree& tree, double radius_m = 0.0) const;
  // How far the body's front reaches beyond a point it drives to straight, past the body
  // clearance checked there (the turning radius less the body radius).
  double frontOverhang() const;
  // A semantic viewpoint's node: linkNode, else (a viewpoint in a gap narrower than the turning
  // circle, no node near its mouth) the first place along one of the straight lines out of it
  // (at most global.exit_max_m long, so that the exit leaves the same way) where the robot can
  // turn, linked to a reachable node, as *approach.
  int linkSemantic(const Vec2& p, const PrmTree& tree, std::optional<Vec2>* approach) const;
  // Of the reachable nodes a valid edge links to q, the one whose roadmap path to q plus leg_m
  // costs less than *best, which it then lowers; -1 when none does.
  int cheapestLink(const Vec2& q, const PrmTree& tree, double leg_m, double* best) const;
  // With global.sidestep and a base that steps sideways: a place at most exit_max_m from p
  // where the robot can turn, linked to a reachable node, from which the body holding some
  // heading (*yaw) steps to p clear of the map; the node, or -1.
  int linkSidestep(const Vec2& p, const PrmTree& tree, std::optional<Vec2>* approach,
                   std::optional<double>* yaw) const;
  bool sidestepping() const {
    return config_.global.sidestep && config_.global.narrow_viewpoints &&
           robot_.lateral_speed_max_mps > 0.0;
  }
  // A semantic target's node (linkSemantic for one serving a revived sector, else linkNode);
  // where there is none, linkSidestep's.
  int linkTarget(Target& t, const PrmTree& tree) const;
  // semantic.link_members: t (the registration cell st, its centre not linked) is re-aimed at
  // the best-scoring member the roadmap links to; t is left as it is where none is.
  void linkMember(const SemanticTarget& st, const PrmTree& tree, Target& t) const;
  // The body box (the safe distance included) stepped from a to b holding `yaw` is clear.
  bool stepClear(const Vec2& a, const Vec2& b, double yaw) const;
  // Whether a semantic viewpoint serves a sector that is being tried again.
  bool servesRevived(const PlanViewpoint& vp) const;
  bool viewpointValid(const Vec2& p) const;
  // Where the robot cannot turn on the spot: the straight drive along its heading (forwards or
  // backwards, the shorter) to the nearest place where it can. False when there is none.
  bool exitPlan(const PlanInput& in, Plan& plan, const Vec2* avoid_dir = nullptr);
  // Abandons the first viewpoint when its path stopped getting shorter (chase_timeout_s).
  void chaseFirst(const Target& t, const std::vector<Vec2>& path, TimeNs stamp, Plan& plan);
  void maybeExit(const PlanInput& in, Plan& plan);
  // Where the robot cannot turn and the path leads off behind it: drive it backwards. True when
  // it does (the plan is then no exit).
  bool reverseAlongPath(const PlanInput& in, Plan& plan, bool cannot_turn);
  // plan.path from a polyline, split where it enters or leaves verified free space. With
  // `last_sideways`, its last segment is stepped sideways holding that heading.
  void setPath(Plan& plan, const std::vector<Vec2>& raw,
               std::optional<double> last_sideways = std::nullopt) const;
  std::int64_t keyOf(const Vec2& p) const;
  // `stalled`: the robot kept driving towards it without getting closer (a braking loop, a body
  // pressed against something), which is not evidence that it cannot be reached.
  void abandon(const Target& t, TimeNs stamp, Plan& plan, const std::string& why = "",
               bool stalled = false);
  std::vector<Vec2> pathToTarget(const Target& t, const PrmTree& tree) const;
  // The last sweep (SweepConfig): true when it made this cycle's plan. `start_new`: nothing else
  // is left, so a new attempt may start (else only the one under way goes on).
  bool sweep(const PlanInput& in, const PrmTree& tree, Plan& plan, bool start_new);
  // The lattice around an object model for one of its sectors, solved, with its goal count;
  // its goals `deeper_m` further inside than the margin. `objects`' voxels block columns.
  std::unique_ptr<Lattice> sweepLattice(const mapping::ObjectSummary& o, int m, const Vec2& origin,
                                        int* goals, std::span<const mapping::ObjectSummary> objects,
                                        double deeper_m = 0.0, double max_occluded = -1.0);

  PlannerConfig config_;
  RobotProfile robot_;
  PanoramaModel pano_;
  double v_, w_;
  double sensor_z_, camera_z_;
  PlanningGrid grid_;
  Prm prm_;
  Rng rng_;
  PlanningGrid::RayTable rays_;
  bool started_ = false;
  bool exiting_ = false;    // the previous plan was an exit (its event is said once)
  bool reversing_ = false;  // the previous plan was driven backwards (its event is said once)
  Vec2 last_step_in_ = Vec2::Constant(1e300);  // the viewpoint last stepped into (said once)
  bool has_exit_end_ = false;
  Vec2 exit_end_ = Vec2::Zero();  // where the last exit ended
  // The last exit taken with no path anywhere: where it started and its direction. Needed
  // again from there, the next one goes the other way (the first led into a dead end).
  bool has_dead_end_exit_ = false;
  Vec2 dead_end_start_ = Vec2::Zero(), dead_end_dir_ = Vec2::Zero();
  // Boxed in: seconds without a reachable viewpoint, leaking while there is one (see plan()).
  double boxed_s_ = 0.0;
  TimeNs revived_at_ = -1;  // when abandoned sectors were last tried again (-1: never)
  // Since when abandoned sectors wait to be tried again because the robot is boxed in (a
  // roadmap component below global.min_component_nodes; -1: not waiting).
  TimeNs revive_wait_since_ = -1;
  TimeNs last_plan_stamp_ = -1;
  std::uint64_t map_version_ = 0;
  std::vector<std::int64_t> low_applied_;  // packed column keys set in the mirror, sorted
  std::uint64_t low_version_ = 0;
  std::uint64_t sequence_ = 0;
  TimeNs last_prune_ = 0;
  std::vector<CellChange> changes_;
  // Geometric viewpoints by cell of the spacing grid.
  int vnx_ = 0, vny_ = 0;
  std::unordered_map<int, GeoVp> geo_;
  std::vector<std::uint8_t> bin_attempts_;
  std::map<int, ObjectState> objects_;
  int rnx_ = 0, rny_ = 0;
  std::vector<Region> regions_;
  // Per region: stand-ins abandoned for a stall so far (kept across the region's resets, so that
  // only the first one keeps its frontier).
  std::vector<std::uint8_t> region_stalls_;
  Vec2 previous_first_ = Vec2::Constant(1e300);
  std::unordered_map<std::int64_t, int> unreachable_;  // viewpoint position → cycles unreachable
  std::unordered_map<std::int64_t, int> refused_;      // viewpoint position → plans refused
  struct Chase {
    double best_m;     // shortest path to it seen while it was the first viewpoint
    TimeNs since;      // when that path got 0.5 m shorter last
    TimeNs last_seen;  // when it was the first viewpoint last
  };
  std::unordered_map<std::int64_t, Chase> chase_;            // first viewpoints by position
  FirstLock first_lock_{0.0};                                // flip_lock_s (set in the constructor)
  std::deque<std::pair<std::uint64_t, Vec2>> recent_first_;  // (plan sequence, first viewpoint)
  std::uint64_t refused_seen_ = 0;
  struct Sweep {
    bool active = false;
    int object = -1, sector = -1;
    TimeNs started = 0;
    std::uint64_t first_sequence = 0;  // its first plan (a refusal from then on ends it)
    std::optional<LatticePath> path;   // the lattice path, once the robot stands where it starts
    std::optional<Vec2> entry;         // where the roadmap takes the robot to start it
    TimeNs arrived = -1;               // at the path's end since
    std::size_t segment = 0;           // the path's segment the robot is on (0: to steps[0])
    bool emitted = false;              // the path went out in a plan (the next ones keep it)
    int refusals = 0;                  // plans of it the safety task refused (robot no nearer)
    double refused_left_m = 1e300;     // the way left on the lattice path at the last refusal
    int deeper = 0;                    // lattice paths deeper in after a dwell in vain
    int entries = 0;                   // places it started from again, the roadmap changed
    double depth_m = 0.0;              // its goals' depth beyond margin_m (edge_m: observed at
                                       // the edge only)
    double max_occluded = -1.0;        // its goals' occlusion limit (< 0: the semantic one)
    double best_m = 1e300;             // the shortest way to where the lattice starts so far
    TimeNs best_at = 0;                // … when it got that short
    TimeNs last_cycle = -1;            // the last cycle the sweep planned in
    TimeNs due = 0;                    // it ends, not observed, after this (timeout_s, or the
                                       // time its lattice path needs) …
    double left_m = 1e300;             // … unless the way left on its lattice path got shorter
    TimeNs left_at = 0;                // (by 0.2 m) within stall_s: the shortest, and when
    // Where no lattice path led on from where the robot stood: the solves still to try, from a
    // point shift_m along its heading, with goals hiding up to max_occluded of the model.
    struct Retry {
      double shift_m = 0.0;
      double max_occluded = -1.0;
    };
    std::vector<Retry> retries;
    std::size_t next_retry = 0;
    std::string no_path_why;  // why the solve from the robot found none
  };
  Sweep sweep_;
  struct Backout {  // the way an attempt's lattice path came, back out of where it ended
    LatticePath path;
    std::size_t segment = 0;
    bool emitted = false;
    std::uint64_t first_sequence = 0;
  };
  std::optional<Backout> backout_;
  bool sweep_begun_ = false;  // exploration was done once, and the sweep began
  // The time the sweep held the plan since (budget_s counts that), and its last cycle.
  double sweep_spent_s_ = 0.0;
  TimeNs sweep_last_cycle_ = -1;
  // The robot's pose (x, y, yaw) at the last cycle, and whether it stood still since.
  TimeNs last_stamp_ = -1;
  Vec3 last_pose_ = Vec3::Zero();
  bool stopped_ = false;
  std::map<std::pair<int, int>, int> swept_;  // (object, sector) → lattice attempts made
  // Columns (x << 32 | y) seen occupied since the sweep began: in the lattice windows when they
  // were solved, and (SweepConfig::keep_flickers) any that turned occupied in the map's changes
  // since.
  std::unordered_set<std::int64_t> sweep_occupied_;
  std::vector<std::array<int, 2>> turned_occupied_;
  // The map's changes into the mirror, and the columns they turn occupied into sweep_occupied_
  // once the sweep began.
  void applyToGrid(std::span<const CellChange> changes);
};

}  // namespace vantage::planning
