// One planning cycle: map sync → PRM → viewpoints → regions/PDLS → ATSP → A* (see planner.h).
#include "core/planning/planner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <set>

namespace vantage::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

GridFootprint footprintOf(const RobotProfile& r, double safe) {
  GridFootprint f;
  f.body_height_m = r.height_m;
  f.body_radius_m = 0.5 * r.width_m + safe;
  f.turn_radius_m = std::hypot(0.5 * r.length_m, 0.5 * r.width_m) + safe;
  // Leaving a tight spot the body may come closer than the safe distance, never into contact:
  // the centre line keeps the body's half-width (the safety task checks the full box).
  f.contact_radius_m = std::max(safe, 0.5 * r.width_m);
  return f;
}

std::string format(const char* f, double a = 0, double b = 0, double c = 0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

}  // namespace

Planner::Planner(const PlannerConfig& config, const RobotProfile& robot, const PanoramaModel& pano,
                 double map_resolution_m)
    : config_(config),
      robot_(robot),
      pano_(pano),
      v_(config.expected_speed_mps > 0 ? config.expected_speed_mps : robot.linear_speed_max_mps),
      w_(config.expected_turn_radps > 0 ? config.expected_turn_radps
                                        : robot.angular_speed_max_radps),
      sensor_z_(config.grid.floor_z_m + robot.lidar.z_m),
      camera_z_(config.grid.floor_z_m + robot.camera.z_m),
      grid_(config.grid, footprintOf(robot, config.safe_distance_m), map_resolution_m),
      prm_(config.prm, grid_, config.aggressive),
      rng_(config.seed),
      rays_(PlanningGrid::makeRays(config.sensor.ig_azimuths, config.sensor.ig_elevations,
                                   config.sensor.vfov_deg)) {
  first_lock_ = FirstLock(config_.global.flip_lock_s);
  const BoundsConfig& b = config_.grid.bounds;
  vnx_ = std::max(
      1, static_cast<int>(std::ceil((b.max_x_m - b.min_x_m) / config_.geometric.spacing_m)));
  vny_ = std::max(
      1, static_cast<int>(std::ceil((b.max_y_m - b.min_y_m) / config_.geometric.spacing_m)));
  rnx_ = std::max(
      1, static_cast<int>(std::ceil((b.max_x_m - b.min_x_m) / config_.regions.grid_size_m)));
  rny_ = std::max(
      1, static_cast<int>(std::ceil((b.max_y_m - b.min_y_m) / config_.regions.grid_size_m)));
  regions_.resize(static_cast<std::size_t>(rnx_) * rny_);
  region_stalls_.assign(regions_.size(), 0);
  bin_attempts_.assign(static_cast<std::size_t>(grid_.numBins()), 0);
  if (camera_z_ <= config_.grid.floor_z_m) camera_z_ = sensor_z_;
}

double Planner::travelTime(const std::vector<Vec2>& path, double yaw0, double speed0) const {
  double t = 0.0, heading = yaw0;
  // Heading off more than sideways from the current motion means stopping first.
  if (path.size() >= 2 && std::abs(speed0) > 1e-3) {
    const Vec2 d = path[1] - path[0];
    const double turn = std::abs(wrapAngle(std::atan2(d.y(), d.x()) - yaw0));
    if (turn > 0.5 * kPi) t += std::abs(speed0) / robot_.linear_accel_mps2;
  }
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vec2 d = path[i] - path[i - 1];
    const double len = d.norm();
    if (len < 1e-9) continue;
    const double h = std::atan2(d.y(), d.x());
    t += std::abs(wrapAngle(h - heading)) / w_ + len / v_;
    heading = h;
  }
  return t;
}

int Planner::regionOf(const Vec2& p) const {
  const BoundsConfig& b = config_.grid.bounds;
  const int rx =
      std::clamp(static_cast<int>((p.x() - b.min_x_m) / config_.regions.grid_size_m), 0, rnx_ - 1);
  const int ry =
      std::clamp(static_cast<int>((p.y() - b.min_y_m) / config_.regions.grid_size_m), 0, rny_ - 1);
  return ry * rnx_ + rx;
}

Vec2 Planner::regionLo(int r) const {
  const BoundsConfig& b = config_.grid.bounds;
  return Vec2(b.min_x_m + (r % rnx_) * config_.regions.grid_size_m,
              b.min_y_m + (r / rnx_) * config_.regions.grid_size_m);
}

Vec2 Planner::regionHi(int r) const {
  return regionLo(r) + Vec2::Constant(config_.regions.grid_size_m);
}

void Planner::liveFrontier(int region, std::vector<FrontierBin>& out) const {
  out.clear();
  std::vector<int> bins;
  grid_.binsIn(regionLo(region), regionHi(region), bins);
  for (int b : bins) {
    if (bin_attempts_[static_cast<std::size_t>(b)] >= config_.geometric.frontier_max_attempts)
      continue;
    out.push_back({b, grid_.binCount(b)});
  }
}

std::uint64_t Planner::knownSumAround(const Vec2& p) const {
  const double r = config_.sensor.range_m;
  const auto lo = grid_.tileOf(p - Vec2::Constant(r));
  const auto hi = grid_.tileOf(p + Vec2::Constant(r));
  std::uint64_t sum = 0;
  for (int ty = lo[1]; ty <= hi[1]; ++ty) {
    for (int tx = lo[0]; tx <= hi[0]; ++tx) sum += grid_.tileKnownChanges(tx, ty);
  }
  return sum;
}

double Planner::computeIg(const Vec2& p, std::vector<int>* bins) const {
  return grid_.informationGain(Vec3(p.x(), p.y(), sensor_z_), rays_, config_.sensor.range_m, bins);
}

void Planner::applyToGrid(std::span<const CellChange> changes) {
  if (!sweep_begun_ || !config_.sweep.keep_flickers) {
    grid_.apply(changes);
    return;
  }
  grid_.recordOccupiedColumns(&turned_occupied_);
  grid_.apply(changes);
  grid_.recordOccupiedColumns(nullptr);
  for (const auto& c : turned_occupied_)
    sweep_occupied_.insert((static_cast<std::int64_t>(c[0]) << 32) |
                           static_cast<std::uint32_t>(c[1]));
  turned_occupied_.clear();
}

void Planner::syncMap(const PlanInput& in, Plan& plan) {
  if (!in.map) return;
  const std::uint64_t version = in.map->version();
  if (started_ && version == map_version_) return;
  changes_.clear();
  if (started_ && in.map->changesSince(map_version_, changes_)) {
    applyToGrid(changes_);
    plan.stats.map_changes = changes_.size();
  } else {
    // First cycle, or the journal no longer reaches back: rebuild the mirror from the map.
    if (started_) {
      plan.events.push_back({in.stamp, "map_rescan", "change journal ran out; mirror rebuilt"});
    }
    grid_.clear();
    low_applied_.clear();  // the clear dropped them from the mirror
    low_version_ = 0;
    std::size_t n = 0;
    in.map->forEachKnown([&](const CellKey& k, Occupancy s) {
      grid_.apply(CellChange{k, Occupancy::Unknown, s});
      ++n;
    });
    plan.stats.map_changes = n;
    plan.stats.map_rescanned = true;
  }
  map_version_ = version;
}

void Planner::syncLow(const PlanInput& in) {
  static const std::vector<std::int64_t> kNone;
  const std::vector<std::int64_t>& want = in.low ? in.low->packed() : kNone;
  // Versions count the set's changes from 0 (empty); a rescan resets ours to 0.
  if ((in.low ? in.low->version() : 0) == low_version_) return;
  std::vector<std::int64_t> gone, added;
  std::set_difference(low_applied_.begin(), low_applied_.end(), want.begin(), want.end(),
                      std::back_inserter(gone));
  std::set_difference(want.begin(), want.end(), low_applied_.begin(), low_applied_.end(),
                      std::back_inserter(added));
  for (const std::int64_t k : gone) {
    const auto c = mapping::ColumnKey::unpack(k);
    grid_.setLowObstacle(c.x, c.y, false);
  }
  for (const std::int64_t k : added) {
    const auto c = mapping::ColumnKey::unpack(k);
    grid_.setLowObstacle(c.x, c.y, true);
  }
  low_applied_ = want;
  low_version_ = in.low ? in.low->version() : 0;
}

void Planner::bookkeepVisits(const Vec2& robot, TimeNs stamp, Plan& plan) {
  // Geometric viewpoints reached: their frontier is what the robot could see from there; bins
  // that stay frontier after enough such visits are beyond the sensor (V_res).
  for (auto& [cell, vp] : geo_) {
    if (vp.node < 0 || vp.spent || !prm_.node(vp.node).alive) continue;
    if ((prm_.node(vp.node).p - robot).norm() > config_.geometric.reach_m) continue;
    vp.spent = true;
    vp.ig_at_spent = vp.ig;
    for (int b : vp.bins) {
      auto& a = bin_attempts_[static_cast<std::size_t>(b)];
      if (a < 255) ++a;
    }
    plan.events.push_back({stamp, "viewpoint_reached",
                           format("geometric viewpoint (%.1f, %.1f) reached, IG %.0f",
                                  prm_.node(vp.node).p.x(), prm_.node(vp.node).p.y(), vp.ig)});
  }
  for (auto& [id, obj] : objects_) {
    for (std::size_t m = 0; m < obj.sectors.size(); ++m) {
      SectorState& s = obj.sectors[m];
      if (!s.vp) continue;
      // The planner routes to the centre of the viewpoint's registration cell (§IV-C1), and
      // the follower stops within its goal tolerance of it: near either counts as there.
      const double g = config_.semantic.grid_m;
      const Vec2 centre((std::floor(s.vp->p.x() / g) + 0.5) * g,
                        (std::floor(s.vp->p.y() / g) + 0.5) * g);
      bool inside = (s.vp->p - robot).norm() <= config_.semantic.reach_m ||
                    (centre - robot).norm() <= config_.semantic.reach_m;
      const bool count_in_space = config_.semantic.visit_in_space;
      if (inside && !s.inside) {
        if (!count_in_space) ++s.attempts;
        s.inside_since = stamp;
        s.in_space = false;
      }
      // Whether the visit stood where the view counts (for the give-up's reason; with
      // visit_in_space, the visit counts from then).
      if (inside && !s.in_space && inSectorSpace(obj.box, robot, static_cast<int>(m))) {
        s.in_space = true;
        ++s.visits_in_space;
        if (count_in_space) {
          ++s.attempts;
          s.inside_since = stamp;
        }
      }
      // Standing there for long without the detection firing: no point in coming back. (With
      // visit_in_space, held outside the space for twice as long: it does not get in.)
      const double dwell =
          count_in_space && !s.in_space ? 2.0 * config_.semantic.dwell_s : config_.semantic.dwell_s;
      if (inside && toSec(stamp - s.inside_since) > dwell) {
        s.attempts = std::max(s.attempts, config_.semantic.max_attempts);
        inside = false;
      }
      s.inside = inside;
    }
  }
}

void Planner::updateGeometric(const Vec2& robot, const Vec2& lo, const Vec2& hi, Plan& plan) {
  const BoundsConfig& b = config_.grid.bounds;
  const double s = config_.geometric.spacing_m;
  const int cx0 = std::max(0, static_cast<int>((lo.x() - b.min_x_m) / s));
  const int cy0 = std::max(0, static_cast<int>((lo.y() - b.min_y_m) / s));
  const int cx1 = std::min(vnx_ - 1, static_cast<int>((hi.x() - b.min_x_m) / s));
  const int cy1 = std::min(vny_ - 1, static_cast<int>((hi.y() - b.min_y_m) / s));
  std::vector<int> near;
  struct Stale {
    double d2;
    int cell;
  };
  std::vector<Stale> stale;
  for (int cy = cy0; cy <= cy1; ++cy) {
    for (int cx = cx0; cx <= cx1; ++cx) {
      const int cell = cy * vnx_ + cx;
      const Vec2 centre(b.min_x_m + (cx + 0.5) * s, b.min_y_m + (cy + 0.5) * s);
      // The upper PRM level: the node nearest the cell centre, inside the cell.
      prm_.nodesNear(centre, 0.5 * s * std::sqrt(2.0), near);
      int chosen = -1;
      for (int id : near) {
        // (Not a corridor node: the robot could not turn there to look round and leave.)
        const Vec2 p = prm_.node(id).p;
        if (prm_.node(id).corridor) continue;
        if (std::abs(p.x() - centre.x()) <= 0.5 * s && std::abs(p.y() - centre.y()) <= 0.5 * s) {
          chosen = id;
          break;
        }
      }
      auto it = geo_.find(cell);
      if (chosen < 0) {
        if (it != geo_.end()) geo_.erase(it);
        continue;
      }
      GeoVp& vp = geo_[cell];
      if (vp.node != chosen) {
        vp = GeoVp();
        vp.node = chosen;
      }
      const std::uint64_t known = knownSumAround(prm_.node(chosen).p);
      const double changed = static_cast<double>(known - vp.known_sum);
      if (!vp.computed || (changed >= config_.geometric.ig_refresh_min_cells &&
                           changed >= config_.geometric.ig_refresh_fraction * vp.ig)) {
        stale.push_back({(prm_.node(chosen).p - robot).squaredNorm(), cell});
      }
    }
  }
  std::sort(stale.begin(), stale.end(), [](const Stale& a, const Stale& c) {
    return a.d2 < c.d2 || (a.d2 == c.d2 && a.cell < c.cell);
  });
  const std::size_t budget = static_cast<std::size_t>(config_.geometric.ig_budget_per_cycle);
  for (std::size_t i = 0; i < stale.size() && i < budget; ++i) {
    GeoVp& vp = geo_[stale[i].cell];
    const Vec2 p = prm_.node(vp.node).p;
    vp.known_sum = knownSumAround(p);
    vp.bins.clear();
    vp.ig = computeIg(p, &vp.bins);
    vp.computed = true;
    // A visited viewpoint becomes a candidate again only if its view opened up a lot.
    if (vp.spent && vp.ig > 2.0 * vp.ig_at_spent + config_.geometric.ig_refresh_min_cells) {
      vp.spent = false;
    }
    ++plan.stats.ig_computed;
  }
}

