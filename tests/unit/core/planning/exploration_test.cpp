// Closed loop on a small synthetic office: LiDAR scans into the real occupancy map, the planner
// every cycle, the SAESM every tick, a kinematic robot following the SAESM's path. The
// exploration must finish by itself, see every sector of every object, cover the room, and
// never put the body into an obstacle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <vector>

#include "core/mapping/occupancy_map.h"
#include "core/planning/planner.h"
#include "core/planning/saesm.h"

namespace vantage::planning {
namespace {

struct World {
  Aabb3 room = Aabb3::fromMinMax(Vec3(0, 0, 0), Vec3(14, 10, 3));
  std::vector<Aabb3> boxes;  // obstacles (walls included)
  std::vector<Aabb3> objects;

  World() {
    // An interior wall with a 1.6 m door splits the room at x = 7.
    boxes.push_back(Aabb3::fromMinMax(Vec3(6.9, 0, 0), Vec3(7.1, 4.2, 3)));
    boxes.push_back(Aabb3::fromMinMax(Vec3(6.9, 5.8, 0), Vec3(7.1, 10, 3)));
    boxes.push_back(Aabb3::fromMinMax(Vec3(2.0, 7.5, 0), Vec3(4.5, 8.5, 0.8)));    // desk
    boxes.push_back(Aabb3::fromMinMax(Vec3(10.0, 1.0, 0), Vec3(12.5, 1.6, 1.8)));  // cabinet
    objects.push_back(Aabb3::fromMinMax(Vec3(3.0, 3.0, 0), Vec3(3.6, 3.6, 1.0)));  // "chairs"
    objects.push_back(Aabb3::fromMinMax(Vec3(10.2, 6.0, 0), Vec3(10.8, 6.6, 1.0)));
    for (const Aabb3& o : objects) boxes.push_back(o);
  }

  static double slab(const Aabb3& b, const Vec3& p, const Vec3& d, double tmax) {
    double t0 = 0.0, t1 = tmax;
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-12) {
        if (p[a] < b.min[a] || p[a] > b.max[a]) return tmax;
        continue;
      }
      double ta = (b.min[a] - p[a]) / d[a], tb = (b.max[a] - p[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) return tmax;
    }
    return t0;
  }
  double cast(const Vec3& p, const Vec3& d) const {
    double t = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (d[a] > 0) t = std::min(t, (room.max[a] - p[a]) / d[a]);
      if (d[a] < 0) t = std::min(t, (room.min[a] - p[a]) / d[a]);
    }
    for (const Aabb3& b : boxes) t = std::min(t, slab(b, p, d, t));
    return t;
  }
  void scan(const Vec2& at, std::vector<Vec3f>& o, std::vector<Vec3f>& p) const {
    o.clear();
    p.clear();
    const Vec3 s(at.x(), at.y(), 0.7);
    for (int c = 0; c < 360; ++c) {
      const double az = 2.0 * kPi * c / 360;
      for (int b = 0; b < 32; ++b) {
        const double el = (-22.5 + 45.0 * b / 31) * kPi / 180.0;
        const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        o.push_back(s.cast<float>());
        p.push_back((s + cast(s, d) * d).cast<float>());
      }
    }
  }
  // Ground-truth collision of the robot's body (yawed box, inflated by nothing).
  bool collides(const Pose2& pose, double length, double width) const {
    const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
    for (double u = -0.5 * length; u <= 0.5 * length + 1e-9; u += 0.05) {
      for (double v = -0.5 * width; v <= 0.5 * width + 1e-9; v += 0.05) {
        const Vec3 q(pose.x + c * u - s * v, pose.y + s * u + c * v, 0.4);
        if (!room.contains(q)) return true;
        for (const Aabb3& b : boxes) {
          if (b.contains(q)) return true;
        }
      }
    }
    return false;
  }
  // The first surface seen towards the object's centre belongs to the object.
  bool visible(const Vec3& from, const Aabb3& object) const {
    const Vec3 d = object.center() - from;
    const double t = cast(from, d.normalized());
    return object.inflated(0.05).contains(from + t * d.normalized());
  }
};

