// The safety task's controller in closed loop with a unicycle: stale sensors hold the robot, a
// wall across the path is never touched, and a robot boxed in where it cannot turn on the spot
// moves away from the obstacle instead of holding forever.
#include "firmware/mission/safety_task.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/mapping/occupancy_map.h"
#include "firmware/settings.h"

namespace vantage {
namespace {

constexpr TimeNs kTick = 10 * kNsPerMs;  // 100 Hz

// A map with free floor-height space around the origin and occupied cells where `wall` says.
MapSnapshot mapWith(const std::vector<Vec3f>& wall) {
  mapping::OccupancyConfig oc;
  oc.max_range_m = 8.0;
  mapping::OccupancyMap map(oc);
  std::vector<Vec3f> origins, points;
  // Free space: rays over the floor band in every direction (ending in the far ring, which
  // becomes occupied 4 m away — well outside the tests' motion).
  for (int a = 0; a < 720; ++a) {
    for (float z = 0.15f; z < 0.95f; z += 0.1f) {
      const float t = static_cast<float>(a) * 0.5f * static_cast<float>(M_PI) / 180.0f;
      origins.emplace_back(0.0f, 0.0f, z);
      points.emplace_back(4.0f * std::cos(t), 4.0f * std::sin(t), z);
    }
  }
  for (int k = 0; k < 5; ++k) map.insertScan(origins, points);
  origins.clear();
  points.clear();
  for (const Vec3f& w : wall) {
    // A short ray from 0.3 m nearer the origin (through space already free) ending in w.
    const Vec3f d(w.x(), w.y(), 0.0f);
    const Vec3f o = w - 0.3f * d / std::max(1e-3f, d.norm());
    origins.push_back(o);
    points.push_back(w);
  }
  for (int k = 0; k < 5; ++k) map.insertScan(origins, points);
  MapSnapshot s;
  s.occupancy = map.snapshot();
  s.version = map.version();
  return s;
}

Odometry odomAt(TimeNs t, double x, double y, double yaw) {
  Odometry o;
  o.stamp = t;
  o.T_W_B = Pose3::Identity();
  o.T_W_B.translation() = Vec3(x, y, 0.0);
  o.T_W_B.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  return o;
}

planning::Plan straightPlan(std::uint64_t seq, TimeNs t, Vec2 a, Vec2 b) {
  planning::Plan p;
  p.sequence = seq;
  p.stamp = t;
  p.start = a;
  p.status = planning::PlanStatus::Path;
  p.path = {{a, false}, {b, false}};
  p.path_length_m = (b - a).norm();
  return p;
}

VantageConfig spotConfig() {
  VantageConfig cfg;
  cfg.robot.name = "spot";
  cfg.robot.length_m = 1.1;
  cfg.robot.width_m = 0.5;
  cfg.robot.height_m = 0.95;
  cfg.robot.linear_speed_min_mps = 0.7;
  cfg.robot.linear_speed_max_mps = 0.9;
  cfg.robot.angular_speed_min_radps = 0.4;
  cfg.robot.angular_speed_max_radps = 0.6;
  return cfg;
}

TEST(SafetyController, HoldsWhileOdometryOrLidarIsStale) {
  const VantageConfig cfg = spotConfig();
  EventLog events;
  SafetyController sc(cfg, events);
  const MapSnapshot snap = mapWith({});
  const TimeNs t = 10 * kNsPerSec;
  const TimeNs fresh_scan = t - 50 * kNsPerMs;
  const Odometry stale_odom = odomAt(t - 2 * kNsPerSec, 0, 0, 0);
  SafetyStatus st = sc.step(t, &stale_odom, &snap, nullptr, &fresh_scan);
  EXPECT_TRUE(st.hold);
  EXPECT_NE(st.stop.find("odometry is 2000 ms old"), std::string::npos) << st.stop;
  const Odometry odom = odomAt(t, 0, 0, 0);
  const TimeNs old_scan = t - 3 * kNsPerSec;
  st = sc.step(t + kTick, &odom, &snap, nullptr, &old_scan);
  EXPECT_TRUE(st.hold);
  EXPECT_NE(st.stop.find("LiDAR is"), std::string::npos) << st.stop;
  st = sc.step(t + 2 * kTick, nullptr, &snap, nullptr, &fresh_scan);
  EXPECT_TRUE(st.hold);
  EXPECT_EQ(st.cmd.v_mps, 0.0);
  EXPECT_GE(events.count("safety", "stop: "), 2u);
}

// Drives the controller with a perfect unicycle (that also steps sideways when told) for
// `seconds`; returns the poses.
// `reversed`, if given, gets each step's SafetyStatus::reverse.
std::vector<Pose2> drive(SafetyController& sc, const MapSnapshot& snap, Pose2 pose,
                         const planning::Plan& plan, double seconds, TimeNs t0,
                         std::vector<bool>* reversed = nullptr) {
  std::vector<Pose2> poses;
  VelocityCommand cmd;
  for (TimeNs t = t0; t < t0 + static_cast<TimeNs>(seconds * kNsPerSec); t += kTick) {
    const Odometry o = odomAt(t, pose.x, pose.y, pose.yaw);
    const TimeNs scan = t - 20 * kNsPerMs;
    const SafetyStatus st = sc.step(t, &o, &snap, &plan, &scan);
    cmd = st.cmd;
    if (reversed) reversed->push_back(st.reverse);
    const double dt = toSec(kTick);
    pose.x += (cmd.v_mps * std::cos(pose.yaw) - cmd.vy_mps * std::sin(pose.yaw)) * dt;
    pose.y += (cmd.v_mps * std::sin(pose.yaw) + cmd.vy_mps * std::cos(pose.yaw)) * dt;
    pose.yaw += cmd.w_radps * dt;
    poses.push_back(pose);
  }
  return poses;
}

// The largest x the robot's centre reached.
double maxX(const std::vector<Pose2>& poses) {
  double m = -1e9;
  for (const Pose2& p : poses) m = std::max(m, p.x);
  return m;
}

TEST(SafetyController, NeverDrivesIntoAWallAcrossThePath) {
  const VantageConfig cfg = spotConfig();
  EventLog events;
  SafetyController sc(cfg, events);
  // A wall 2 m ahead, across the path, from the floor to above the body.
  std::vector<Vec3f> wall;
  for (float y = -1.0f; y <= 1.0f; y += 0.05f) {
    for (float z = 0.15f; z < 1.0f; z += 0.1f) wall.emplace_back(2.05f, y, z);
  }
  const MapSnapshot snap = mapWith(wall);
  const TimeNs t0 = 5 * kNsPerSec;
  const planning::Plan plan = straightPlan(1, t0, Vec2(0, 0), Vec2(3.5, 0));
  const double max_x = maxX(drive(sc, snap, Pose2{0, 0, 0}, plan, 10.0, t0));
  // The body's front (0.55 m ahead of the centre) stays short of the wall's cells (x ≥ 2.0).
  EXPECT_LT(max_x + 0.55, 2.0) << "front reached x = " << max_x + 0.55;
}

// A plan ending in a sideways step (Spot): the robot drives to the step's start, turns to the
// step's heading and steps to the end holding it, never facing along the step.
TEST(SafetyController, DrivesASidewaysStepHoldingItsHeading) {
  VantageConfig cfg = spotConfig();
  cfg.robot.lateral_speed_max_mps = 0.5;
  EventLog events;
  SafetyController sc(cfg, events);
  const MapSnapshot snap = mapWith({});
  const TimeNs t0 = 5 * kNsPerSec;
  planning::Plan plan = straightPlan(1, t0, Vec2(0, 0), Vec2(1.5, 0));
  plan.path.push_back({Vec2(1.5, 1.0), false, true, 0.0});
  plan.path_length_m += 1.0;
  plan.goal_tolerance_m = 0.15;
  const std::vector<Pose2> poses = drive(sc, snap, Pose2{0, 0, 0.3}, plan, 20.0, t0);
  ASSERT_FALSE(poses.empty());
  EXPECT_NEAR(poses.back().x, 1.5, 0.1);
  EXPECT_NEAR(poses.back().y, 1.0, 0.15 + 1e-9);
  EXPECT_NEAR(wrapAngle(poses.back().yaw), 0.0, 0.12);
  for (const Pose2& p : poses) {
    if (p.y > 0.3) {
      EXPECT_LT(std::abs(wrapAngle(p.yaw)), 0.15) << "at y " << p.y;
    }
  }
  EXPECT_EQ(sc.state(), planning::SaesmState::Exploring);  // the path's end was reached
}

TEST(SafetyController, NeverDrivesOverAFootTooLowForTheMap) {
  // A whiteboard's foot, 5–8 cm high: inside the map's floor cells, so only the low-obstacle
  // layer has it (columns x 2.0–2.1 m, y −0.3–0.3 m), for a robot that clears the floor by 3 cm.
  VantageConfig cfg = spotConfig();
  cfg.robot.ground_clearance_m = 0.03;
  EventLog events;
  SafetyController sc(cfg, events);
  MapSnapshot snap = mapWith({});
  std::vector<std::int64_t> cols;
  for (int y = -3; y < 3; ++y) cols.push_back(mapping::ColumnKey{20, y}.packed());
  std::sort(cols.begin(), cols.end());
  snap.low = std::make_shared<const mapping::LowObstacleSet>(0.1, 0.0, 1, cols);
  const TimeNs t0 = 5 * kNsPerSec;
  const planning::Plan plan = straightPlan(1, t0, Vec2(0, 0), Vec2(3.5, 0));
  const double max_x = maxX(drive(sc, snap, Pose2{0, 0, 0}, plan, 10.0, t0));
  EXPECT_LT(max_x + 0.55, 2.0) << "front reached x = " << max_x + 0.55;
  // The SAESM refuses the path over it (its corridor counts the low columns as occupied).
  EXPECT_NE(events.text().find("plan refused: occupied cell"), std::string::npos) << events.text();
  // Appearing while the robot drives towards it (first seen late), the corridor check or the
  // body sweep stops the robot short of it too.
  {
    EventLog late_events;
    SafetyController late(cfg, late_events);
    MapSnapshot unseen = snap;
    unseen.low.reset();
    auto p = drive(late, unseen, Pose2{0, 0, 0}, plan, 1.0, t0);
    const double late_x = maxX(drive(late, snap, p.back(), plan, 9.0, t0 + kNsPerSec));
    EXPECT_GT(p.back().x, 0.3);  // it was on its way
    EXPECT_LT(late_x + 0.55, 2.0) << "front reached x = " << late_x + 0.55 << "\n"
                                  << late_events.text();
  }
  // Without the layer the same map lets it drive on: the stop came from the foot.
  SafetyController blind(cfg, events);
  MapSnapshot no_low = snap;
  no_low.low.reset();
  const double blind_x = maxX(drive(blind, no_low, Pose2{0, 0, 0}, plan, 10.0, t0));
  EXPECT_GT(blind_x + 0.55, 2.1);
}

TEST(SafetyController, BoxedInWhereItCannotTurnItMovesAwayInsteadOfHoldingForever) {
  const VantageConfig cfg = spotConfig();
  EventLog events;
  SafetyController sc(cfg, events);
  // Posts just outside the rear corners' turning circle on both sides and one close to the
  // right rear: turning on the spot towards the goal behind-left sweeps the rear into it.
  const std::vector<Vec3f> posts = {
      {-0.45f, -0.42f, 0.25f}, {-0.45f, -0.42f, 0.35f}, {-0.45f, -0.42f, 0.45f}};
  const MapSnapshot snap = mapWith(posts);
  const TimeNs t0 = 5 * kNsPerSec;
  // The goal is to the left: the robot must turn by 90° first.
  const planning::Plan plan = straightPlan(1, t0, Vec2(0, 0), Vec2(0, 3.0));
  const auto poses = drive(sc, snap, Pose2{0, 0, 0}, plan, 12.0, t0);
  const Pose2 end = poses.back();
  // The turn on the spot was blocked and the robot escaped it…
  EXPECT_GE(events.count("safety", "obstacle at"), 1u) << events.text();
  // … then got going towards the goal rather than staying boxed in.
  EXPECT_GT(end.y, 0.5) << "end (" << end.x << ", " << end.y << ", " << end.yaw << ")";
  // And never touched the post: the body box stays clear of it all along.
  for (const Pose2& p : poses) {
    const double dx = -0.45 - p.x, dy = -0.42 - p.y;
    const double lx = dx * std::cos(p.yaw) + dy * std::sin(p.yaw);
    const double ly = -dx * std::sin(p.yaw) + dy * std::cos(p.yaw);
    EXPECT_FALSE(std::abs(lx) < 0.55 && std::abs(ly) < 0.25)
        << "body touched the post at (" << p.x << ", " << p.y << ", " << p.yaw << ")";
  }
}

// The warehouse mission's Husky and safety settings (back_along_path on), or with overrides.
VantageConfig warehouseHusky(const std::vector<std::string>& overrides = {}) {
  return loadVantageConfig(std::string(VANTAGE_SOURCE_DIR) + "/config/missions/warehouse.yaml",
                           overrides);
}

// The warehouse's wedge (seed 1 with sectors.narrow_min_radius off): a Husky at the end of a
// 1.2 m channel it drove into, a little askew, and a path that leads back out behind it. Turning
// on the spot needs 1.2 m plus the margins; driving back out straight needs only its width.
// The channel's walls: cells at y ±0.65 (free from −0.6 to 0.6), its end across at x 0.75.
MapSnapshot channel() {
  std::vector<Vec3f> walls;
  for (float x = -3.45f; x < 0.8f; x += 0.1f) {
    for (float z = 0.15f; z < 0.8f; z += 0.1f) {
      walls.emplace_back(x, 0.65f, z);
      walls.emplace_back(x, -0.65f, z);
    }
  }
  for (float y = -0.55f; y < 0.6f; y += 0.1f) {
    for (float z = 0.15f; z < 0.8f; z += 0.1f) walls.emplace_back(0.75f, y, z);
  }
  return mapWith(walls);
}

TEST(SafetyController, AtTheEndOfAChannelTooNarrowToTurnInItBacksOut) {
  const VantageConfig cfg = warehouseHusky();
  ASSERT_TRUE(cfg.safety.back_along_path);
  EventLog events;
  SafetyController sc(cfg, events);
  const MapSnapshot snap = channel();
  const TimeNs t0 = 5 * kNsPerSec;
  const planning::Plan plan = straightPlan(1, t0, Vec2(0, 0), Vec2(-3.0, 0));
  std::vector<bool> reversed;
  const auto poses = drive(sc, snap, Pose2{0, 0, 0.26}, plan, 30.0, t0, &reversed);
  const Pose2 end = poses.back();
  // The status says the path is driven backwards (the SAESM's own path is a forward one).
  EXPECT_GT(std::count(reversed.begin(), reversed.end(), true), 100);
  EXPECT_LT(end.x, -2.0) << "end (" << end.x << ", " << end.y << ", " << end.yaw << ")\n"
                         << events.text();
  EXPECT_EQ(events.count("safety", "no room to turn at (0.00, 0.00): driving the path backwards"),
            1u)
      << events.text();
  // The body's corners stay off the walls' cells (|y| < 0.6) and the end's (x < 0.7).
  for (const Pose2& p : poses) {
    for (const double sx : {-0.495, 0.495}) {
      for (const double sy : {-0.335, 0.335}) {
        const double cx = p.x + sx * std::cos(p.yaw) - sy * std::sin(p.yaw);
        const double cy = p.y + sx * std::sin(p.yaw) + sy * std::cos(p.yaw);
        ASSERT_TRUE(std::abs(cy) < 0.6 && cx < 0.7)
            << "a corner at (" << cx << ", " << cy << ") with the robot at (" << p.x << ", " << p.y
            << ", " << p.yaw << ")";
      }
    }
  }
}

// Without safety.back_along_path (the default) the safety task only escapes there, turning a little
// each way: the mission's stuck watch ends such a mission.
TEST(SafetyController, ByDefaultItDoesNotDriveThePathBackwards) {
  const VantageConfig cfg = warehouseHusky({"safety.back_along_path=false"});
  EventLog events;
  SafetyController sc(cfg, events);
  const MapSnapshot snap = channel();
  const TimeNs t0 = 5 * kNsPerSec;
  const planning::Plan plan = straightPlan(1, t0, Vec2(0, 0), Vec2(-3.0, 0));
  const Pose2 end = drive(sc, snap, Pose2{0, 0, 0.26}, plan, 10.0, t0).back();
  EXPECT_EQ(events.count("safety", "no room to turn"), 0u) << events.text();
  EXPECT_GE(events.count("safety", "obstacle at"), 1u) << events.text();
  EXPECT_GT(end.x, -0.5);
}

}  // namespace
}  // namespace vantage