void Planner::updateSemantic(std::span<const mapping::ObjectSummary> objects, const Vec2& robot,
                             TimeNs stamp, const PrmTree& tree, Plan& plan) {
  if (config_.planner == "frontier") return;  // the geometric baselines know no semantics
  const SemanticConfig& sc = config_.semantic;
  const int M = sc.sectors.count;
  auto usable = [&](const Vec2& p) { return viewpointValid(p); };
  const bool roomy_first = sc.prefer_turn_room && config_.global.narrow_viewpoints;
  auto roomy = [&](const Vec2& p) {
    return usable(p) && !grid_.blockedAt(p, Clearance::Turn) &&
           linkNode(p, tree, config_.global.semantic_link_m) >= 0;
  };
  // Which objects need their sector viewpoints (re)sampled, nearest first.
  struct Job {
    double d2;
    const mapping::ObjectSummary* o;
    bool all;
  };
  std::vector<Job> jobs;
  std::set<int> seen;
  for (const auto& o : objects) {
    if (sc.confirmed_only && !o.confirmed) continue;
    if (o.W_voxels.empty() || o.W_box.empty()) continue;
    seen.insert(o.id);
    ObjectState& st = objects_[o.id];
    if (static_cast<int>(st.sectors.size()) != M)
      st.sectors.assign(static_cast<std::size_t>(M), {});
    const bool moved = st.box.empty() || (st.box.min - o.W_box.min).norm() > 0.2 ||
                       (st.box.max - o.W_box.max).norm() > 0.2;
    const double d2 = (o.W_box.center().head<2>() - robot).squaredNorm();
    if (st.observations < 0 || moved) {
      jobs.push_back({d2, &o, true});
      continue;
    }
    // Rule (b): a viewpoint whose cell became occupied is re-selected.
    bool blocked = false, missing = false;
    for (std::size_t m = 0; m < st.sectors.size(); ++m) {
      const SectorState& s = st.sectors[m];
      blocked = blocked || (s.vp && !usable(s.vp->p));
      // A pending sector with no usable candidate yet (e.g. all in unknown space without AGC)
      // is retried as the map grows.
      missing = missing || (!s.vp && s.attempts >= 0 && sectorPending(o, static_cast<int>(m), sc));
    }
    if (blocked || (missing && toSec(stamp - st.sampled_at) >= sc.retry_s)) {
      jobs.push_back({d2, &o, false});
    }
  }
  std::sort(jobs.begin(), jobs.end(), [](const Job& a, const Job& b) {
    return a.d2 < b.d2 || (a.d2 == b.d2 && a.o->id < b.o->id);
  });
  int budget = 3;
  for (const Job& job : jobs) {
    if (budget-- <= 0) break;
    const mapping::ObjectSummary& o = *job.o;
    ObjectState& st = objects_[o.id];
    for (int m = 0; m < M; ++m) {
      SectorState& s = st.sectors[static_cast<std::size_t>(m)];
      const bool was_blocked = s.vp && !usable(s.vp->p);
      const bool missing = !s.vp && s.attempts >= 0;
      if (!job.all && !was_blocked && !missing) continue;
      if (!sectorPending(o, m, sc)) continue;
      s.vp.reset();
      if (s.revived > 0) {
        // Tried again after being abandoned: only where the roadmap reaches now. (A viewpoint
        // it does not reach would leave the robot boxed in, recovering, until abandoned again.)
        auto reached = [&](const Vec2& p) {
          std::optional<Vec2> approach;
          std::optional<double> yaw;
          return usable(p) && (linkSemantic(p, tree, &approach) >= 0 ||
                               (sidestepping() && linkSidestep(p, tree, &approach, &yaw) >= 0));
        };
        if (s.attempts >= 0) {
          s.vp = sampleSector(o, m, camera_z_, grid_, pano_, sc, reached);
          if (!s.vp) {
            s.attempts = -1000000;
            plan.events.push_back(
                {stamp, "semantic_given_up",
                 format("object %.0f sector %.0f: tried again, no viewpoint the roadmap reaches",
                        o.id, m)});
          }
        }
        continue;
      }
      if (roomy_first) s.vp = sampleSector(o, m, camera_z_, grid_, pano_, sc, roomy);
      if (!s.vp) s.vp = sampleSector(o, m, camera_z_, grid_, pano_, sc, usable);
      if (was_blocked) {
        plan.events.push_back(
            {stamp, "semantic_reselected",
             format("object %.0f sector %.0f: viewpoint fell into occupied space, ", o.id, m) +
                 (s.vp ? "re-selected" : "none left")});
      }
    }
    st.observations = o.observations;
    st.box = o.W_box;
    st.sampled_at = stamp;
    ++plan.stats.semantic_objects_sampled;
  }
  // Rule (a): sectors observed above T_obs are done; sectors tried too often are given up.
  for (const auto& o : objects) {
    auto it = objects_.find(o.id);
    if (it == objects_.end()) continue;
    for (int m = 0; m < M && m < static_cast<int>(it->second.sectors.size()); ++m) {
      SectorState& s = it->second.sectors[static_cast<std::size_t>(m)];
      if (!s.vp) continue;
      if (!sectorPending(o, m, sc)) {
        s.vp.reset();
        if (!s.announced) {
          plan.events.push_back({stamp, "semantic_removed",
                                 format("object %.0f sector %.0f observed above T_obs", o.id, m)});
          s.announced = true;
        }
      } else if (s.revived > 0 && revived_at_ >= 0 &&
                 toSec(stamp - revived_at_) > config_.global.revive_timeout_s) {
        s.vp.reset();
        plan.events.push_back(
            {stamp, "semantic_given_up",
             format("object %.0f sector %.0f: not observed %.0f s after it was tried again", o.id,
                    m, config_.global.revive_timeout_s)});
        s.attempts = -1000000;
      } else if (s.attempts >= sc.max_attempts && !s.inside) {
        s.vp.reset();
        plan.events.push_back(
            {stamp, "semantic_given_up",
             format("object %.0f sector %.0f: not observed after %.0f visits", o.id, m,
                    s.attempts) +
                 format(" (%.0f of them inside its observation space)", s.visits_in_space)});
        s.attempts = -1000000;  // never again
      }
    }
  }
  for (auto it = objects_.begin(); it != objects_.end();) {
    it = seen.count(it->first) ? std::next(it) : objects_.erase(it);
  }
}

bool Planner::servesRevived(const PlanViewpoint& vp) const {
  for (std::size_t i = 0; i < vp.object_ids.size() && i < vp.sectors.size(); ++i) {
    const auto it = objects_.find(vp.object_ids[i]);
    const auto m = static_cast<std::size_t>(vp.sectors[i]);
    if (it != objects_.end() && m < it->second.sectors.size() && it->second.sectors[m].revived)
      return true;
  }
  return false;
}

bool Planner::revivable(const SectorState& s) const {
  return s.attempts < 0 && s.abandoned > s.revived && s.revived < config_.global.revive_abandoned;
}

bool Planner::anyRevivable() const {
  for (const auto& [id, obj] : objects_) {
    for (const SectorState& s : obj.sectors) {
      if (revivable(s)) return true;
    }
  }
  return false;
}

bool Planner::reviveAbandoned(TimeNs stamp, Plan& plan) {
  bool any = false;
  for (auto& [id, obj] : objects_) {
    for (std::size_t m = 0; m < obj.sectors.size(); ++m) {
      SectorState& s = obj.sectors[m];
      if (!revivable(s)) continue;
      ++s.revived;
      revived_at_ = stamp;
      s.attempts = 0;
      s.vp.reset();
      obj.observations = -1;  // sampled again next cycle
      any = true;
      plan.events.push_back(
          {stamp, "semantic_revived",
           format("object %.0f sector %.0f: abandoned viewpoint tried again (%.0f)", id,
                  static_cast<double>(m), s.revived)});
    }
  }
  // Objects waiting for their first sampling (the per-cycle budget) are not done either.
  for (const auto& [id, obj] : objects_) any = any || obj.observations < 0;
  return any;
}

std::vector<SemanticTarget> Planner::semanticTargets() const {
  std::vector<SemanticViewpoint> vps;
  for (const auto& [id, obj] : objects_) {
    for (const SectorState& s : obj.sectors) {
      if (s.vp && s.attempts >= 0) vps.push_back(*s.vp);
    }
  }
  // The cell centre stands in for its members; for a sector tried again only where it is in
  // that sector: a robot sent to a centre over the sector's edge looks from the next sector
  // and fails there (what had it abandoned in the first place, often).
  auto usable = [&](const Vec2& c, const std::vector<SemanticViewpoint>& members) {
    if (!viewpointValid(c)) return false;
    // Nor where the robot cannot turn for members where it can (prefer_turn_room).
    if (config_.semantic.prefer_turn_room && grid_.blockedAt(c, Clearance::Turn) &&
        std::any_of(members.begin(), members.end(), [&](const SemanticViewpoint& v) {
          return !grid_.blockedAt(v.p, Clearance::Turn);
        }))
      return false;
    return std::all_of(members.begin(), members.end(), [&](const SemanticViewpoint& v) {
      const auto it = objects_.find(v.object_id);
      if (it == objects_.end()) return false;
      const auto m = static_cast<std::size_t>(v.sector);
      if (m >= it->second.sectors.size()) return true;
      if (!config_.semantic.centre_in_sector && !it->second.sectors[m].revived) return true;
      return inSectorSpace(it->second.box, c, v.sector);
    });
  };
  return registerOnGrid(vps, config_.semantic.grid_m, usable);
}

bool Planner::inSectorSpace(const Aabb3& box, const Vec2& p, int m) const {
  return observationSector(box, p, innerSectors(config_.semantic.sectors, grid_.resolution())) == m;
}

std::int64_t Planner::keyOf(const Vec2& p) const {
  const auto q = [](double v) { return static_cast<std::int64_t>(std::floor(v * 10.0)); };
  return (q(p.x()) << 32) ^ (q(p.y()) & 0xffffffff);
}

void Planner::abandon(const Target& t, TimeNs stamp, Plan& plan, const std::string& why,
                      bool stalled) {
  const auto give_up = [](SectorState& s) {
    s.vp.reset();
    s.attempts = -1000000;
    ++s.abandoned;
  };
  std::string stood_for;
  if (t.geo_cell < 0 && t.vp.object_ids.empty() && t.vp.region >= 0 &&
      t.vp.region < static_cast<int>(regions_.size())) {
    // A region's stand-in (the roadmap node nearest its frontier and its semantic viewpoints,
    // the region not sampled yet): the frontier it stood for is given up, or the region would
    // put it back next cycle. Its sectors are given up too (tried again, as every abandoned
    // sector, before exploration is complete) with global.reroute_abandoned_regions, or when
    // it was the stand-in of a region that had waited; else the region waits.
    // A stand-in the robot stalled on keeps its region's frontier the first time: the region
    // waits (for the robot to pass by, or for nothing else to be left). Its stand-in from
    // waiting, or any later stall of a stand-in of that region, gives everything up (else a
    // region the robot passes by, sampled afresh, could put back a stand-in it stalls on
    // again, and again).
    Region& r = regions_[static_cast<std::size_t>(t.vp.region)];
    std::uint8_t& stalls = region_stalls_[static_cast<std::size_t>(t.vp.region)];
    const bool keep_frontier = stalled && !r.revisit && stalls == 0;
    if (stalled && stalls < 255) ++stalls;
    std::vector<FrontierBin> frontier;
    liveFrontier(t.vp.region, frontier);
    if (!keep_frontier) {
      for (const FrontierBin& f : frontier) {
        bin_attempts_[static_cast<std::size_t>(f.bin)] =
            static_cast<std::uint8_t>(std::min(255, config_.geometric.frontier_max_attempts));
      }
    }
    int sectors = 0;
    if (!keep_frontier && (config_.global.reroute_abandoned_regions || r.revisit)) {
      for (const SemanticTarget& st : semanticTargets()) {
        if (regionOf(st.p) != t.vp.region) continue;
        for (const SemanticViewpoint& v : st.members) {
          give_up(objects_.at(v.object_id).sectors.at(static_cast<std::size_t>(v.sector)));
          ++sectors;
        }
      }
    }
    stood_for =
        keep_frontier
            ? format(" (it stood for region %.0f: its %.0f frontier bins wait to be tried again)",
                     t.vp.region, static_cast<double>(frontier.size()))
            : format(" (it stood for region %.0f: %.0f frontier bins and %.0f sectors given up)",
                     t.vp.region, static_cast<double>(frontier.size()), sectors);
    r.waiting = keep_frontier || (!config_.global.reroute_abandoned_regions && !r.revisit);
    r.revisit = false;
    r.selection.clear();
    r.sampled = false;
  }
  if (t.geo_cell >= 0) {
    auto it = geo_.find(t.geo_cell);
    if (it != geo_.end()) {
      it->second.spent = true;
      it->second.ig_at_spent = it->second.ig;
    }
  }
  for (std::size_t i = 0; i < t.vp.object_ids.size(); ++i) {
    auto it = objects_.find(t.vp.object_ids[i]);
    if (it == objects_.end()) continue;
    const auto m = static_cast<std::size_t>(t.vp.sectors[i]);
    if (m < it->second.sectors.size()) give_up(it->second.sectors[m]);
  }
  // A region outside the LPH keeps its selection from when it was last sampled: the viewpoint
  // leaves it (else it would be abandoned again every unreachable_cycles, and keep a robot
  // with nothing else to do recovering towards it). A region left with nothing waits for the
  // robot to pass by, or for nothing else to be left (with global.reroute_abandoned_regions it
  // gets a stand-in at once).
  const std::int64_t key = keyOf(t.vp.p);
  for (Region& r : regions_) {
    if (std::erase_if(r.selection, [&](const Target& s) { return keyOf(s.vp.p) == key; }) > 0 &&
        r.selection.empty() && r.sampled && !config_.global.reroute_abandoned_regions)
      r.waiting = true;
  }
  plan.events.push_back(
      {stamp, "viewpoint_abandoned",
       format("viewpoint (%.1f, %.1f): ", t.vp.p.x(), t.vp.p.y()) +
           (why.empty() ? format("unreachable for %.0f cycles", config_.global.unreachable_cycles)
                        : why) +
           stood_for});
}

