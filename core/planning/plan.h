// What one planning cycle hands to the rest of vantage: the path to execute (a polyline whose
// parts in unverified space are flagged, for the SAESM), the viewpoints selected, their ATSP
// order, whether exploration is complete, and events with reasons.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/time.h"
#include "core/geometry/types.h"

namespace vantage::planning {

struct PathPoint {
  Vec2 p = Vec2::Zero();
  bool unknown = false;  // the segment ending here crosses columns not verified free
  // The segment ending here is stepped sideways (a legged base, RobotProfile::
  // lateral_speed_max_mps): the body holds heading `yaw` while it translates, having turned to
  // it at the segment's start. Otherwise the body faces along the segment.
  bool sideways = false;
  double yaw = 0.0;
};

enum class ViewpointKind { Geometric, Semantic };

struct PlanViewpoint {
  Vec2 p = Vec2::Zero();
  ViewpointKind kind = ViewpointKind::Geometric;
  int region = -1;
  double ig = 0.0;              // geometric: information gain (cells)
  std::vector<int> object_ids;  // semantic: the sectors this grid cell serves
  std::vector<int> sectors;
  bool local = true;  // selected by PDLS this cycle (false: a distant region's)
};

enum class PlanStatus {
  Path,      // a path to the first viewpoint of the ATSP order
  NoPath,    // viewpoints remain but none is reachable: a pseudo-collision
  Complete,  // no active region remains
  Wait,      // no viewpoint this cycle, but some are being sampled (again): hold, not complete
};
const char* toString(PlanStatus s);

struct PlanEvent {
  TimeNs stamp = 0;
  std::string what;    // short tag, e.g. "semantic_removed"
  std::string reason;  // human-readable detail
};

struct PlanStats {
  std::size_t frontier_cells = 0;
  int active_regions = 0;
  int sampled_regions = 0;
  int prm_nodes = 0;
  std::size_t prm_edges = 0;
  int prm_added = 0;
  int prm_pruned_nodes = 0;
  int prm_pruned_edges = 0;
  int ig_computed = 0;
  int semantic_objects_sampled = 0;
  int geometric_candidates = 0;
  int atsp_nodes = 0;
  std::size_t map_changes = 0;
  bool map_rescanned = false;
};

// The point `s` metres along a polyline of path points (its end when it is shorter).
inline Vec2 pointAlong(const std::vector<PathPoint>& path, double s) {
  if (path.empty()) return Vec2::Zero();
  double acc = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vec2 a = path[i - 1].p, b = path[i].p;
    const double len = (b - a).norm();
    if (len > 0.0 && acc + len >= s) return a + (s - acc) / len * (b - a);
    acc += len;
  }
  return path.back().p;
}

struct Plan {
  std::uint64_t sequence = 0;     // increments every cycle
  TimeNs stamp = 0;               // input time of the cycle
  std::uint64_t map_version = 0;  // map version the plan was made on
  Vec2 start = Vec2::Zero();      // robot position the plan was made from
  PlanStatus status = PlanStatus::NoPath;
  std::vector<PathPoint> path;  // start … first viewpoint (empty unless status == Path)
  // An exit: where it stands the robot cannot turn on the spot (a gap narrower than its turning
  // circle), so the path is a straight drive along its heading, forwards or (reverse) backwards,
  // to where it can. The SAESM takes an exit only when no path is being executed.
  bool exit = false;
  bool reverse = false;
  double path_length_m = 0.0;
  double unknown_length_m = 0.0;  // of path_length_m, over unverified columns
  // > 0: the path's end counts as reached only this close (a sector viewpoint, whose view is
  // scored where it stands); 0: the SAESM's own goal tolerance.
  double goal_tolerance_m = 0.0;
  // A lattice path (core/planning/lattice.h, the last sweep): each of its held segments is a
  // step of its own, which the robot stops and turns on the spot at the start of.
  bool lattice = false;
  // The lattice path the plan before had, unchanged: a SAESM driving it keeps its own (a path
  // re-planned from where the robot stands would restart it mid-step).
  bool keep = false;
  std::vector<PlanViewpoint> viewpoints;  // every viewpoint the global planner routed through
  std::vector<int> order;                 // ATSP visiting order (indices into viewpoints)
  bool exploration_complete = false;
  std::vector<PlanEvent> events;
  PlanStats stats;
};

}  // namespace vantage::planning
