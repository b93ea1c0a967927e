// Semantic viewpoints (§IV-C1): per object model and per observation space S_m (M sectors of
// radius r, core/geometry/sectors.h), candidates along the sector's centreline at a fixed step,
// scored by the area of the model's mask projected into the panorama (core/sensors/panorama.h);
// candidates whose view of the model is occluded or incomplete (ray casting on the map) are
// discarded and the best one per centreline is kept. Viewpoints are registered on a 2D grid of
// resolution g and the planner uses the grid centres.
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "core/common/config_fields.h"
#include "core/geometry/sectors.h"
#include "core/mapping/object_summary.h"
#include "core/planning/planning_grid.h"
#include "core/sensors/panorama.h"

namespace vantage::planning {

struct SemanticConfig {
  SectorConfig sectors;                  // M, r (shared with mapping and metrics)
  double candidate_step_m = 0.25;        // fixed step along a sector's centreline
  double t_obs_px = 0.0;                 // T_obs: a sector observed with a score above this is done
  double max_occluded_fraction = 0.25;   // discard candidates with more of the model hidden
  double max_incomplete_fraction = 0.1;  // … or more of it outside the image
  double grid_m = 0.5;                   // g: registration grid of semantic viewpoints
  int max_voxels = 300;                  // model voxels projected per candidate (subsampled)
  double raster_px = 4.0;                // mask raster cell used to measure the projected area
  int max_attempts = 2;                  // visits that failed to observe a sector before it is
                                         // given up (a detector may never fire from there)
  bool confirmed_only = true;            // plan for confirmed object models only
  double reach_m = 0.5;                  // the robot has visited a viewpoint this close
  double dwell_s = 3.0;  // at a viewpoint this long without the observation: every attempt failed
  double retry_s = 2.0;  // sectors without a usable candidate are sampled again this often
  // A robot within reach_m of a sector viewpoint but outside its observation space is sent on
  // to within this of it (0: the SAESM's goal tolerance, always). The follower must stop no
  // farther (safety.follower.goal_tolerance_m is not larger).
  double goal_tolerance_m = 0.0;
  // A registration cell's centre stands in for its viewpoints only where it is in each one's
  // observation space (false: only for sectors tried again, semantic_revived).
  bool centre_in_sector = false;
  // A visit counts (towards max_attempts, and dwell_s runs) from when the robot stands inside
  // the sector's observation space; near the viewpoint but outside the space, it counts only
  // after 2 · dwell_s there (false: every time the robot comes within reach_m).
  bool visit_in_space = false;
  // A viewpoint at least this far inside its observation space is taken before a better-scoring
  // one nearer an edge (the best of those only where none is this far in): a robot that stops
  // within the SAESM's goal tolerance short of it then still stands in the space (0: off).
  // Off: with 0.3 m, over seeds 1–4 the lobby observed 292 of 316 sectors against 289, but the
  // construction site 137 of 160 against 139 in 27 % more time.
  double edge_margin_m = 0.0;
  // A sector's viewpoint is first looked for where the robot can turn (a PRM node's clearance)
  // and the roadmap already links to; only where the sector has no such place, anywhere the body
  // fits (global.narrow_viewpoints: a gap reached driving straight in, or stepping sideways).
  // Any observation above T_obs completes a sector, so the larger mask of a nearer spot in a gap
  // is worth less than a way in and out. Off: the best-scoring usable candidate (§IV-C1).
  bool prefer_turn_room = false;
  // Where the roadmap does not link a registration cell's centre, the cell's best-scoring
  // viewpoint that it links stands in instead (false: the centre, or the best member where the
  // centre is not usable, linked or not). A centre up to 0.35 m from its viewpoints, by an
  // obstacle's corner or off the line into a gap, can be abandoned as unreachable while a
  // viewpoint of its cell is not. Off by default, on in lobby.yaml: it gained 8 of 316 sectors
  // over the lobby's seeds 1–4, 1 of 160 on the construction site, and on the Husky missions
  // it lost 3 of the office's 94 and kept the warehouse from completing by its limit.
  bool link_members = false;