bool Planner::viewpointValid(const Vec2& p) const {
  // Where the robot may stop and look. A PRM node's clearance lets it turn there to leave; with
  // narrow_viewpoints the body clearance suffices: the robot arrives straight along the link
  // from its node and leaves by an exit, so sectors in gaps narrower than its turning circle
  // (between an object and a wall) are reached too.
  if (grid_.blockedAt(p, config_.global.narrow_viewpoints ? Clearance::Body : Clearance::Turn))
    return false;
  return config_.aggressive || grid_.knownFreeAt(p);
}

double Planner::frontOverhang() const {
  const GridFootprint& f = grid_.footprint();
  return std::max(0.0, f.turn_radius_m - f.body_radius_m);
}

int Planner::linkNode(const Vec2& p, const PrmTree& tree, double radius_m) const {
  std::vector<int> near;
  prm_.nodesNear(p, radius_m > 0 ? radius_m : config_.global.link_m, near);
  // A viewpoint where the robot cannot turn is reached driving straight in from the node: the
  // body's front then reaches beyond the point by up to the turning radius less the body radius.
  const bool narrow = grid_.blockedAt(p, Clearance::Turn);
  const double overhang = frontOverhang();
  for (int id : near) {
    const Vec2 q = prm_.node(id).p;
    if (!tree.reachable(id) || !prm_.passes(tree, id, p) || !prm_.edgeValid(grid_, q, p)) continue;
    if (narrow) {
      const Vec2 d = p - q;
      if (d.norm() < 1e-6) continue;
      if (!grid_.segmentClear(p, p + overhang * d.normalized(), Clearance::Body,
                              !config_.aggressive))
        continue;
    }
    return id;
  }
  return -1;
}

int Planner::linkSemantic(const Vec2& p, const PrmTree& tree, std::optional<Vec2>* approach) const {
  approach->reset();
  const int direct = linkNode(p, tree, config_.global.semantic_link_m);
  if (direct >= 0 || !config_.global.narrow_viewpoints) return direct;
  if (!grid_.blockedAt(p, Clearance::Turn) || grid_.blockedAt(p, Clearance::Body)) return -1;
  // The robot drives in along the line from the approach point q: the body's front reaches
  // beyond p by the overhang, and from q it must reach the roadmap.
  const double overhang = frontOverhang();
  const double res = grid_.resolution();
  const bool known = !config_.aggressive;
  constexpr int kDirections = 32;
  double best = kInf;
  int best_node = -1;
  for (int k = 0; k < kDirections; ++k) {
    const double a = 2.0 * kPi * k / kDirections;
    const Vec2 d(std::cos(a), std::sin(a));
    if (!grid_.segmentClear(p, p - overhang * d, Clearance::Body, known)) continue;
    std::optional<Vec2> q;
    // No longer than an exit: the robot leaves the way it came.
    for (double s = res; s <= config_.global.exit_max_m + 1e-9; s += res) {
      const Vec2 x = p + s * d;
      if (grid_.blockedAt(x, Clearance::Body) || (known && !grid_.knownFreeAt(x))) break;
      if (!grid_.blockedAt(x, Clearance::Turn)) {
        q = x;
        break;
      }
    }
    if (!q || !grid_.segmentClear(p, *q, Clearance::Body, known)) continue;
    const int node = cheapestLink(*q, tree, (p - *q).norm(), &best);
    if (node < 0) continue;
    best_node = node;
    *approach = *q;
  }
  return best_node;
}

int Planner::cheapestLink(const Vec2& q, const PrmTree& tree, double leg_m, double* best) const {
  std::vector<int> near;
  prm_.nodesNear(q, prm_.config().connect_radius_m, near);
  int best_node = -1;
  for (int id : near) {
    if (!tree.reachable(id)) continue;
    const Vec2 n = prm_.node(id).p;
    const double cost = tree.dist_m[static_cast<std::size_t>(id)] + (q - n).norm() + leg_m;
    if (cost >= *best || !prm_.passes(tree, id, q) || !prm_.edgeValid(grid_, n, q)) continue;
    *best = cost;
    best_node = id;
  }
  return best_node;
}

int Planner::linkTarget(Target& t, const PrmTree& tree) const {
  t.approach.reset();
  t.sidestep_yaw.reset();
  const int node = servesRevived(t.vp) ? linkSemantic(t.vp.p, tree, &t.approach)
                                       : linkNode(t.vp.p, tree, config_.global.semantic_link_m);
  if (node >= 0 || !sidestepping()) return node;
  return linkSidestep(t.vp.p, tree, &t.approach, &t.sidestep_yaw);
}

void Planner::linkMember(const SemanticTarget& st, const PrmTree& tree, Target& t) const {
  Target linked;
  const auto links = [&](const Vec2& p) {
    Target u = t;
    u.vp.p = p;
    u.node = linkTarget(u, tree);
    if (u.node < 0) return false;
    linked = std::move(u);
    return true;
  };
  if (linkedMember(st, links)) t = std::move(linked);
}

bool Planner::stepClear(const Vec2& a, const Vec2& b, double yaw) const {
  return grid_.sweptBoxClear(a, b, yaw, 0.5 * robot_.length_m + config_.safe_distance_m,
                             0.5 * robot_.width_m + config_.safe_distance_m, !config_.aggressive);
}

int Planner::linkSidestep(const Vec2& p, const PrmTree& tree, std::optional<Vec2>* approach,
                          std::optional<double>* yaw) const {
  approach->reset();
  yaw->reset();
  if (!grid_.blockedAt(p, Clearance::Turn) || grid_.blockedAt(p, Clearance::Body)) return -1;
  // Headings the body may hold at p (the box is the same turned by 180°), and the directions
  // it may step in from: the first place along each where it can turn is the approach point.
  constexpr int kHeadings = 8, kDirections = 16;
  const double res = grid_.resolution();
  const bool known = !config_.aggressive;
  // A step sideways is slower than driving: its length counts at the ratio of the speeds.
  const double slow = std::max(1.0, v_ / robot_.lateral_speed_max_mps);
  double best = kInf;
  int best_node = -1;
  for (int h = 0; h < kHeadings; ++h) {
    const double psi = kPi * h / kHeadings;
    if (!stepClear(p, p, psi)) continue;
    for (int k = 0; k < kDirections; ++k) {
      const double a = 2.0 * kPi * k / kDirections;
      const Vec2 d(std::cos(a), std::sin(a));
      std::optional<Vec2> q;
      for (double s = res; s <= config_.global.exit_max_m + 1e-9; s += res) {
        const Vec2 x = p + s * d;
        if (!stepClear(x - res * d, x, psi)) break;
        if (!grid_.blockedAt(x, Clearance::Turn) && (!known || grid_.knownFreeAt(x))) {
          q = x;
          break;
        }
      }
      if (!q) continue;
      const int node = cheapestLink(*q, tree, slow * (p - *q).norm(), &best);
      if (node < 0) continue;
      best_node = node;
      *approach = *q;
      *yaw = psi;
    }
  }
  return best_node;
}

bool Planner::exitPlan(const PlanInput& in, Plan& plan, const Vec2* avoid_dir) {
  const Vec2 robot(in.robot.x, in.robot.y);
  // Pressed close to something, the robot leaves keeping the clearance it has (as the PRM's
  // start links do).
  const Clearance along =
      grid_.blockedAt(robot, Clearance::Body) ? Clearance::Contact : Clearance::Body;
  const double step = grid_.resolution();
  double best = kInf;
  Vec2 best_q = robot;
  bool best_reverse = false;
  bool best_avoided = true;
  // The exit ends at least exit_min_m away (a shorter path would count as reached before the
  // robot moved), on the first stretch where the robot can turn, 0.45 m into it (the SAESM
  // counts it reached 0.3 m short). The shorter way out wins, except that a way to avoid (one
  // that led into a dead end) is taken only when it is the only one.
  const double min_m = config_.global.exit_min_m;
  // Where along `dir` the exit ends (-1: nowhere); clear(q) says whether the body gets from the
  // robot to q clear.
  auto exitLength = [&](const Vec2& dir, const auto& clear) {
    double first = -1.0, last = -1.0;
    for (double s = step; s <= config_.global.exit_max_m + 1e-9; s += step) {
      const Vec2 q = robot + s * dir;
      if (!clear(q)) break;
      const bool turn_ok = !grid_.blockedAt(q, Clearance::Turn);
      if (first < 0.0 && turn_ok) first = s;
      if (first < 0.0) continue;
      if (!turn_ok) break;
      last = s;
      if (s >= std::max(min_m, first + 0.45) - 1e-9) break;
    }
    return last;
  };
  for (const bool reverse : {false, true}) {
    const double yaw = in.robot.yaw + (reverse ? kPi : 0.0);
    const Vec2 dir(std::cos(yaw), std::sin(yaw));
    const double last = exitLength(dir, [&](const Vec2& q) {
      return grid_.segmentClear(robot, q, along, !config_.aggressive);
    });
    if (last < min_m - 1e-9) continue;
    const bool avoided = avoid_dir && dir.dot(*avoid_dir) > 0.7;
    if (!best_avoided && avoided) continue;
    if (best_avoided == avoided && last >= best) continue;
    best = last;
    best_q = robot + last * dir;
    best_reverse = reverse;
    best_avoided = avoided;
  }
  // A base that steps sideways may also step out holding its heading, the body box swept
  // along the step checked (straight on and back too: the box fits where the clearance disc
  // above may not, e.g. the way a step came in); a step counts at the ratio of the speeds.
  bool best_sideways = false;
  if (sidestepping()) {
    constexpr int kDirections = 16;
    const double slow = std::max(1.0, v_ / robot_.lateral_speed_max_mps);
    for (int k = 0; k < kDirections; ++k) {
      const double a = in.robot.yaw + 2.0 * kPi * k / kDirections;
      const Vec2 dir(std::cos(a), std::sin(a));
      const double last = exitLength(
          dir, [&](const Vec2& q) { return stepClear(q - step * dir, q, in.robot.yaw); });
      if (last < min_m - 1e-9) continue;
      const bool avoided = avoid_dir && dir.dot(*avoid_dir) > 0.7;
      if (!best_avoided && avoided) continue;
      if (best_avoided == avoided && slow * last >= best) continue;
      best = slow * last;
      best_q = robot + last * dir;
      best_reverse = false;
      best_avoided = avoided;
      best_sideways = true;
    }
  }
  if (!std::isfinite(best)) return false;
  plan.status = PlanStatus::Path;
  plan.exit = true;
  plan.reverse = best_reverse;
  if (best_sideways) {
    setPath(plan, {robot, best_q}, in.robot.yaw);
    plan.goal_tolerance_m = config_.global.sidestep_tolerance_m;
  } else {
    setPath(plan, {robot, best_q});
    plan.goal_tolerance_m = 0.0;
  }
  if (!exiting_) {
    plan.events.push_back(
        {in.stamp, "exit",
         format(best_sideways  ? "no room to turn at (%.1f, %.1f): stepping out sideways %.1f m"
                : best_reverse ? "no room to turn at (%.1f, %.1f): backing out %.1f m"
                               : "no room to turn at (%.1f, %.1f): driving on %.1f m",
                robot.x(), robot.y(), (best_q - robot).norm())});
  }
  exiting_ = true;
  return true;
}

void Planner::setPath(Plan& plan, const std::vector<Vec2>& raw,
                      std::optional<double> last_sideways) const {
  plan.path.clear();
  plan.path_length_m = 0.0;
  plan.unknown_length_m = 0.0;
  if (raw.empty()) return;
  plan.path.push_back({raw.front(), false});
  const double step = grid_.resolution();
  auto push = [&](const Vec2& q, bool unknown) {
    const double len = (q - plan.path.back().p).norm();
    if (len < 1e-9) return;
    plan.path.push_back({q, unknown});
    plan.path_length_m += len;
    if (unknown) plan.unknown_length_m += len;
  };
  for (std::size_t i = 1; i < raw.size(); ++i) {
    const Vec2 a = raw[i - 1], b = raw[i];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    auto unknownAt = [&](int k) { return !grid_.knownFreeAt(a + (b - a) * ((k + 0.5) / steps)); };
    bool run = unknownAt(0);
    for (int k = 1; k < steps; ++k) {
      const bool u = unknownAt(k);
      if (u == run) continue;
      push(a + (b - a) * (static_cast<double>(k) / steps), run);
      run = u;
    }
    push(b, run);
    if (last_sideways && i + 1 == raw.size()) {
      // The points pushed for this segment (it may have been split): stepped sideways.
      for (std::size_t k = plan.path.size(); k-- > 1 && (plan.path[k].p - a).norm() > 1e-9;) {
        plan.path[k].sideways = true;
        plan.path[k].yaw = *last_sideways;
      }
    }
  }
}