mapping::ObjectSummary summaryOf(int id, const Aabb3& b) {
  mapping::ObjectSummary o;
  o.id = id;
  o.label = "chair";
  o.W_box = b;
  for (double x = b.min.x() + 0.05; x < b.max.x(); x += 0.1) {
    for (double y = b.min.y() + 0.05; y < b.max.y(); y += 0.1) {
      for (double z = b.min.z() + 0.05; z < b.max.z(); z += 0.1) o.W_voxels.emplace_back(x, y, z);
    }
  }
  o.sectors.assign(8, {});
  o.observations = 5;
  o.confirmed = true;
  return o;
}

struct Mission {
  bool complete = false;
  double sim_s = 0.0;
  double driven_m = 0.0;
  int collisions = 0;
  int recoveries = 0;
  int sectors_missed = 0;
  double coverage = 0.0;
};

Mission runMission(const std::string& planner_name, bool aggressive) {
  const World world;
  RobotProfile robot;
  robot.length_m = 0.99;
  robot.width_m = 0.67;
  robot.height_m = 0.7;
  robot.linear_speed_max_mps = 1.0;
  robot.angular_speed_max_radps = 1.0;
  robot.lidar.z_m = 0.7;
  robot.camera.z_m = 0.9;

  PlannerConfig pc;
  pc.grid.bounds = BoundsConfig{-0.5, -0.5, -0.2, 14.5, 10.5, 3.2};
  pc.regions.grid_size_m = 5.0;
  pc.regions.lph_half_m = 8.0;
  pc.sensor.range_m = 8.0;
  pc.semantic.sectors.radius_m = 2.5;
  pc.planner = planner_name;
  pc.aggressive = aggressive;
  Planner planner(pc, robot);
  Saesm saesm(SaesmConfig{}, robot);
  mapping::OccupancyMap map;

  std::vector<mapping::ObjectSummary> objects;
  for (std::size_t i = 0; i < world.objects.size(); ++i) {
    objects.push_back(summaryOf(static_cast<int>(i), world.objects[i]));
  }
  Pose2 pose{1.5, 1.5, 0.0};
  const double dt = 0.1;  // s per tick
  const double speed = 1.0;
  std::vector<Vec3f> o, p;
  bool complete = false;
  int collisions = 0, recoveries = 0;
  double driven = 0.0;
  double moved_mps = 0.0;  // speed over the last tick (the planner's odometry speed)
  TimeNs t = 0;
  for (int tick = 0; tick < 6000 && !complete; ++tick, t += fromSec(dt)) {
    if (tick % 5 == 0) {  // 2 Hz: scan, then plan on the new snapshot
      world.scan(Vec2(pose.x, pose.y), o, p);
      map.insertScan(o, p);
      // Sector observations: a valid detection from inside the sector with a clear view.
      for (std::size_t i = 0; i < objects.size(); ++i) {
        const int m =
            observationSector(objects[i].W_box, Vec2(pose.x, pose.y), SectorConfig{8, 2.5, 0.5});
        const Vec3 cam(pose.x, pose.y, 0.9);
        if (m >= 0 && world.visible(cam, objects[i].W_box)) {
          objects[i].sectors[static_cast<std::size_t>(m)].observed = true;
          objects[i].sectors[static_cast<std::size_t>(m)].best_score = 1000.0;
        }
      }
      auto snap = map.snapshot();
      PlanInput in;
      in.map = snap.get();
      in.objects = objects;
      in.robot = pose;
      in.speed_mps = moved_mps;
      in.stamp = t;
      const Plan plan = planner.plan(in);
      if (std::getenv("EXPLORE_DEBUG")) {
        std::printf(
            "t=%.1f status=%s path=%zu len=%.2f unk=%.2f vps=%zu nodes=%d frontier=%zu active=%d "
            "pose=(%.2f,%.2f)\n",
            toSec(t), toString(plan.status), plan.path.size(), plan.path_length_m,
            plan.unknown_length_m, plan.viewpoints.size(), plan.stats.prm_nodes,
            plan.stats.frontier_cells, plan.stats.active_regions, pose.x, pose.y);
        for (const auto& e : plan.events)
          std::printf("   plan event %s: %s\n", e.what.c_str(), e.reason.c_str());
      }
      saesm.onPlan(plan);
    }
    const SaesmOutput out = saesm.update(t, pose, map);
    if (std::getenv("EXPLORE_DEBUG")) {
      for (const auto& e : out.events)
        std::printf("   saesm %s -> %s: %s\n", toString(e.from), toString(e.to), e.reason.c_str());
    }
    recoveries += static_cast<int>(
        std::count_if(out.events.begin(), out.events.end(),
                      [](const SaesmEvent& e) { return e.to == SaesmState::Recovering; }));
    complete = out.exploration_complete;
    moved_mps = 0.0;
    if (out.hold || out.path.size() < 2) continue;
    // Kinematic follower: advance along the path, never past the verified free distance.
    double s = out.progress_m + std::min(speed * dt, out.free_distance_m);
    Vec2 at = out.path.back();
    double heading = pose.yaw;
    double acc = 0.0;
    for (std::size_t k = 1; k < out.path.size(); ++k) {
      const Vec2 a = out.path[k - 1], b = out.path[k];
      const double len = (b - a).norm();
      if (acc + len >= s) {
        at = a + (b - a) * ((s - acc) / std::max(len, 1e-9));
        heading = std::atan2(b.y() - a.y(), b.x() - a.x());
        break;
      }
      acc += len;
    }
    if (out.reverse) heading = wrapAngle(heading + kPi);
    driven += (at - Vec2(pose.x, pose.y)).norm();
    moved_mps = (out.reverse ? -1.0 : 1.0) * (at - Vec2(pose.x, pose.y)).norm() / dt;
    pose = Pose2{at.x(), at.y(), heading};
    if (world.collides(pose, robot.length_m, robot.width_m)) ++collisions;
  }
  Mission r;
  r.complete = complete;
  r.sim_s = toSec(t);
  r.driven_m = driven;
  r.collisions = collisions;
  r.recoveries = recoveries;
  for (const auto& obj : objects) {
    for (const auto& sec : obj.sectors) r.sectors_missed += !sec.observed;
  }
  // Map coverage in the body band: known share of the room's columns at 0.45 m.
  int known = 0, total = 0;
  for (double x = 0.05; x < 14; x += 0.1) {
    for (double y = 0.05; y < 10; y += 0.1) {
      const Vec3 q(x, y, 0.45);
      bool inside_obstacle = false;
      for (const Aabb3& b : world.boxes) inside_obstacle = inside_obstacle || b.contains(q);
      if (inside_obstacle) continue;
      ++total;
      known += map.stateAt(q) != mapping::Occupancy::Unknown;
    }
  }
  r.coverage = static_cast<double>(known) / total;
  std::printf("exploration (%s%s): %.1f s simulated, %.1f m driven, %d recoveries, %.3f coverage\n",
              planner_name.c_str(), aggressive ? "" : ", no AGC", r.sim_s, r.driven_m, r.recoveries,
              r.coverage);
  return r;
}

void expectFinished(const Mission& m) {
  EXPECT_TRUE(m.complete) << "after " << m.sim_s << " s, driven " << m.driven_m << " m";
  EXPECT_EQ(m.collisions, 0);
  EXPECT_EQ(m.sectors_missed, 0);
  EXPECT_GE(m.coverage, 0.95);
}

// The proposed planner's mission, run once for the tests below (it is deterministic).
const Mission& ours() {
  static const Mission m = runMission("ours", true);
  return m;
}

TEST(Exploration, FinishesASmallOfficeWithEverySectorSeenAndNoCollision) { expectFinished(ours()); }

TEST(Exploration, TheNoAgcAblationFinishesToo) { expectFinished(runMission("ours", false)); }

TEST(Exploration, DrivesLessAndFinishesSoonerThanNextBestView) {
  const Mission nbv = runMission("nbv", true);
  expectFinished(nbv);
  EXPECT_LT(ours().driven_m, nbv.driven_m);
  EXPECT_LT(ours().sim_s, nbv.sim_s);
}

}  // namespace
}  // namespace vantage::planning