  template <class V>
  void visit(V& v) {
    v.section("sectors", sectors);
    v.field("candidate_step_m", candidate_step_m, "step of candidates along a sector centreline",
            cfg::Range{0.05, 5}, "m");
    v.field("t_obs_px", t_obs_px, "T_obs: observation score that completes a sector",
            cfg::Range{0, 1e9}, "px");
    v.field("max_occluded_fraction", max_occluded_fraction,
            "largest hidden share of the model for a usable viewpoint", cfg::Range{0, 1}, "");
    v.field("max_incomplete_fraction", max_incomplete_fraction,
            "largest share of the model outside the image for a usable viewpoint", cfg::Range{0, 1},
            "");
    v.field("grid_m", grid_m, "g: registration grid of semantic viewpoints", cfg::Range{0.05, 10},
            "m");
    v.field("max_voxels", max_voxels, "model voxels projected per candidate", cfg::Range{1, 1e6},
            "");
    v.field("raster_px", raster_px, "raster cell of the projected mask", cfg::Range{1, 64}, "px");
    v.field("max_attempts", max_attempts, "failed visits before a sector is given up",
            cfg::Range{1, 100}, "");
    v.field("confirmed_only", confirmed_only, "plan only for confirmed object models");
    v.field("reach_m", reach_m, "distance at which a viewpoint counts as visited",
            cfg::Range{0.05, 5}, "m");
    v.field("dwell_s", dwell_s, "time at a viewpoint after which its sector is given up",
            cfg::Range{0.1, 600}, "s");
    v.field("retry_s", retry_s, "period of re-sampling sectors without a viewpoint",
            cfg::Range{0.1, 600}, "s");
    v.field("goal_tolerance_m", goal_tolerance_m,
            "a robot near a sector viewpoint but outside its sector goes this close (0: off)",
            cfg::Range{0, 5}, "m");
    v.field("centre_in_sector", centre_in_sector,
            "a registration cell's centre stands in only inside its viewpoints' sectors");
    v.field("visit_in_space", visit_in_space,
            "a visit to a sector viewpoint counts from inside the sector's observation space");
    v.field("edge_margin_m", edge_margin_m,
            "prefer sector viewpoints this far inside their observation space (0: off)",
            cfg::Range{0, 5}, "m");
    v.field("prefer_turn_room", prefer_turn_room,
            "look for sector viewpoints where the robot can turn before narrow ones");
    v.field("link_members", link_members,
            "a registration cell the roadmap does not link is targeted at a member it links");
  }
};

struct ObservationScore {
  double area_px = 0.0;            // projected mask area
  double occluded_fraction = 0;    // model voxels hidden behind occupied cells
  double incomplete_fraction = 0;  // model voxels outside the image rows
};

// Score of looking at the model from camera position W_c (360° panorama, so yaw is irrelevant).
ObservationScore observationScore(const mapping::ObjectSummary& object, const Vec3& W_c,
                                  const PlanningGrid& grid, const PanoramaModel& pano,
                                  const SemanticConfig& config);

struct SemanticViewpoint {
  int object_id = -1;
  int sector = -1;
  Vec2 p = Vec2::Zero();  // where the candidate was sampled
  double score_px = 0.0;
};

// The best usable candidate on sector m's centreline, if any. `usable(p)` says whether the robot
// may stand at p (the PRM's node test).
template <class Usable>
std::optional<SemanticViewpoint> sampleSector(const mapping::ObjectSummary& object, int m,
                                              double camera_z_m, const PlanningGrid& grid,
                                              const PanoramaModel& pano,
                                              const SemanticConfig& config, Usable&& usable) {
  const Vec3 c3 = object.W_box.center();
  const Vec2 c(c3.x(), c3.y());
  const Vec2 dir0 = sectorDirection(m, config.sectors.count);
  // Inside the space the model counts a view in (see mapping::ObjectModel::summary).
  const SectorConfig inner = innerSectors(config.sectors, grid.resolution());
  std::optional<SemanticViewpoint> best;
  // From the centre outwards: skip the part inside the footprint and the too-close ring.
  const double reach =
      (object.W_box.max - object.W_box.min).head<2>().norm() * 0.5 + config.sectors.radius_m;
  // The centreline first (§IV-C1). Where nothing on it is usable (an object beside a wall, a
  // desk in the way) the sector may still be observable from elsewhere in it: lines turned
  // off the centreline by quarters of the sector's half-angle, nearest first.
  const double half = kPi / config.sectors.count;
  // With edge_margin_m: the best candidate that far inside the space on any line; where there is
  // none, `best`, the best of the first line with a usable candidate (the choice without it).
  std::optional<SemanticViewpoint> best_inside;
  for (int k = 0; k < 7 && !best_inside && (config.edge_margin_m > 0.0 || !best); ++k) {
    const bool first_line = !best;
    const int side = (k % 2 == 1) ? 1 : -1;
    const double turn = k == 0 ? 0.0 : side * ((k + 1) / 2) * 0.25 * half;
    const Vec2 dir(std::cos(turn) * dir0.x() - std::sin(turn) * dir0.y(),
                   std::sin(turn) * dir0.x() + std::cos(turn) * dir0.y());
    for (double t = 0.0; t <= reach; t += config.candidate_step_m) {
      const Vec2 p = c + t * dir;
      const double d = footprintDistance(object.W_box, p);
      if (d < inner.min_radius_m) continue;
      if (d > inner.radius_m) break;
      if (observationSector(object.W_box, p, inner) != m) continue;
      if (!usable(p)) continue;
      const ObservationScore s =
          observationScore(object, Vec3(p.x(), p.y(), camera_z_m), grid, pano, config);
      if (s.occluded_fraction > config.max_occluded_fraction) continue;
      if (s.incomplete_fraction > config.max_incomplete_fraction) continue;
      if (first_line && (!best || s.area_px > best->score_px)) {
        best = SemanticViewpoint{object.id, m, p, s.area_px};
      }
      if (config.edge_margin_m > 0.0 &&
          sectorMargin(object.W_box, p, m, inner) >= config.edge_margin_m &&
          (!best_inside || s.area_px > best_inside->score_px)) {
        best_inside = SemanticViewpoint{object.id, m, p, s.area_px};
      }
    }
  }
  return best_inside ? best_inside : best;
}

// Whether sector m of the object still needs a viewpoint: not yet observed above T_obs.
inline bool sectorPending(const mapping::ObjectSummary& object, int m,
                          const SemanticConfig& config) {
  if (m < 0 || m >= static_cast<int>(object.sectors.size())) return true;
  const mapping::SectorObservation& s = object.sectors[static_cast<std::size_t>(m)];
  return !(s.observed && s.best_score > config.t_obs_px);
}

// A registration cell of the 2D grid g and the sector viewpoints that fell into it.
struct SemanticTarget {
  Vec2 p = Vec2::Zero();  // the cell centre when usable (and in its members' sectors), else its
                          // best member's position
  std::vector<SemanticViewpoint> members;
};

// Registers viewpoints on the grid of resolution g (deterministic order: by cell).
template <class Usable>
std::vector<SemanticTarget> registerOnGrid(const std::vector<SemanticViewpoint>& vps, double g,
                                           Usable&& usable) {
  std::vector<std::pair<std::pair<long, long>, SemanticViewpoint>> keyed;
  for (const auto& vp : vps) {
    keyed.push_back(
        {{static_cast<long>(std::floor(vp.p.x() / g)), static_cast<long>(std::floor(vp.p.y() / g))},
         vp});
  }
  std::stable_sort(keyed.begin(), keyed.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<SemanticTarget> out;
  for (std::size_t i = 0; i < keyed.size();) {
    std::size_t j = i;
    SemanticTarget t;
    while (j < keyed.size() && keyed[j].first == keyed[i].first)
      t.members.push_back(keyed[j++].second);
    const Vec2 centre((keyed[i].first.first + 0.5) * g, (keyed[i].first.second + 0.5) * g);
    const auto best = std::max_element(t.members.begin(), t.members.end(),
                                       [](const SemanticViewpoint& a, const SemanticViewpoint& b) {
                                         return a.score_px < b.score_px;
                                       });
    t.p = usable(centre, t.members) ? centre : best->p;
    out.push_back(std::move(t));
    i = j;
  }
  return out;
}

// Where the roadmap does not link a registration cell's centre (semantic.link_members), the
// member the robot is sent to instead: the best-scoring one that `links` accepts (a member at
// the centre itself is not asked again), or none. Ties keep the members' order.
template <class Links>
std::optional<Vec2> linkedMember(const SemanticTarget& t, Links&& links) {
  std::vector<const SemanticViewpoint*> order;
  for (const SemanticViewpoint& m : t.members) order.push_back(&m);
  std::stable_sort(order.begin(), order.end(),
                   [](const SemanticViewpoint* a, const SemanticViewpoint* b) {
                     return a->score_px > b->score_px;
                   });
  for (const SemanticViewpoint* m : order) {
    if (m->p != t.p && links(m->p)) return m->p;
  }
  return std::nullopt;
}

}  // namespace vantage::planning