std::vector<Vec2> Planner::pathToTarget(const Target& t, const PrmTree& tree) const {
  std::vector<Vec2> path = prm_.pathTo(tree, t.node);
  if (!path.empty() && t.approach) path.push_back(*t.approach);
  if (!path.empty() && (path.back() - t.vp.p).norm() > 1e-6) path.push_back(t.vp.p);
  return path;
}

Plan Planner::plan(const PlanInput& in) {
  Plan plan;
  plan.sequence = ++sequence_;
  plan.stamp = in.stamp;
  const Vec2 robot(in.robot.x, in.robot.y);
  plan.start = robot;
  // Stopped: it stood (within 2 cm, and turned no more than 2°) since the cycle before.
  stopped_ = last_stamp_ >= 0 && toSec(in.stamp - last_stamp_) < 1.1 &&
             (robot - last_pose_.head<2>()).norm() < 0.02 &&
             std::abs(wrapAngle(in.robot.yaw - last_pose_.z())) < 2.0 * kPi / 180.0;
  last_stamp_ = in.stamp;
  last_pose_ = Vec3(robot.x(), robot.y(), in.robot.yaw);

  // Plans the SAESM refused: a refusal for their first viewpoint each.
  if (in.refused_plan > refused_seen_) {
    for (const auto& [seq, p] : recent_first_) {
      if (seq == in.refused_plan) ++refused_[keyOf(p)];
    }
    refused_seen_ = in.refused_plan;
  }

  // 1. Map mirror (frontier cells come with it, from the journal).
  syncMap(in, plan);
  syncLow(in);
  plan.map_version = map_version_;
  if (!started_) {
    grid_.assumeFreeDisc(robot, config_.start_free_radius_m);
    started_ = true;
  }

  // 2. Local planning horizon, dense PRM (prune at its rate, then sample where sparse).
  const Vec2 half = Vec2::Constant(config_.regions.lph_half_m);
  const Vec2 lph_lo = robot - half, lph_hi = robot + half;
  if (toSec(in.stamp - last_prune_) >= 1.0 / config_.prm.prune_rate_hz || in.stamp < last_prune_) {
    plan.stats.prm_pruned_nodes = prm_.prune(grid_, lph_lo, lph_hi, &plan.stats.prm_pruned_edges);
    prm_.relink(grid_, lph_lo, lph_hi, config_.prm.relink_per_prune);
    last_prune_ = in.stamp;
  }
  plan.stats.prm_added = prm_.sample(grid_, rng_, lph_lo, lph_hi);
  // Near the robot first, so that it always has nodes to link to.
  const Vec2 near_half = Vec2::Constant(config_.prm.start_radius_m);
  for (int i = 0; i < 20; ++i) {
    plan.stats.prm_added += prm_.sample(grid_, rng_, robot - near_half, robot + near_half) > 0;
  }
  plan.stats.prm_nodes = prm_.numAlive();
  plan.stats.prm_edges = prm_.numEdges();

  bookkeepVisits(robot, in.stamp, plan);

  // 3. Viewpoints: geometric IG where stale, semantic sector viewpoints.
  updateGeometric(robot, lph_lo, lph_hi, plan);
  // 4. Shortest paths from the robot (single source: A* to every goal at once).
  const PrmTree tree = prm_.shortestFrom(grid_, robot);
  updateSemantic(in.objects, robot, in.stamp, tree, plan);
  const std::vector<SemanticTarget> sem = semanticTargets();

  // 5. Regions: PDLS (or the baseline's selection) in the active regions that meet the LPH.
  std::vector<std::vector<int>> sem_of_region(regions_.size());
  for (std::size_t i = 0; i < sem.size(); ++i)
    sem_of_region[static_cast<std::size_t>(regionOf(sem[i].p))].push_back(static_cast<int>(i));
  std::vector<std::vector<int>> geo_of_region(regions_.size());
  std::unordered_map<int, double> ig_of_node;
  for (const auto& [cell, vp] : geo_) {
    if (vp.node < 0 || !vp.computed || !prm_.node(vp.node).alive || prm_.node(vp.node).corridor)
      continue;
    geo_of_region[static_cast<std::size_t>(regionOf(prm_.node(vp.node).p))].push_back(cell);
    ig_of_node[vp.node] = vp.ig;
  }
  for (auto& g : geo_of_region) std::sort(g.begin(), g.end());

  std::vector<FrontierBin> frontier;
  const bool nbv = config_.planner == "nbv";
  const bool lgs = config_.planner == "lgs";
  plan.stats.frontier_cells = grid_.numFrontierCells();
  // A region's stand-in: the PRM node the robot reaches nearest the centre of its frontier and
  // its semantic viewpoints, so that the global tour heads there.
  const auto stand_in = [&](int r, const std::vector<FrontierBin>& bins) {
    Region& region = regions_[static_cast<std::size_t>(r)];
    region.selection.clear();
    Vec2 c = Vec2::Zero();
    double w = 0.0;
    for (const FrontierBin& f : bins) {
      c += f.cells * grid_.binCenter2(f.bin);
      w += f.cells;
    }
    for (int i : sem_of_region[static_cast<std::size_t>(r)]) {
      c += sem[static_cast<std::size_t>(i)].p;
      w += 1.0;
    }
    if (w <= 0.0) return;
    c /= w;
    std::vector<int> near;
    prm_.nodesNear(c, config_.regions.grid_size_m, near);
    for (int id : near) {
      if (!tree.reachable(id) || prm_.node(id).corridor) continue;
      Target t;
      t.vp.p = prm_.node(id).p;
      t.vp.region = r;
      t.vp.local = false;
      t.node = id;
      region.selection.push_back(t);
      return;
    }
  };
  std::vector<int> waiting;
  for (int r = 0; r < static_cast<int>(regions_.size()); ++r) {
    Region& region = regions_[static_cast<std::size_t>(r)];
    const Vec2 lo = regionLo(r), hi = regionHi(r);
    const bool in_lph =
        lo.x() < lph_hi.x() && hi.x() > lph_lo.x() && lo.y() < lph_hi.y() && hi.y() > lph_lo.y();
    liveFrontier(r, frontier);
    const auto& sems = sem_of_region[static_cast<std::size_t>(r)];
    if (frontier.empty() && sems.empty()) {
      region = Region{};
      continue;
    }
    if (!in_lph) {
      // Outside the LPH: keep the last selection; a region never sampled, or left with nothing
      // (with global.reroute_abandoned_regions: its viewpoints abandoned), gets a stand-in. One
      // whose viewpoints were abandoned waits (below).
      if (region.sampled && !region.selection.empty()) continue;
      if (region.waiting) {
        waiting.push_back(r);
        continue;
      }
      if (config_.global.reroute_abandoned_regions) region.sampled = false;
      stand_in(r, frontier);
      continue;
    }
    ++plan.stats.sampled_regions;
    region = Region{};
    region.sampled = true;
    // Semantic candidates: the registered grid cells of this region, each with the frontier it
    // would see.
    std::vector<PdlsCandidate> sem_c;
    std::vector<Target> sem_t;
    for (int i : sems) {
      const SemanticTarget& st = sem[static_cast<std::size_t>(i)];
      Target t;
      t.vp.p = st.p;
      t.vp.kind = ViewpointKind::Semantic;
      t.vp.region = r;
      for (const SemanticViewpoint& m : st.members) {
        t.vp.object_ids.push_back(m.object_id);
        t.vp.sectors.push_back(m.sector);
      }
      t.node = linkTarget(t, tree);
      if (t.node < 0 && config_.semantic.link_members) linkMember(st, tree, t);
      t.vp.ig = computeIg(t.vp.p, &t.bins);
      sem_c.push_back({static_cast<int>(sem_t.size()), 0.0, t.bins});
      sem_t.push_back(std::move(t));
    }
    // Geometric candidates with R_nbv = ΣIG / ΣT along the A* path (Eq. 4–5).
    std::vector<PdlsCandidate> geo_c;
    std::vector<Target> geo_t;
    for (int cell : geo_of_region[static_cast<std::size_t>(r)]) {
      const GeoVp& vp = geo_.at(cell);
      // Unreachable viewpoints stay candidates (rewarded on the straight line): a region they
      // keep active must not look explored just because the robot is boxed in for now.
      if (vp.spent || vp.ig <= 0.0) continue;
      Target t;
      t.vp.p = prm_.node(vp.node).p;
      t.vp.region = r;
      t.vp.ig = vp.ig;
      t.node = vp.node;
      t.geo_cell = cell;
      t.bins = vp.bins;
      const bool reachable = tree.reachable(vp.node);
      const std::vector<Vec2> path =
          reachable ? prm_.pathTo(tree, vp.node) : std::vector<Vec2>{robot, t.vp.p};
      double ig_sum = reachable ? 0.0 : vp.ig;
      for (int id = reachable ? vp.node : -1; id >= 0;
           id = tree.parent[static_cast<std::size_t>(id)]) {
        const auto it = ig_of_node.find(id);
        if (it != ig_of_node.end()) ig_sum += it->second;
      }
      const double time = std::max(1e-3, travelTime(path, in.robot.yaw, in.speed_mps));
      geo_c.push_back({static_cast<int>(geo_t.size()), ig_sum / time, t.bins});
      geo_t.push_back(std::move(t));
    }
    plan.stats.geometric_candidates += static_cast<int>(geo_c.size());
    if (lgs || nbv) {
      // The ablation/baselines: one greedy pick per region of the largest weighted gain (the
      // semantic gain is semantic_weight per pending sector), no semantic priority.
      double best = 0.0;
      const Target* pick = nullptr;
      for (const Target& t : sem_t) {
        const double gain =
            t.vp.ig + config_.semantic_weight * static_cast<double>(t.vp.sectors.size());
        const double score = nbv && t.node >= 0
                                 ? gain / std::max(1e-3, travelTime(pathToTarget(t, tree),
                                                                    in.robot.yaw, in.speed_mps))
                                 : gain;
        if (score > best) {
          best = score;
          pick = &t;
        }
      }
      for (std::size_t i = 0; i < geo_t.size(); ++i) {
        const double score = nbv ? geo_c[i].reward : geo_t[i].vp.ig;
        if (geo_t[i].vp.ig >= config_.pdls.min_new_coverage_cells && score > best) {
          best = score;
          pick = &geo_t[i];
        }
      }
      if (pick) region.selection.push_back(*pick);
      continue;
    }
    const PdlsResult pd = runPdls(frontier, sem_c, geo_c, config_.pdls);
    for (int id : pd.semantic) region.selection.push_back(sem_t[static_cast<std::size_t>(id)]);
    for (int id : pd.geometric) region.selection.push_back(geo_t[static_cast<std::size_t>(id)]);
  }

  // 6. Global planner: ATSP from the robot through the selected viewpoints of every active
  // region, C_0k = travel time along the A* path, C_ij = c · ‖VP_i − VP_j‖ / v (Eq. 6–7).
  std::vector<Target> targets;
  for (const Region& region : regions_) {
    for (const Target& t : region.selection) targets.push_back(t);
  }
  if (targets.empty() && !waiting.empty()) {
    // Nothing else is left: the regions whose kept viewpoints were abandoned get stand-ins (an
    // abandoned stand-in gives up the frontier it stood for, so this ends).
    for (int r : waiting) {
      Region& region = regions_[static_cast<std::size_t>(r)];
      region.waiting = false;
      region.revisit = true;
      liveFrontier(r, frontier);
      stand_in(r, frontier);
      for (const Target& t : region.selection) targets.push_back(t);
    }
    plan.events.push_back(
        {in.stamp, "regions_revisited",
         format("nothing else left: %.0f regions whose viewpoints were abandoned get stand-ins "
                "(%.0f found)",
                static_cast<double>(waiting.size()), static_cast<double>(targets.size()))});
  }
  int active = 0;
  for (const Region& region : regions_) active += !region.selection.empty();
  plan.stats.active_regions = active;
  // The robot's roadmap component: how many PRM nodes it reaches.
  int component = 0;
  for (double d : tree.dist_m) component += d < kInf;
  // Tried again from a boxed-in robot, every abandoned sector would find no viewpoint the
  // roadmap reaches and be given up at once: they wait while the SAESM recovers, for a while.
  if (targets.empty() && config_.global.revive_wait_s > 0.0 &&
      component < config_.global.min_component_nodes && anyRevivable()) {
    if (revive_wait_since_ < 0) {
      revive_wait_since_ = in.stamp;
      plan.events.push_back(
          {in.stamp, "revive_waiting",
           format("abandoned sectors wait to be tried again: the robot reaches %.0f PRM nodes "
                  "(fewer than %.0f)",
                  static_cast<double>(component),
                  static_cast<double>(config_.global.min_component_nodes))});
    }
    if (toSec(in.stamp - revive_wait_since_) < config_.global.revive_wait_s) {
      plan.status = PlanStatus::NoPath;
      maybeExit(in, plan);
      return plan;
    }
  } else {
    revive_wait_since_ = -1;  // a later wait starts afresh
  }
  if (targets.empty() && reviveAbandoned(in.stamp, plan)) {
    plan.status = PlanStatus::Wait;
    return plan;
  }
  // The last sweep is ours: the baselines end where their method does. An attempt under way
  // goes on when something new to explore turns up meanwhile (the robot may stand in a gap the
  // roadmap cannot take it out of); exploration resumes after it.
  if (config_.sweep.enabled && config_.planner == "ours" &&
      (targets.empty() || sweep_.active || backout_) && sweep(in, tree, plan, targets.empty()))
    return plan;
  if (targets.empty()) {
    plan.status = PlanStatus::Complete;
    plan.exploration_complete = true;
    plan.events.push_back({in.stamp, "exploration_complete", "no active region remains"});
    return plan;
  }
  std::vector<Target> reachable;
  std::vector<std::vector<Vec2>> paths;
  std::vector<const Target*> unreachable;
  for (Target& t : targets) {
    if (t.node < 0 || !tree.reachable(t.node) || !prm_.node(t.node).alive) {
      t.approach.reset();
      t.sidestep_yaw.reset();
      t.node = t.vp.kind != ViewpointKind::Semantic ? linkNode(t.vp.p, tree) : linkTarget(t, tree);
    }
    const auto refused = refused_.find(keyOf(t.vp.p));
    if (refused != refused_.end() && refused->second >= config_.global.refused_plans) {
      refused_.erase(refused);
      abandon(t, in.stamp, plan, "the safety task refused every path to it");
      continue;
    }
    std::vector<Vec2> path = t.node >= 0 ? pathToTarget(t, tree) : std::vector<Vec2>{};
    if (path.size() < 2) {
      unreachable.push_back(&t);
      continue;
    }
    unreachable_.erase(keyOf(t.vp.p));
    reachable.push_back(t);
    paths.push_back(std::move(path));
  }
  // A viewpoint the roadmap never reaches while the robot itself moves freely (its component
  // is large) lies in a pocket the robot cannot enter: after a while it is abandoned, so that
  // exploration can end. A robot boxed in (small component) abandons nothing: that is a
  // pseudo-collision for the SAESM to recover from.
  if (component >= config_.global.min_component_nodes) {
    std::vector<int> near;
    for (const Target* t : unreachable) {
      // A pocket has the robot's roadmap at its mouth; a viewpoint far from every node the
      // robot reaches is cut off by the roadmap (a door not linked yet, the robot's part of it
      // not joined to the rest), which the sampling and the SAESM's recovery mend in time.
      prm_.nodesNear(t->vp.p, config_.global.pocket_m, near);
      const bool at_mouth =
          std::any_of(near.begin(), near.end(), [&](int id) { return tree.reachable(id); });
      if (!at_mouth) {
        unreachable_.erase(keyOf(t->vp.p));
        continue;
      }
      if (++unreachable_[keyOf(t->vp.p)] < config_.global.unreachable_cycles) continue;
      unreachable_.erase(keyOf(t->vp.p));
      abandon(*t, in.stamp, plan);
    }
  }
  // Time boxed in, leaking away at half the rate while viewpoints are reachable: a robot that
  // finds a path now and then but keeps ending up boxed in again (driving back and forth
  // between two spots) is stuck all the same.
  const double dt = last_plan_stamp_ < 0 ? 0.0 : std::min(1.0, toSec(in.stamp - last_plan_stamp_));
  last_plan_stamp_ = in.stamp;
  boxed_s_ = reachable.empty() ? boxed_s_ + dt : std::max(0.0, boxed_s_ - 0.5 * dt);
  if (reachable.empty() && config_.global.stuck_abandon_s > 0.0 &&
      boxed_s_ >= config_.global.stuck_abandon_s) {
    // Recovering has not mended it: what the robot cannot reach from here is given up.
    for (const Target* t : unreachable) {
      unreachable_.erase(keyOf(t->vp.p));
      abandon(*t, in.stamp, plan,
              format("no viewpoint reachable for %.0f s of recoveries",
                     config_.global.stuck_abandon_s));
    }
    boxed_s_ = 0.0;
  }
  if (reachable.empty()) {
    plan.status = PlanStatus::NoPath;
    plan.events.push_back(
        {in.stamp, "no_path",
         format("%.0f viewpoints in %.0f active regions, none reachable from the robot "
                "(%.0f PRM links): pseudo-collision",
                static_cast<double>(targets.size()), active, tree.root_links)});
    for (const Target& t : targets) plan.viewpoints.push_back(t.vp);
    maybeExit(in, plan);
    return plan;
  }
  const int n = static_cast<int>(reachable.size()) + 1;
  plan.stats.atsp_nodes = n;
  int first = 0;
  if (nbv) {
    // Next-best-view: straight to the single best gain per travel time.
    double best = -1.0;
    for (int k = 0; k < n - 1; ++k) {
      const Target& t = reachable[static_cast<std::size_t>(k)];
      const double gain =
          t.vp.ig + config_.semantic_weight * static_cast<double>(t.vp.sectors.size());
      const double score = gain / std::max(1e-3, travelTime(paths[static_cast<std::size_t>(k)],
                                                            in.robot.yaw, in.speed_mps));
      if (score > best) {
        best = score;
        first = k;
      }
    }
    plan.order = {first};
  } else {
    CostMatrix c(n);
    for (int k = 1; k < n; ++k) {
      const Target& t = reachable[static_cast<std::size_t>(k - 1)];
      double c0 = travelTime(paths[static_cast<std::size_t>(k - 1)], in.robot.yaw, in.speed_mps);
      if ((t.vp.p - previous_first_).norm() < 0.5) c0 *= 1.0 - config_.global.hysteresis;
      c(0, k) = c0;
      c(k, 0) = 0.0;
      for (int j = 1; j < n; ++j) {
        if (j == k) continue;
        c(k, j) = config_.global.time_cost_c *
                  (t.vp.p - reachable[static_cast<std::size_t>(j - 1)].vp.p).norm() / v_;
      }
    }
    AtspConfig ac = config_.global.atsp;
    ac.seed = config_.seed + plan.sequence;
    const AtspResult tour = solveOpenPath(c, ac, 0);
    for (std::size_t i = 1; i < tour.tour.size(); ++i) plan.order.push_back(tour.tour[i] - 1);
    first = plan.order.front();
  }
  // Two viewpoints taking turns as the first: the one first now stays first for a while.
  {
    std::vector<std::int64_t> keys;
    for (const Target& t : reachable) keys.push_back(keyOf(t.vp.p));
    bool locked_now = false;
    const int kept = first_lock_.choose(in.stamp, keys, first, &locked_now);
    if (locked_now) {
      plan.events.push_back(
          {in.stamp, "first_locked",
           format("viewpoint (%.1f, %.1f) and another take turns as the first: it stays first "
                  "for %.0f s",
                  reachable[static_cast<std::size_t>(kept)].vp.p.x(),
                  reachable[static_cast<std::size_t>(kept)].vp.p.y(), config_.global.flip_lock_s)});
    }
    if (kept != first) {
      plan.order.erase(std::remove(plan.order.begin(), plan.order.end(), kept), plan.order.end());
      plan.order.insert(plan.order.begin(), kept);
      first = kept;
    }
  }
  for (const Target& t : reachable) plan.viewpoints.push_back(t.vp);
  chaseFirst(reachable[static_cast<std::size_t>(first)], paths[static_cast<std::size_t>(first)],
             in.stamp, plan);
  previous_first_ = reachable[static_cast<std::size_t>(first)].vp.p;
  recent_first_.push_back({plan.sequence, previous_first_});
  while (recent_first_.size() > 16) recent_first_.pop_front();

  // 7. The path to the first viewpoint: A* on the PRM, shortcut under the AGC assumption, split
  // where it enters or leaves verified free space.
  std::vector<Vec2> chosen = paths[static_cast<std::size_t>(first)];
  // Edges outside the LPH are not pruned as the map grows: the chosen path's are checked now.
  // A stale one is cut off here (the robot drives the valid part while the next cycle routes
  // around it) and the whole roadmap is pruned once.
  for (std::size_t i = 2; i < chosen.size(); ++i) {
    if (prm_.edgeValid(grid_, chosen[i - 1], chosen[i])) continue;
    int edges = 0;
    const BoundsConfig& bb = config_.grid.bounds;
    const int nodes =
        prm_.prune(grid_, Vec2(bb.min_x_m, bb.min_y_m), Vec2(bb.max_x_m, bb.max_y_m), &edges);
    plan.stats.prm_pruned_nodes += nodes;
    plan.stats.prm_pruned_edges += edges;
    plan.events.push_back(
        {in.stamp, "stale_roadmap",
         format("edge at (%.1f, %.1f) of the path became blocked: roadmap pruned (%.0f nodes)",
                chosen[i - 1].x(), chosen[i - 1].y(), nodes)});
    chosen.resize(i);
    break;
  }
  // A viewpoint where the robot cannot turn is entered along its link from its node (the link
  // was checked for the body's overhang in that direction): shortcuts end at that node.
  std::vector<Vec2> raw;
  // (Standing at it already, the robot goes straight there rather than out to the node and back.)
  // A viewpoint stepped into sideways keeps its approach point (where the robot turns to the
  // step's heading) and the step.
  const Target& goal = reachable[static_cast<std::size_t>(first)];
  const bool step_in = goal.sidestep_yaw && goal.approach && chosen.size() >= 3 &&
                       (chosen.back() - goal.vp.p).norm() < 1e-9 &&
                       (chosen[chosen.size() - 2] - *goal.approach).norm() < 1e-9;
  if (chosen.size() >= 3 && grid_.blockedAt(chosen.back(), Clearance::Turn) &&
      ((chosen.back() - robot).norm() > 0.5 || step_in)) {
    raw = prm_.shortcut(grid_, std::vector<Vec2>(chosen.begin(), chosen.end() - 1));
    raw.push_back(chosen.back());
  } else {
    raw = prm_.shortcut(grid_, chosen);
  }
  plan.status = PlanStatus::Path;
  if (step_in && raw.size() >= 3) {
    setPath(plan, raw, *goal.sidestep_yaw);
    plan.goal_tolerance_m = config_.global.sidestep_tolerance_m;
    if ((goal.vp.p - last_step_in_).norm() > 0.5) {  // (a viewpoint moving a cell: the same)
      const Vec2 q = *goal.approach;
      plan.events.push_back(
          {in.stamp, "step_in",
           format("viewpoint (%.1f, %.1f) has no straight way in: ", goal.vp.p.x(), goal.vp.p.y()) +
               format("stepping in sideways from (%.1f, %.1f) at heading %.0f deg", q.x(), q.y(),
                      *goal.sidestep_yaw * 180.0 / kPi)});
    }
    last_step_in_ = goal.vp.p;
  } else {
    setPath(plan, raw);
  }
  maybeExit(in, plan);
  // Standing near a sector viewpoint, the robot may still be outside the observation space it
  // was scored in (the SAESM's goal tolerance short of it, over the space's edge): then the
  // path there ends within semantic.goal_tolerance_m.
  if (!plan.exit && config_.semantic.goal_tolerance_m > 0.0 && !goal.vp.object_ids.empty() &&
      (goal.vp.p - robot).norm() <= config_.semantic.reach_m) {
    for (std::size_t i = 0; i < goal.vp.object_ids.size(); ++i) {
      const auto it = objects_.find(goal.vp.object_ids[i]);
      if (it != objects_.end() && !inSectorSpace(it->second.box, robot, goal.vp.sectors[i])) {
        plan.goal_tolerance_m = config_.semantic.goal_tolerance_m;
      }
    }
  }
  return plan;
}

namespace {
// What a box on the lattice meets, by kind.
std::string meetsText(const Lattice::Misfit& f) {
  return format("meets %.0f occupied columns, ", static_cast<double>(f.occupied)) +
         format(
             "%.0f free on the map but seen occupied since the sweep began or an object "
             "model's, and %.0f not known free",
             static_cast<double>(f.blocked), static_cast<double>(f.unknown));
}

// Where the body stands at none of a lattice's goal points: what blocks the nearest fit.
std::string misfitText(const Lattice& lat) {
  const Lattice::Misfit f = lat.misfit();
  if (f.fits > 0) return "";
  return format("; the body stands at none of them: the nearest fit, at (%.2f, %.2f) heading ",
                f.p.x(), f.p.y()) +
         format("%.0f°, ", f.yaw * 180.0 / kPi) + meetsText(f);
}

// Why a lattice path from where the robot stands was not found: its own box there, or no way on.
std::string startText(const Lattice& lat, const Vec2& p, double yaw) {
  const std::optional<Lattice::Misfit> f = lat.misfitAt(p, yaw);
  if (!f) return " (it stands off the lattice's window)";
  if (f->fits > 0 && lat.goals() == 0)
    return format(
        " (its box, at heading %.0f°, fits there; no place in its observation space "
        "sees the model on the map as it is now)",
        f->yaw * 180.0 / kPi);
  if (f->fits > 0)
    return format(
        " (its box, at heading %.0f°, fits there; no way leads on to any of its %.0f "
        "goal places)",
        f->yaw * 180.0 / kPi, static_cast<double>(lat.goals()));
  return format(" (its box there, at heading %.0f°, ", f->yaw * 180.0 / kPi) + meetsText(*f) + ")";
}
}  // namespace

std::unique_ptr<Lattice> Planner::sweepLattice(const mapping::ObjectSummary& o, int m,
                                               const Vec2& origin, int* goals,
                                               std::span<const mapping::ObjectSummary> objects,
                                               double deeper_m, double max_occluded) {
  const SemanticConfig& sc = config_.semantic;
  const SectorConfig inner = innerSectors(sc.sectors, grid_.resolution());
  const double reach = sc.sectors.radius_m + config_.sweep.window_m;
  const BoundsConfig& b = config_.grid.bounds;
  Vec2 lo = o.W_box.min.head<2>() - Vec2::Constant(reach);
  Vec2 hi = o.W_box.max.head<2>() + Vec2::Constant(reach);
  // A robot not far outside it is taken in (with room about it): from a gap where it cannot turn
  // the roadmap may reach nothing, the lattice still does.
  const Vec2 out = (origin - hi).cwiseMax(lo - origin).cwiseMax(Vec2::Zero());
  if (out.norm() <= config_.sweep.reach_robot_m) {
    lo = lo.cwiseMin(origin - Vec2::Constant(1.0));
    hi = hi.cwiseMax(origin + Vec2::Constant(1.0));
  }
  lo = lo.cwiseMax(Vec2(b.min_x_m, b.min_y_m));
  hi = hi.cwiseMin(Vec2(b.max_x_m, b.max_y_m));
  LatticeBody body;
  // The lattice counts a column where its square meets the box; the SAESM, which checks the
  // path, where its centre lies within the safe distance of the body. Half a cell less here is
  // the same test for a box along the grid, and stricter for one turned.
  const double margin = std::max(0.0, config_.safe_distance_m - 0.5 * grid_.resolution());
  body.half_length_m = 0.5 * robot_.length_m + margin;
  body.half_width_m = 0.5 * robot_.width_m + margin;
  body.sideways = robot_.lateral_speed_max_mps > 0.0;
  body.speed_mps = robot_.linear_speed_min_mps;
  body.lateral_speed_mps = robot_.lateral_speed_max_mps;
  body.turn_rate_radps = robot_.angular_speed_min_radps;
  body.known_only = true;
  body.clearance_m = config_.sweep.clearance_m;
  body.clearance_cost = config_.sweep.clearance_cost;
  auto lat = std::make_unique<Lattice>(grid_, body, lo, hi, origin);
  // Columns the map may show free at the moment block the lattice too, for it takes the body as
  // close as the map allows:
  // - every column seen occupied in the window since the sweep began: an edge cell that flickers
  //   between occupied and free (a voxel the low drywall's corner only part fills) would let the
  //   lattice plan through it when free and the SAESM refuse it when not;
  // - the object models' voxels in the body band: the map's rays past an object's thin parts (a
  //   window frame's braces, 3 cm across) clear them, the models keep every hit, and the LiDAR
  //   does not see that low that close.
  {
    const double z_lo = config_.grid.floor_z_m + config_.grid.obstacle_min_height_m;
    const double z_hi = config_.grid.floor_z_m + robot_.height_m;
    const Vec2 pad = Vec2::Constant(std::hypot(body.half_length_m, body.half_width_m) + 0.2);
    std::vector<std::array<int, 2>> cols;
    const auto c0 = grid_.columnOf(lo - pad), c1 = grid_.columnOf(hi + pad);
    for (int y = c0[1]; y <= c1[1]; ++y) {
      for (int x = c0[0]; x <= c1[0]; ++x) {
        if (grid_.inBounds2(x, y) && grid_.columnOccupied(x, y))
          sweep_occupied_.insert((static_cast<std::int64_t>(x) << 32) |
                                 static_cast<std::uint32_t>(y));
      }
    }
    for (const std::int64_t k : sweep_occupied_) {
      const int x = static_cast<int>(k >> 32),
                y = static_cast<int>(static_cast<std::int32_t>(k & 0xffffffff));
      if (x >= c0[0] && x <= c1[0] && y >= c0[1] && y <= c1[1]) cols.push_back({x, y});
    }
    for (const auto& other : objects) {
      for (const Vec3f& v : other.W_voxels) {
        if (v.z() < z_lo || v.z() > z_hi) continue;
        const Vec2 q(v.x(), v.y());
        if ((q - (lo - pad)).minCoeff() < 0.0 || ((hi + pad) - q).minCoeff() < 0.0) continue;
        cols.push_back(grid_.columnOf(q));
      }
    }
    lat->block(cols);
  }
  // A goal stands margin_m inside the space (and deeper_m more on a try deeper in); deeper is
  // better: the view is taken from the camera, which stands off the body's centre at whichever
  // way along its heading the robot ends up facing, the model's box is only as good as a voxel,
  // and the robot stops within tolerance_m of the goal.
  const SweepConfig& cfg = config_.sweep;
  const double need = cfg.margin_m + deeper_m;
  const double camera = std::hypot(robot_.camera.x_m, robot_.camera.y_m);
  const double no = std::numeric_limits<double>::infinity();
  *goals = lat->solve([&](const Vec2& p) {
    const double margin = sectorMargin(o.W_box, p, m, inner);
    if (margin < need) return no;
    const ObservationScore sc2 =
        observationScore(o, Vec3(p.x(), p.y(), camera_z_), grid_, pano_, sc);
    if (sc2.occluded_fraction > (max_occluded >= 0.0 ? max_occluded : sc.max_occluded_fraction) ||
        sc2.incomplete_fraction > sc.max_incomplete_fraction)
      return no;
    const double depth = margin - need - camera;
    return cfg.depth_m > 0.0 ? cfg.depth_cost_s * std::max(0.0, 1.0 - depth / cfg.depth_m) : 0.0;
  });
  return lat;
}

bool Planner::sweep(const PlanInput& in, const PrmTree& tree, Plan& plan, bool start_new) {
  const SweepConfig& cfg = config_.sweep;
  const SemanticConfig& sc = config_.semantic;
  const Vec2 robot(in.robot.x, in.robot.y);
  auto find = [&](int id) -> const mapping::ObjectSummary* {
    for (const auto& o : in.objects) {
      if (o.id == id) return &o;
    }
    return nullptr;
  };
  // A sector the model counts observed, but only from places near its space's edges, where a
  // voxel more or less of the model's box decides (sweep.edge_m).
  const SectorConfig inner = innerSectors(sc.sectors, grid_.resolution());
  auto edgeOnly = [&](const mapping::ObjectSummary& o, int m) {
    if (cfg.edge_m <= 0.0 || o.W_box.empty() || sectorPending(o, m, sc)) return false;
    for (const Vec3& p : o.W_observed_from) {
      if (sectorMargin(o.W_box, p.head<2>(), m, inner) >= cfg.edge_m) return false;
    }
    return true;
  };
  auto pending = [&](const mapping::ObjectSummary& o, int m) {
    return sectorPending(o, m, sc) || edgeOnly(o, m);
  };
  // A lattice path as this cycle's plan, from the segment the robot is on (it never goes back).
  auto emit = [&](const LatticePath& lp, std::size_t& segment, bool& emitted) {
    auto dist = [&](const Vec2& s0, const Vec2& d) {
      const double t = d.squaredNorm() > 1e-12
                           ? std::clamp((robot - s0).dot(d) / d.squaredNorm(), 0.0, 1.0)
                           : 0.0;
      return (s0 + t * d - robot).norm();
    };
    for (std::size_t k = segment + 1; k < lp.steps.size(); ++k) {
      const Vec2 a = lp.steps[k - 1].p, ab = lp.steps[k].p - a;
      const Vec2 pa = segment == 0 ? lp.start : lp.steps[segment - 1].p;
      if (dist(a, ab) < dist(pa, lp.steps[segment].p - pa) - 1e-9) segment = k;
    }
    plan.status = PlanStatus::Path;
    plan.lattice = true;
    plan.keep = emitted;
    emitted = true;
    plan.path.push_back(PathPoint{robot, false, false, 0.0});
    Vec2 from = robot;
    for (std::size_t k = segment; k < lp.steps.size(); ++k) {
      const double yaw = lp.steps[k].yaw;
      plan.path.push_back(
          PathPoint{lp.steps[k].p, false, std::isfinite(yaw), std::isfinite(yaw) ? yaw : 0.0});
      plan.path_length_m += (lp.steps[k].p - from).norm();
      from = lp.steps[k].p;
    }
    plan.goal_tolerance_m = cfg.tolerance_m;
  };
  auto end = [&](const std::string& why) {
    plan.events.push_back(
        {in.stamp, "sweep_ended",
         format("object %.0f sector %.0f: ", sweep_.object, sweep_.sector) + why});
    // Where the roadmap does not reach the robot (a gap it cannot turn in), it backs out the
    // way it came, holding each step's heading, to where its lattice path began.
    int component = 0;
    for (double d : tree.dist_m) component += d < 1e300;
    if (sweep_.path && component < config_.global.min_component_nodes) {
      const LatticePath& lp = *sweep_.path;
      LatticePath back;
      back.start = robot;
      for (std::size_t k = std::min(sweep_.segment, lp.steps.size() - 1) + 1; k-- > 0;) {
        const Vec2 from = k == 0 ? lp.start : lp.steps[k - 1].p;
        double yaw = lp.steps[k].yaw;
        if (!std::isfinite(yaw)) {
          const Vec2 d = lp.steps[k].p - from;
          yaw = std::atan2(d.y(), d.x());
        }
        back.steps.push_back({from, yaw});
      }
      backout_ = Backout{back, 0, false, plan.sequence};
      plan.events.push_back({in.stamp, "sweep_backout",
                             format("the roadmap does not reach (%.1f, %.1f): backing out %.0f "
                                    "steps the way it came",
                                    robot.x(), robot.y(), static_cast<double>(back.steps.size()))});
    }
    sweep_ = Sweep{};
  };
  if (!sweep_begun_ && start_new) {
    sweep_begun_ = true;
    plan.events.push_back(
        {in.stamp, "sweep_began", "exploration done: the sectors left are tried on the lattice"});
  }
  // Cycles further apart than this: exploration took over meanwhile (something new to see turned
  // up), and the sweep's clocks stood still.
  constexpr double kTakenOverS = 2.0;
  if (sweep_begun_) {
    if (sweep_last_cycle_ >= 0 && toSec(in.stamp - sweep_last_cycle_) <= kTakenOverS)
      sweep_spent_s_ += toSec(in.stamp - sweep_last_cycle_);
    sweep_last_cycle_ = in.stamp;
  }
  if (backout_) {
    if ((robot - backout_->path.steps.back().p).norm() <= cfg.tolerance_m + 0.05) {
      backout_.reset();
    } else if (in.refused_plan >= backout_->first_sequence) {
      plan.events.push_back({in.stamp, "sweep_backout", "the safety task refused the way back"});
      backout_.reset();
    } else {
      emit(backout_->path, backout_->segment, backout_->emitted);
      return true;
    }
  }
  if (sweep_spent_s_ > cfg.budget_s || (cfg.deadline_s > 0.0 && toSec(in.stamp) > cfg.deadline_s)) {
    if (sweep_.active) end("the sweep's time is over");
    return false;
  }
  // Exploration took over for a while: the attempt's clocks stood still meanwhile too.
  if (sweep_.active && sweep_.last_cycle >= 0 &&
      toSec(in.stamp - sweep_.last_cycle) > kTakenOverS) {
    const TimeNs gap = in.stamp - sweep_.last_cycle;
    sweep_.started += gap;
    sweep_.due += gap;
    sweep_.best_at += gap;
    sweep_.left_at += gap;
    if (sweep_.arrived >= 0) sweep_.arrived += gap;
  }
  sweep_.last_cycle = in.stamp;
  // The way left along the lattice path from where the robot stands.
  auto leftOnPath = [&]() {
    const LatticePath& lp = *sweep_.path;
    const std::size_t seg = std::min(sweep_.segment, lp.steps.size() - 1);
    double left = (lp.steps[seg].p - robot).norm();
    for (std::size_t k = seg + 1; k < lp.steps.size(); ++k)
      left += (lp.steps[k].p - lp.steps[k - 1].p).norm();
    return left;
  };
  // A refusal where the robot stands nearer the goal than at the one before (along the lattice
  // path, by more than a body's step): the map narrowed ahead as it came closer, which is no
  // reason yet to give up.
  auto refusedNearer = [&]() {
    if (!sweep_.path) return false;
    const double left = leftOnPath();
    const bool nearer = left < std::min(sweep_.refused_left_m, sweep_.path->length_m) - 0.3;
    sweep_.refused_left_m = std::min(sweep_.refused_left_m, left);
    return nearer;
  };
  // A lattice path taken from now on has the lattice's time for it half as long again, and the
  // dwell at its end; and past that, for as long as the robot keeps getting on along it (the
  // safety task holds it to a creep where the space behind a backing body is not verified free).
  auto allow = [&](const LatticePath& lp) {
    sweep_.due = std::max(sweep_.due, in.stamp + fromSec(1.5 * lp.cost_s + sc.dwell_s));
    sweep_.left_m = 1e300;
    sweep_.left_at = in.stamp;
  };
  if (sweep_.active && sweep_.path) {
    const double left = leftOnPath();
    if (left < sweep_.left_m - 0.2) {
      sweep_.left_m = left;
      sweep_.left_at = in.stamp;
    }
  }
  const bool getting_on =
      sweep_.active && sweep_.path && toSec(in.stamp - sweep_.left_at) <= cfg.stall_s;
  // The attempt under way: observed, refused, out of time or dwelt at its end in vain.
  if (sweep_.active) {
    const mapping::ObjectSummary* o = find(sweep_.object);
    if (!o || !pending(*o, sweep_.sector)) {
      end(o ? "observed" : "its model is gone");
    } else if (in.refused_plan >= sweep_.first_sequence && sweep_.path && !refusedNearer() &&
               ++sweep_.refusals > 2) {
      // (Refusals of the way there by the roadmap do not count: the roadmap's path is planned
      // again each cycle on the map as it is, and timeout_s and stall_s bound that way.)
      end("the safety task refused its path three times without the robot getting nearer");
    } else if (in.refused_plan >= sweep_.first_sequence) {
      // The map changed under the path (the robot sees the place closer up now): a new one
      // from where it stands, on the map as it is.
      plan.events.push_back({in.stamp, "sweep_replanned",
                             format("object %.0f sector %.0f: the safety task refused its path",
                                    sweep_.object, sweep_.sector)});
      sweep_.first_sequence = plan.sequence;
      if (sweep_.path) {
        // On from where it stands: a way there of its own, with stall_s of its own (a recovery
        // may take the robot back first; the first builds kept the way before's clock, and the
        // attempt ended the moment the robot moved).
        sweep_.path.reset();
        sweep_.entry = robot;
        sweep_.best_m = 1e300;
        sweep_.best_at = in.stamp;
      }
    } else if (in.stamp > sweep_.due && !getting_on) {
      end(format("not observed in %.0f s", toSec(in.stamp - sweep_.started)));
    } else if (sweep_.arrived >= 0 && toSec(in.stamp - sweep_.arrived) > sc.dwell_s) {
      // Stood there in vain (the model's space is only as good as its box): a goal deeper in,
      // from where it stands, while there is one.
      std::optional<LatticePath> deeper;
      if (sweep_.deeper < cfg.deeper && o) {
        int goals = 0;
        const double extra = sweep_.depth_m + (sweep_.deeper + 1) * cfg.deeper_m;
        deeper =
            sweepLattice(*o, sweep_.sector, robot, &goals, in.objects, extra, sweep_.max_occluded)
                ->pathFrom(robot, in.robot.yaw, !grid_.blockedAt(robot, Clearance::Turn));
        ++sweep_.deeper;
        if (deeper) {
          allow(*deeper);
          plan.events.push_back(
              {in.stamp, "sweep_deeper",
               format("object %.0f sector %.0f: not observed after %.0f s at the lattice path's "
                      "end; ",
                      sweep_.object, sweep_.sector, sc.dwell_s) +
                   format("%.0f cm deeper in: %.0f steps, %.1f m", 100.0 * extra,
                          static_cast<double>(deeper->steps.size()), deeper->length_m)});
          // On from the old path's end, so that backing out retraces both.
          std::size_t from = 0;
          if (sweep_.path) {
            LatticePath joined = *sweep_.path;
            from = joined.steps.size();
            joined.steps.insert(joined.steps.end(), deeper->steps.begin(), deeper->steps.end());
            joined.cost_s += deeper->cost_s;
            joined.length_m += deeper->length_m;
            deeper = std::move(joined);
          }
          sweep_.path = std::move(deeper);
          sweep_.segment = from;
          sweep_.emitted = false;
          sweep_.arrived = -1;
          sweep_.first_sequence = plan.sequence;
        }
      }
      if (sweep_.arrived >= 0)
        end(format("not observed after %.0f s at the lattice path's end", sc.dwell_s));
    }
  }
  // Out of where the attempt that just ended left the robot first.
  if (backout_ && !sweep_.active) {
    emit(backout_->path, backout_->segment, backout_->emitted);
    return true;
  }
  // Where the lattice starts, unless the lattice path from the robot is quicker: a place the
  // roadmap reaches, where the robot can turn or which it enters driving straight in from the
  // roadmap's node at a heading the lattice goes on from; the cheapest by the roadmap's distance
  // and the lattice's time (the lattice's slow speed and turns make a long way on it dear). Every
  // other lattice point: neighbours differ by little, and linking costs.
  struct EntryChoice {
    std::optional<Vec2> entry;
    std::optional<LatticePath> direct;
    int reach = 0, linked = 0;
  };
  auto chooseEntry = [&](Lattice& lat) {
    EntryChoice out;
    out.direct = lat.pathFrom(robot, in.robot.yaw, !grid_.blockedAt(robot, Clearance::Turn));
    double best_cost = out.direct ? out.direct->cost_s : 1e300;
    for (int j = 0; j < lat.rows(); j += 2) {
      for (int i = 0; i < lat.cols(); i += 2) {
        if (!std::isfinite(lat.cost(i, j))) continue;
        ++out.reach;
        if (lat.cost(i, j) >= best_cost) continue;
        const Vec2 q = lat.point(i, j);
        const int node = linkNode(q, tree);
        if (node < 0) continue;
        ++out.linked;
        const Vec2 in_dir = q - prm_.node(node).p;
        double c = lat.cost(i, j);
        if (grid_.blockedAt(q, Clearance::Turn)) {
          if (in_dir.norm() < 1e-6) continue;
          c = lat.cost(i, j, Lattice::nearestHeading(std::atan2(in_dir.y(), in_dir.x())));
          if (!std::isfinite(c)) continue;
        }
        const double total = (tree.dist_m[static_cast<std::size_t>(node)] + in_dir.norm()) / v_ + c;
        if (total < best_cost - 1e-9) {
          best_cost = total;
          out.entry = q;
        }
      }
    }
    return out;
  };
  // The next sector, of those not tried as often as allowed: first those the robot tried to
  // reach and never stood inside (what the lattice is for), then those it never tried (no
  // viewpoint it could use), then those it stood in without the view, then those observed at
  // their space's edge only; the nearest object's first within each.
  auto tier = [&](int id, int m, bool edge) {
    if (edge) return 3;
    const auto it = objects_.find(id);
    if (it == objects_.end() || m >= static_cast<int>(it->second.sectors.size())) return 1;
    const SectorState& s = it->second.sectors[static_cast<std::size_t>(m)];
    if (s.visits_in_space > 0) return 2;
    return s.attempts < 0 || s.abandoned > 0 ? 0 : 1;
  };
  int solves = 0;
  std::unique_ptr<Lattice> lat;
  // lat is one half a cell over from the robot's (SweepConfig::entry_shift): the robot stands
  // on none of its points.
  bool lat_shifted = false;
  while (!sweep_.active) {
    if (!start_new) return false;
    const mapping::ObjectSummary* pick = nullptr;
    int pick_m = -1;
    bool pick_edge = false;
    double best = 1e300;
    for (const auto& o : in.objects) {
      if (sc.confirmed_only && !o.confirmed) continue;
      if (o.W_voxels.empty() || o.W_box.empty()) continue;
      const double d = (o.W_box.center().head<2>() - robot).norm();
      for (int m = 0; m < sc.sectors.count; ++m) {
        const bool edge = edgeOnly(o, m);
        if (!(edge || sectorPending(o, m, sc)) || swept_[{o.id, m}] >= cfg.attempts) continue;
        const double key = 1e6 * tier(o.id, m, edge) + d;
        if (key < best - 1e-9) {
          best = key;
          pick = &o;
          pick_m = m;
          pick_edge = edge;
        }
      }
    }
    if (!pick) return false;  // nothing left: exploration is complete
    if (solves++ >= cfg.solves_per_cycle) {
      plan.status = PlanStatus::Wait;  // more next cycle
      return true;
    }
    ++swept_[{pick->id, pick_m}];
    const double depth = pick_edge ? cfg.edge_m : 0.0;
    const std::string what = format("object %.0f sector %.0f: ", pick->id, pick_m);
    // Goals with the model in clear view first; where none is reached, the fallback's, which may
    // hide more of it (another solve).
    const bool fallback = cfg.fallback_occluded_fraction > sc.max_occluded_fraction;
    EntryChoice choice;
    std::string why;
    double occluded = -1.0;
    int goals = 0;
    for (const double limit : {-1.0, cfg.fallback_occluded_fraction}) {
      if (limit >= 0.0) {
        if (!fallback) break;
        ++solves;
      }
      goals = 0;
      occluded = limit;
      lat = sweepLattice(*pick, pick_m, robot, &goals, in.objects, depth, limit);
      choice = EntryChoice{};
      if (goals == 0) {
        why = "no place in its observation space sees the model";
        continue;
      }
      choice = chooseEntry(*lat);
      if (choice.entry || choice.direct) break;
      why = format("the lattice reaches none of its %.0f places from where the roadmap goes ",
                   static_cast<double>(goals)) +
            format("(%.0f lattice points lead there, %.0f of them linked)", choice.reach,
                   choice.linked) +
            misfitText(*lat);
    }
    // A lattice half a cell over (SweepConfig::entry_shift): only its entries count, for the
    // robot stands on none of its points.
    if (!choice.entry && !choice.direct && cfg.entry_shift && goals > 0) {
      ++solves;
      int shifted_goals = 0;
      const Vec2 over = robot + Vec2::Constant(0.5 * grid_.resolution());
      auto other = sweepLattice(*pick, pick_m, over, &shifted_goals, in.objects, depth, occluded);
      EntryChoice c = chooseEntry(*other);
      if (c.entry) {
        choice = EntryChoice{};
        choice.entry = c.entry;
        lat = std::move(other);
        lat_shifted = true;
      } else {
        why += " (nor on a lattice half a cell over)";
      }
    }
    if (!choice.entry && !choice.direct) {
      if (fallback)
        why += format(" (goals hiding up to %.0f %% of the model allowed)",
                      100.0 * cfg.fallback_occluded_fraction);
      plan.events.push_back({in.stamp, "sweep_skipped", what + why});
      continue;
    }
    sweep_ = Sweep{};
    sweep_.object = pick->id;
    sweep_.sector = pick_m;
    sweep_.depth_m = depth;
    sweep_.max_occluded = occluded;
    sweep_.started = in.stamp;
    sweep_.last_cycle = in.stamp;
    sweep_.due = in.stamp + fromSec(cfg.timeout_s);
    sweep_.first_sequence = plan.sequence;
    if (choice.entry) {
      sweep_.entry = choice.entry;
    } else {
      allow(*choice.direct);
      sweep_.path = std::move(choice.direct);
    }
    sweep_.active = true;
    plan.events.push_back(
        {in.stamp, "sweep_started",
         what +
             (sweep_.path
                  ? format("a lattice path of %.0f steps, %.1f m, from the robot",
                           static_cast<double>(sweep_.path->steps.size()), sweep_.path->length_m)
                  : format("by the roadmap to (%.1f, %.1f), where the lattice starts",
                           sweep_.entry->x(), sweep_.entry->y())) +
             (depth > 0.0 ? format(" (observed within %.0f cm of its space's edge only)",
                                   100.0 * cfg.edge_m)
                          : std::string()) +
             (lat_shifted ? std::string(" (on a lattice half a cell over from the robot's)")
                          : std::string()) +
             (occluded >= 0.0 ? format(" (no place with the model in clear view is reached: "
                                       "its goals hide up to %.0f %% of it)",
                                       100.0 * occluded)
                              : std::string())});
  }
  const mapping::ObjectSummary* o = find(sweep_.object);
  // No lattice path from where the robot stands to the attempt's goals. The lattice's points lie
  // at multiples of its resolution from the robot, and where the body fits into the observation
  // space only along a strip narrower than that (between a desk's edge and the space's bound:
  // the office's chair 5, sector 3), none of them may lie in it: the lattices from points a few
  // centimetres along the robot's heading (it drives there straight, then on along the lattice
  // path). Then, where the attempt's goals keep the model in clear view, the fallback's goals,
  // from the robot and from those points, as when an attempt starts (the map changed since: a
  // cell newly seen occupied, the edge of a table at the LiDAR's height, may hide the view from
  // every place there was: the office's chair 8, sector 1). One such solve a cycle.
  const bool can_fall_back = cfg.fallback_occluded_fraction > sc.max_occluded_fraction;
  // The tries left after a solve from the robot found no path (its lattice's goals: `goals`).
  auto planRetries = [&](int goals) {
    sweep_.retries.clear();
    sweep_.next_retry = 0;
    constexpr std::array<double, 6> kShifts = {0.05, -0.05, 0.025, -0.025, 0.075, -0.075};
    if (goals > 0) {
      for (const double d : kShifts) sweep_.retries.push_back({d, sweep_.max_occluded});
    }
    if (can_fall_back && sweep_.max_occluded < cfg.fallback_occluded_fraction) {
      sweep_.retries.push_back({0.0, cfg.fallback_occluded_fraction});
      for (const double d : kShifts) sweep_.retries.push_back({d, cfg.fallback_occluded_fraction});
    }
  };
  // Tries planned and not all used (`retries` empty: none planned, or a path found).
  auto triesLeft = [&]() {
    return !sweep_.retries.empty() && sweep_.next_retry < sweep_.retries.size();
  };
  // The next try: its lattice into `l`, and its path (from the robot) where it has one.
  auto retry = [&](std::unique_ptr<Lattice>& l) -> std::optional<LatticePath> {
    const Sweep::Retry r = sweep_.retries[sweep_.next_retry++];
    const double h = Lattice::headingAngle(Lattice::nearestHeading(in.robot.yaw));
    const Vec2 q = robot + r.shift_m * Vec2(std::cos(h), std::sin(h));
    int goals = 0;
    l = sweepLattice(*o, sweep_.sector, q, &goals, in.objects, sweep_.depth_m, r.max_occluded);
    auto path = l->pathFrom(q, h, !grid_.blockedAt(q, Clearance::Turn));
    if (!path) return path;
    if (r.shift_m != 0.0) {
      path->start = robot;
      path->start_yaw = in.robot.yaw;
      path->steps.insert(path->steps.begin(), LatticeStep{q, h});
      path->length_m += std::abs(r.shift_m);
      path->cost_s += std::abs(r.shift_m) / std::max(1e-3, robot_.linear_speed_min_mps);
    }
    const bool fell_back = r.max_occluded != sweep_.max_occluded;
    sweep_.max_occluded = r.max_occluded;
    sweep_.retries.clear();
    plan.events.push_back(
        {in.stamp, fell_back ? "sweep_fallback" : "sweep_shifted",
         format("object %.0f sector %.0f: ", sweep_.object, sweep_.sector) +
             format("no lattice path from (%.2f, %.2f)", robot.x(), robot.y()) +
             (fell_back ? std::string(" to a place with the model in clear view") : "") +
             format(": one of %.0f steps, %.1f m", static_cast<double>(path->steps.size()),
                    path->length_m) +
             (r.shift_m != 0.0 ? format(", from %.1f cm along its heading", 100.0 * r.shift_m)
                               : std::string()) +
             (fell_back ? format(", to a place hiding up to %.0f %% of it", 100.0 * r.max_occluded)
                        : std::string())});
    return path;
  };
  // What an attempt that found no path after its tries says.
  auto triedText = [&]() {
    std::string t = sweep_.no_path_why;
    if (sweep_.next_retry > 0)
      t += format(" (nor after %.0f tries from points along its heading",
                  static_cast<double>(sweep_.next_retry)) +
           (can_fall_back ? format(" and with goals hiding up to %.0f %% of the model)",
                                   100.0 * cfg.fallback_occluded_fraction)
                          : std::string(")"));
    return t;
  };
  // Driving to where the lattice starts: stopped there (or anywhere on the way), the path from
  // the robot. (Not while it drives: by the time the safety task has the plan, the robot would
  // stand off the path's first step, and the piece it drives from there to the step's end is one
  // the lattice never checked.)
  if (!sweep_.path && sweep_.entry && stopped_ && !lat_shifted) {
    const bool at_entry = (robot - *sweep_.entry).norm() < 0.35;
    std::optional<LatticePath> path;
    if (triesLeft()) {
      path = retry(lat);
    } else if (sweep_.retries.empty()) {
      int goals = 0;
      if (!lat)
        lat = sweepLattice(*o, sweep_.sector, robot, &goals, in.objects, sweep_.depth_m,
                           sweep_.max_occluded);
      const bool can_turn = !grid_.blockedAt(robot, Clearance::Turn);
      path = lat->pathFrom(robot, in.robot.yaw, can_turn);
      if (!path && at_entry) {
        sweep_.no_path_why = startText(*lat, robot, in.robot.yaw);
        // Stopped short of where the lattice starts: on to there, then the lattice path from it.
        path = sweepLattice(*o, sweep_.sector, *sweep_.entry, &goals, in.objects, sweep_.depth_m,
                            sweep_.max_occluded)
                   ->pathFrom(*sweep_.entry, in.robot.yaw,
                              !grid_.blockedAt(*sweep_.entry, Clearance::Turn));
        if (path) {
          path->start = robot;
          path->steps.insert(path->steps.begin(),
                             LatticeStep{*sweep_.entry, std::numeric_limits<double>::quiet_NaN()});
        } else {
          planRetries(lat->goals());
        }
      }
    }
    if (path) {
      allow(*path);
      sweep_.path = std::move(path);
      sweep_.segment = 0;  // (a path refused before may have left it further on)
      sweep_.emitted = false;
      sweep_.retries.clear();
      plan.events.push_back(
          {in.stamp, "sweep_lattice",
           format("object %.0f sector %.0f: ", sweep_.object, sweep_.sector) +
               format("a lattice path of %.0f steps, %.1f m",
                      static_cast<double>(sweep_.path->steps.size()), sweep_.path->length_m)});
    } else if (triesLeft()) {
      plan.status = PlanStatus::Wait;  // the next try next cycle
      return true;
    } else if (at_entry || !sweep_.retries.empty()) {
      end("no lattice path from where it was to start" + triedText());
      plan.status = PlanStatus::Wait;
      return true;
    }
  }
  // Off the lattice path (a recovery, the safety task's escape): a new one from where it stands.
  if (sweep_.path) {
    double off = (robot - sweep_.path->start).norm();
    Vec2 from = sweep_.path->start;
    for (const LatticeStep& st : sweep_.path->steps) {
      const Vec2 ab = st.p - from;
      const double t = ab.squaredNorm() > 1e-12
                           ? std::clamp((robot - from).dot(ab) / ab.squaredNorm(), 0.0, 1.0)
                           : 0.0;
      off = std::min(off, (from + t * ab - robot).norm());
      from = st.p;
    }
    if (off > 0.4 || (off > 0.12 && stopped_)) {
      int goals = 0;
      if (!lat)
        lat = sweepLattice(*o, sweep_.sector, robot, &goals, in.objects, sweep_.depth_m,
                           sweep_.max_occluded);
      sweep_.path = lat->pathFrom(robot, in.robot.yaw, !grid_.blockedAt(robot, Clearance::Turn));
      sweep_.segment = 0;
      sweep_.emitted = false;
      if (sweep_.path) allow(*sweep_.path);
      if (!sweep_.path) {
        // The tries from where it stands, once it stands (as after a refusal).
        sweep_.no_path_why =
            format(" (%.1f m off its lattice path)", off) + startText(*lat, robot, in.robot.yaw);
        sweep_.entry = robot;
        sweep_.best_m = 1e300;
        sweep_.best_at = in.stamp;
        planRetries(lat->goals());
        if (sweep_.retries.empty()) {
          end(format("%.1f m off its lattice path, with no new one from there", off) +
              startText(*lat, robot, in.robot.yaw));
        }
        plan.status = PlanStatus::Wait;
        return true;
      }
    }
  }
  PlanViewpoint vp;
  vp.kind = ViewpointKind::Semantic;
  vp.object_ids = {sweep_.object};
  vp.sectors = {sweep_.sector};
  if (sweep_.path) {
    const LatticePath& lp = *sweep_.path;
    vp.p = lp.steps.back().p;
    plan.viewpoints.push_back(vp);
    plan.order = {0};
    if ((robot - lp.steps.back().p).norm() <= cfg.tolerance_m + 0.05) {
      if (sweep_.arrived < 0) sweep_.arrived = in.stamp;
      plan.status = PlanStatus::Wait;  // stand there for the view
      return true;
    }
    emit(lp, sweep_.segment, sweep_.emitted);
    return true;
  }
  // By the roadmap to the lattice's start.
  Target t;
  t.vp = vp;
  t.vp.p = *sweep_.entry;
  t.vp.kind = ViewpointKind::Geometric;
  t.node = linkNode(*sweep_.entry, tree);
  std::vector<Vec2> path = t.node >= 0 ? pathToTarget(t, tree) : std::vector<Vec2>{};
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  if (path.size() >= 2 && length < sweep_.best_m - 0.3) {
    sweep_.best_m = length;
    sweep_.best_at = in.stamp;
  } else if (path.size() >= 2 && toSec(in.stamp - sweep_.best_at) > cfg.stall_s) {
    end(format("its way to where the lattice starts got no shorter in %.0f s", cfg.stall_s));
    plan.status = PlanStatus::Wait;
    return true;
  }
  if (path.size() < 2) {
    if ((robot - *sweep_.entry).norm() < 0.3) {
      plan.status = PlanStatus::Wait;
      return true;
    }
    // The map changed on the way, and with it the roadmap: another place where the lattice
    // starts, on the roadmap as it is now, once the robot stands (where it stands, the lattice
    // path from there is tried first, above), a few times at most.
    if (sweep_.entries < 3) {
      plan.status = PlanStatus::Wait;
      if (!stopped_) return true;
      ++sweep_.entries;
      int goals = 0;
      if (!lat)
        lat = sweepLattice(*o, sweep_.sector, robot, &goals, in.objects, sweep_.depth_m,
                           sweep_.max_occluded);
      const EntryChoice choice = chooseEntry(*lat);
      if (choice.entry) {
        sweep_.entry = choice.entry;
        sweep_.best_m = 1e300;
        sweep_.best_at = in.stamp;
        plan.events.push_back(
            {in.stamp, "sweep_entry",
             format("object %.0f sector %.0f: ", sweep_.object, sweep_.sector) +
                 format("the roadmap no longer reaches where the lattice started: on to (%.1f, "
                        "%.1f) instead",
                        sweep_.entry->x(), sweep_.entry->y())});
        return true;
      }
    }
    end("the roadmap no longer reaches where the lattice starts");
    plan.status = PlanStatus::Wait;
    return true;
  }
  plan.viewpoints.push_back(t.vp);
  plan.order = {0};
  plan.status = PlanStatus::Path;
  setPath(plan, prm_.shortcut(grid_, path));
  maybeExit(in, plan);
  if (!plan.exit) plan.goal_tolerance_m = config_.global.sidestep_tolerance_m;
  return true;
}

void Planner::chaseFirst(const Target& t, const std::vector<Vec2>& path, TimeNs stamp, Plan& plan) {
  if (!(config_.global.chase_timeout_s > 0.0)) return;
  // Viewpoints that have not been first for a while start afresh when they are again.
  for (auto it = chase_.begin(); it != chase_.end();) {
    it = stamp - it->second.last_seen > fromSec(2.0 * config_.global.chase_timeout_s)
             ? chase_.erase(it)
             : std::next(it);
  }
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  const std::int64_t key = keyOf(t.vp.p);
  auto [it, fresh] = chase_.try_emplace(key, Chase{length, stamp, stamp});
  Chase& c = it->second;
  c.last_seen = stamp;
  if (fresh) return;
  if (length < c.best_m - 0.5) {
    c.best_m = length;
    c.since = stamp;
    return;
  }
  if (stamp - c.since < fromSec(config_.global.chase_timeout_s)) return;
  chase_.erase(it);
  abandon(t, stamp, plan,
          format("its path got no shorter in %.0f s", config_.global.chase_timeout_s),
          /*stalled=*/true);
}

bool Planner::reverseAlongPath(const PlanInput& in, Plan& plan, bool cannot_turn) {
  const bool was = reversing_;
  reversing_ = false;
  if (!config_.global.reverse_along_path || !cannot_turn || plan.status != PlanStatus::Path ||
      plan.path.size() < 2)
    return false;
  // The direction the path leads off in: to its point 0.6 m on (or its end), not its first
  // segment, which may be a few centimetres long.
  const Vec2 robot(in.robot.x, in.robot.y);
  const Vec2 d = pointAlong(plan.path, 0.6) - robot;
  if (d.norm() < 1e-6) return false;
  const double off = std::abs(wrapAngle(std::atan2(d.y(), d.x()) - in.robot.yaw));
  if (off < kPi - config_.global.exit_turn_deg * kPi / 180.0) return false;
  plan.reverse = true;
  reversing_ = true;
  if (!was) {
    plan.events.push_back({in.stamp, "reverse",
                           format("no room to turn at (%.1f, %.1f): driving the path backwards",
                                  robot.x(), robot.y())});
  }
  return true;
}

void Planner::maybeExit(const PlanInput& in, Plan& plan) {
  // Where the robot cannot turn on the spot (it stands in a gap narrower than its turning
  // circle, e.g. at a narrow semantic viewpoint) and the path would have it turn first, it
  // drives straight out instead. A moving robot is driving a path already, which the SAESM
  // keeps.
  const Vec2 robot(in.robot.x, in.robot.y);
  const bool cannot_turn = grid_.blockedAt(robot, Clearance::Turn);
  if (reverseAlongPath(in, plan, cannot_turn)) {
    exiting_ = false;
    return;
  }
  bool needs = false;
  if (config_.global.exit_max_m > 0.0 && std::abs(in.speed_mps) < 0.3 && cannot_turn) {
    if (plan.status == PlanStatus::NoPath) {
      needs = true;
    } else if (plan.status == PlanStatus::Path && plan.path.size() >= 2) {
      const Vec2 d = plan.path[1].p - plan.path[0].p;
      const double turn = std::abs(wrapAngle(std::atan2(d.y(), d.x()) - in.robot.yaw));
      needs = turn > config_.global.exit_turn_deg * kPi / 180.0;
    }
  }
  // One exit from where the last one ended is not followed by another (the two could take the
  // robot back and forth): from there the robot turns as planned, the safety task watching.
  if (has_exit_end_ && (robot - exit_end_).norm() > 1.5) has_exit_end_ = false;
  if (needs && has_exit_end_ && (robot - exit_end_).norm() < 0.6) needs = false;
  if (!needs) {
    exiting_ = false;
    return;
  }
  // With no path anywhere, an exit is a guess at the way out: needed again from where the last
  // such exit started, the robot found a dead end that way and tries the other.
  const bool dead_end_again = plan.status == PlanStatus::NoPath && has_dead_end_exit_ &&
                              (robot - dead_end_start_).norm() < 0.6;
  const bool no_path = plan.status == PlanStatus::NoPath;
  Plan exit = plan;
  if (exitPlan(in, exit, dead_end_again ? &dead_end_dir_ : nullptr)) {
    plan = std::move(exit);
    exit_end_ = plan.path.back().p;
    has_exit_end_ = true;
    if (no_path && !dead_end_again) {
      has_dead_end_exit_ = true;
      dead_end_start_ = robot;
      dead_end_dir_ = (exit_end_ - robot).normalized();
    }
  }
}

}  // namespace vantage::planning
