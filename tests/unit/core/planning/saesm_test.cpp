// Each transition of the SAESM (Algorithm 1) on a real occupancy map built from synthetic rays.
#include "core/planning/saesm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "core/planning/footprint.h"

namespace vantage::planning {
namespace {

using mapping::OccupancyConfig;
using mapping::OccupancyMap;

// Horizontal rays along +x through the box [x0, x1] × [y0, y1] × [z0, z1]. With `wall` they end
// at x1 (occupied there); without, they run past the 8 m range and only clear.
void rays(OccupancyMap& map, double x0, double x1, double y0, double y1, double z0, double z1,
          bool wall) {
  std::vector<Vec3f> o, p;
  for (double y = y0; y <= y1 + 1e-9; y += 0.05) {
    for (double z = z0; z <= z1 + 1e-9; z += 0.05) {
      o.emplace_back(static_cast<float>(x0), static_cast<float>(y), static_cast<float>(z));
      p.emplace_back(static_cast<float>(wall ? x1 : x0 + 20.0), static_cast<float>(y),
                     static_cast<float>(z));
    }
  }
  for (int i = 0; i < 3; ++i) map.insertScan(o, p);  // several times: confidently free/occupied
}

RobotProfile husky() {
  RobotProfile r;
  r.length_m = 1.0;
  r.width_m = 0.6;
  r.height_m = 0.7;
  return r;
}

Plan pathPlan(std::uint64_t seq, TimeNs stamp, std::vector<Vec2> pts) {
  Plan p;
  p.sequence = seq;
  p.stamp = stamp;
  p.status = PlanStatus::Path;
  for (const Vec2& v : pts) p.path.push_back(PathPoint{v, false});
  for (std::size_t i = 1; i < pts.size(); ++i) p.path_length_m += (pts[i] - pts[i - 1]).norm();
  return p;
}

Plan statusPlan(std::uint64_t seq, TimeNs stamp, PlanStatus s) {
  Plan p;
  p.sequence = seq;
  p.stamp = stamp;
  p.status = s;
  return p;
}

class SaesmTest : public ::testing::Test {
 protected:
  SaesmTest() : map_(OccupancyConfig{}) {
    // Free space x ∈ [-2, 6), |y| ≤ 2.5, up to 1 m (rays from x = -2 clear 8 m).
    rays(map_, -2.0, 0.0, -2.5, 2.5, 0.12, 1.0, false);
  }
  static TimeNs ms(int v) { return static_cast<TimeNs>(v) * kNsPerMs; }
  OccupancyMap map_;
  Saesm saesm_{SaesmConfig{}, husky()};
};

TEST_F(SaesmTest, StartsExploringAndHolds) {
  const SaesmOutput out = saesm_.update(0, Pose2{0, 0, 0}, map_);
  EXPECT_EQ(out.state, SaesmState::Exploring);
  EXPECT_TRUE(out.hold);
  EXPECT_TRUE(out.events.empty());
}

TEST_F(SaesmTest, ExploringToExecutingWhenAPathArrives) {
  saesm_.onPlan(pathPlan(1, 0, {Vec2(0, 0), Vec2(3, 0)}));
  const SaesmOutput out = saesm_.update(ms(10), Pose2{0, 0, 0}, map_);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].from, SaesmState::Exploring);
  EXPECT_EQ(out.events[0].to, SaesmState::Executing);
  EXPECT_NE(out.events[0].reason.find("path of 3.0 m"), std::string::npos) << out.events[0].reason;
  EXPECT_EQ(out.state, SaesmState::Executing);
  EXPECT_FALSE(out.hold);
  ASSERT_EQ(out.path.size(), 2u);
  EXPECT_NEAR(out.free_distance_m, 3.0, 1e-6);
}

// A legged base steps sideways into the strip below a wall (y 1.0–1.1, x 2–4): facing east it
// fits (its box reaches y 0.9 at the step's end), driven in facing north its front would reach
// the wall. The corridor of a sideways segment is the body box swept holding the heading.
TEST_F(SaesmTest, ASidewaysStepIsCheckedAsTheBodyBoxSweptHoldingItsHeading) {
  for (double x1 = 4.0; x1 >= 2.0 - 1e-9; x1 -= 0.1) {
    rays(map_, x1 - 1.0, x1, 1.0, 1.04, 0.12, 0.9, true);
  }
  ASSERT_EQ(map_.state(map_.keyOf(Vec3(3.05, 1.05, 0.5))), mapping::Occupancy::Occupied);
  Plan step = pathPlan(1, 0, {Vec2(2, 0), Vec2(3, 0), Vec2(3, 0.5)});
  step.path.back().sideways = true;
  step.path.back().yaw = 0.0;
  saesm_.onPlan(step);
  const SaesmOutput out = saesm_.update(ms(10), Pose2{2, 0, 0}, map_);
  ASSERT_EQ(out.state, SaesmState::Executing) << (out.events.empty() ? "" : out.events[0].reason);
  ASSERT_EQ(out.yaw.size(), out.path.size());
  EXPECT_TRUE(std::isnan(out.yaw[0]) && std::isnan(out.yaw[1]));
  EXPECT_EQ(out.yaw[2], 0.0);
  // The same path driven along (facing north, its front 0.6 m past the end): refused.
  Saesm along(SaesmConfig{}, husky());
  along.onPlan(pathPlan(1, 0, {Vec2(2, 0), Vec2(3, 0), Vec2(3, 0.5)}));
  EXPECT_EQ(along.update(ms(10), Pose2{2, 0, 0}, map_).state, SaesmState::Exploring);
  // A post the box passes over on the way (x 3.5–3.6, y 0.3–0.4) refuses the step.
  rays(map_, 3.0, 3.5, 0.3, 0.34, 0.12, 0.6, true);
  Saesm post(SaesmConfig{}, husky());
  post.onPlan(step);
  EXPECT_EQ(post.update(ms(10), Pose2{2, 0, 0}, map_).state, SaesmState::Exploring);
}

TEST_F(SaesmTest, RejectsAPathThroughAnOccupiedCell) {
  rays(map_, 0.0, 2.0, -0.2, 0.2, 0.12, 0.6, true);  // an obstacle at x = 2 on the line
  saesm_.onPlan(pathPlan(1, 0, {Vec2(0, 0), Vec2(3, 0)}));
  const SaesmOutput out = saesm_.update(ms(10), Pose2{0, 0, 0}, map_);
  EXPECT_EQ(out.state, SaesmState::Exploring);
  // The refusal is said once (no transition), so that a robot refusing plans shows in the log.
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].from, SaesmState::Exploring);
  EXPECT_EQ(out.events[0].to, SaesmState::Exploring);
  EXPECT_NE(out.events[0].reason.find("plan refused"), std::string::npos) << out.events[0].reason;
  // It names the cell: the obstacle's columns stand at x 2.0–2.1.
  EXPECT_NE(out.events[0].reason.find("occupied cell (2.05, "), std::string::npos)
      << out.events[0].reason;
  saesm_.onPlan(pathPlan(2, ms(20), {Vec2(0, 0), Vec2(3, 0)}));
  EXPECT_TRUE(saesm_.update(ms(30), Pose2{0, 0, 0}, map_).events.empty());
}

// A post 0.7 m beside a vertex where the path goes on straight or bends by under a degree:
// inside the turning circle (0.68 m), outside the band the body sweeps (0.4 m). With
// straight_turn_deg the robot drives through the vertex, so the plan is taken; without (the
// default, even where the path is exactly straight) the vertex needs the whole circle.
TEST_F(SaesmTest, AVertexThePathBarelyBendsAtNeedsNoTurningCircleWithStraightTurnDeg) {
  rays(map_, 0.0, 2.0, 0.7, 0.8, 0.12, 0.6, true);
  SaesmConfig c;
  c.straight_turn_deg = 20.0;
  for (const auto& path : {std::vector<Vec2>{Vec2(0, 0), Vec2(2.0, 0.0), Vec2(4.0, 0.0)},
                           std::vector<Vec2>{Vec2(0, 0), Vec2(2.0, 0.02), Vec2(4.0, 0.03)}}) {
    Saesm circle(SaesmConfig{}, husky());
    circle.onPlan(pathPlan(1, 0, path));
    EXPECT_EQ(circle.update(ms(10), Pose2{0, 0, 0}, map_).state, SaesmState::Exploring);
    Saesm through(c, husky());
    through.onPlan(pathPlan(1, 0, path));
    EXPECT_EQ(through.update(ms(10), Pose2{0, 0, 0}, map_).state, SaesmState::Executing);
  }
  // A real turn there still needs the circle.
  Saesm turning(c, husky());
  turning.onPlan(pathPlan(1, 0, {Vec2(0, 0), Vec2(2.0, 0.0), Vec2(2.0, -2.0)}));
  EXPECT_EQ(turning.update(ms(10), Pose2{0, 0, 0}, map_).state, SaesmState::Exploring);
}

TEST_F(SaesmTest, RejectsAPathOverALowObstacleAndStopsWhenOneAppearsAhead) {
  // A bar below the map's body band (the low-obstacle layer's column x 2.0–2.1, y 0–0.1).
  auto low = std::make_shared<const mapping::LowObstacleSet>(
      0.1, 0.0, 1, std::vector<std::int64_t>{mapping::ColumnKey{20, 0}.packed()});
  saesm_.setLowObstacles(low);
  saesm_.onPlan(pathPlan(1, 0, {Vec2(0, 0), Vec2(3, 0)}));
  SaesmOutput out = saesm_.update(ms(10), Pose2{0, 0, 0}, map_);
  EXPECT_EQ(out.state, SaesmState::Exploring);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_NE(out.events[0].reason.find("plan refused"), std::string::npos) << out.events[0].reason;
  // Without it the path is driven; when it shows up later the backward check stops the robot.
  saesm_.setLowObstacles(nullptr);
  saesm_.onPlan(pathPlan(2, ms(20), {Vec2(0, 0), Vec2(3, 0)}));
  ASSERT_EQ(saesm_.update(ms(30), Pose2{0, 0, 0}, map_).state, SaesmState::Executing);
  saesm_.setLowObstacles(low);
  out = saesm_.update(ms(40), Pose2{0.2, 0, 0}, map_);
  EXPECT_EQ(out.state, SaesmState::Exploring);
  EXPECT_TRUE(out.hold);
}

TEST_F(SaesmTest, APlanBlockedFarAheadIsDrivenUpToTheBlockage) {
  // Free space reaches x = 6 (the fixture's rays); an obstacle on the line at x = 5.
  rays(map_, 0.0, 5.0, -0.2, 0.2, 0.12, 0.6, true);
  saesm_.onPlan(pathPlan(1, 0, {Vec2(0, 0), Vec2(5.8, 0)}));
  const SaesmOutput out = saesm_.update(ms(10), Pose2{0, 0, 0}, map_);
  ASSERT_EQ(out.state, SaesmState::Executing);
  ASSERT_GE(out.path.size(), 2u);
  // Stops short of the obstacle by the body's front (0.5 + 0.1 m) and a margin.
  EXPECT_LT(out.path.back().x(), 5.0 - 0.6);
  EXPECT_GT(out.path.back().x(), 3.0);
}

TEST_F(SaesmTest, AcceptsAPlanLeadingAwayFromAnObstacleAlreadyInsideTheSafeMargin) {
  // A post beside the robot, inside body half-width 0.3 + margin 0.1 but outside the body.
  rays(map_, 0.0, 0.3, 0.35, 0.37, 0.3, 0.5, true);
  // Along the post (beside it, then away): accepted, the safety task guards contact.
  saesm_.onPlan(pathPlan(1, 0, {Vec2(0, 0), Vec2(0, -2.5)}));
  EXPECT_EQ(saesm_.update(ms(10), Pose2{0, 0, -M_PI / 2}, map_).state, SaesmState::Executing);
}

TEST_F(SaesmTest, RefusesAPlanHeadingIntoAnObstacleInsideTheSafeMargin) {
  // The same post, but the plan drives at it.
  rays(map_, 0.0, 0.3, 0.35, 0.37, 0.3, 0.5, true);
  saesm_.onPlan(pathPlan(1, 0, {Vec2(0, 0), Vec2(0, 2.5)}));
  EXPECT_EQ(saesm_.update(ms(10), Pose2{0, 0, M_PI / 2}, map_).state, SaesmState::Exploring);
}

TEST_F(SaesmTest, ExecutingToExploringWhenTheBackwardCheckFindsAnOccupiedCell) {
  saesm_.onPlan(pathPlan(1, 0, {Vec2(0, 0), Vec2(4, 0)}));
  ASSERT_EQ(saesm_.update(ms(10), Pose2{0, 0, 0}, map_).state, SaesmState::Executing);
  // Within the safe margin beside the path (half width 0.3 + 0.1), not on the centre line.
  rays(map_, 0.0, 3.0, 0.36, 0.38, 0.3, 0.5, true);
  const SaesmOutput out = saesm_.update(ms(20), Pose2{0.5, 0, 0}, map_);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].from, SaesmState::Executing);
  EXPECT_EQ(out.events[0].to, SaesmState::Exploring);
  EXPECT_NE(out.events[0].reason.find("unsafe"), std::string::npos) << out.events[0].reason;
  EXPECT_TRUE(out.hold);
  // The planner hears of it as a refusal of that plan (its viewpoint is abandoned after several).
  EXPECT_EQ(saesm_.lastRefusedSequence(), 1u);
}

TEST_F(SaesmTest, AnObstacleOutsideTheSafeMarginKeepsExecuting) {
  saesm_.onPlan(pathPlan(1, 0, {Vec2(0, 0), Vec2(4, 0)}));
  ASSERT_EQ(saesm_.update(ms(10), Pose2{0, 0, 0}, map_).state, SaesmState::Executing);
  rays(map_, 0.0, 3.0, 0.6, 0.7, 0.3, 0.5, true);  // 0.6 m beside the centre line
  const SaesmOutput out = saesm_.update(ms(20), Pose2{0.5, 0, 0}, map_);
  EXPECT_TRUE(out.events.empty());
  EXPECT_EQ(out.state, SaesmState::Executing);
}

TEST_F(SaesmTest, AdvancesOnlyThroughVerifiedFreeSpaceThenGivesUpAfterTheStallTimeout) {
  // The path runs from known free space (x < 6) into unknown space (x > 6).
  saesm_.onPlan(pathPlan(1, 0, {Vec2(3, 0), Vec2(9, 0)}));
  SaesmOutput out = saesm_.update(ms(10), Pose2{3, 0, 0}, map_);
  ASSERT_EQ(out.state, SaesmState::Executing);
  // Free up to x ≈ 6 minus the body's half length and margin.
  EXPECT_NEAR(out.free_distance_m, 3.0 - 0.6, 0.15);
  out = saesm_.update(ms(20), Pose2{5.5, 0, 0}, map_);
  EXPECT_EQ(out.state, SaesmState::Executing);
  EXPECT_LT(out.free_distance_m, 0.05);
  out = saesm_.update(ms(20) + 5 * kNsPerSec, Pose2{5.5, 0, 0}, map_);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].to, SaesmState::Exploring);
  EXPECT_NE(out.events[0].reason.find("did not clear"), std::string::npos) << out.events[0].reason;
}

TEST_F(SaesmTest, UnknownSpaceThatClearsLetsTheRobotGoOn) {
  saesm_.onPlan(pathPlan(1, 0, {Vec2(3, 0), Vec2(9, 0)}));
  ASSERT_EQ(saesm_.update(ms(10), Pose2{3, 0, 0}, map_).state, SaesmState::Executing);
  rays(map_, 3.0, 4.0, -2.0, 2.0, 0.12, 1.0, false);  // the sensor sees on to x = 11
  const SaesmOutput out = saesm_.update(ms(20), Pose2{5.0, 0, 0}, map_);
  EXPECT_EQ(out.state, SaesmState::Executing);
  EXPECT_NEAR(out.free_distance_m, 4.0, 0.05);
}

TEST_F(SaesmTest, ExecutingToExploringAtThePathEnd) {
  saesm_.onPlan(pathPlan(1, 0, {Vec2(0, 0), Vec2(2, 0)}));
  ASSERT_EQ(saesm_.update(ms(10), Pose2{0, 0, 0}, map_).state, SaesmState::Executing);
  const SaesmOutput out = saesm_.update(ms(20), Pose2{1.9, 0, 0}, map_);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].to, SaesmState::Exploring);
  EXPECT_EQ(out.events[0].reason, "path end reached");
}

// A sector viewpoint's path carries its own, tighter tolerance: the view was scored where the
// viewpoint stands, and 0.3 m short of it may be outside the sector's observation space.
TEST_F(SaesmTest, APlansOwnGoalToleranceDecidesWhenItsEndIsReached) {
  Plan tight = pathPlan(1, 0, {Vec2(0, 0), Vec2(2, 0)});
  tight.goal_tolerance_m = 0.15;
  saesm_.onPlan(tight);
  ASSERT_EQ(saesm_.update(ms(10), Pose2{0, 0, 0}, map_).state, SaesmState::Executing);
  // 0.22 m short: within the SAESM's 0.3 m, not within the plan's 0.15 m.
  SaesmOutput out = saesm_.update(ms(20), Pose2{1.78, 0, 0}, map_);
  EXPECT_TRUE(out.events.empty());
  EXPECT_EQ(out.state, SaesmState::Executing);
  EXPECT_FALSE(out.hold);
  out = saesm_.update(ms(30), Pose2{1.88, 0, 0}, map_);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].reason, "path end reached");
  // A plan without one ends at the SAESM's tolerance again.
  saesm_.onPlan(pathPlan(2, ms(40), {Vec2(1.88, 0), Vec2(4, 0)}));
  ASSERT_EQ(saesm_.update(ms(50), Pose2{1.88, 0, 0}, map_).state, SaesmState::Executing);
  out = saesm_.update(ms(60), Pose2{3.78, 0, 0}, map_);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].reason, "path end reached");
}

TEST_F(SaesmTest, ExploringToRecoveringOnNoPathRetracesTheTrailBackwards) {
  // Drive from x = 0 to x = 4 so that there is a last valid path.
  saesm_.onPlan(pathPlan(1, 0, {Vec2(0, 0), Vec2(4.5, 0)}));
  ASSERT_EQ(saesm_.update(ms(10), Pose2{0, 0, 0}, map_).state, SaesmState::Executing);
  for (int i = 1; i <= 40; ++i) saesm_.update(ms(10 + i * 10), Pose2{0.1 * i, 0, 0}, map_);
  saesm_.onPlan(statusPlan(2, ms(500), PlanStatus::NoPath));
  SaesmOutput out = saesm_.update(ms(510), Pose2{4.0, 0, 0}, map_);
  // Still executing: a failed replan does not stop a valid path.
  EXPECT_EQ(out.state, SaesmState::Executing);
  out = saesm_.update(ms(520), Pose2{4.45, 0, 0}, map_);
  ASSERT_EQ(out.state, SaesmState::Exploring);  // path end
  saesm_.onPlan(statusPlan(3, ms(530), PlanStatus::NoPath));
  out = saesm_.update(ms(540), Pose2{4.45, 0, 0}, map_);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].to, SaesmState::Recovering);
  EXPECT_NE(out.events[0].reason.find("pseudo-collision"), std::string::npos);
  EXPECT_EQ(out.state, SaesmState::Recovering);
  EXPECT_TRUE(out.reverse);
  ASSERT_GE(out.path.size(), 2u);
  EXPECT_NEAR(out.path.front().x(), 4.45, 1e-9);
  // T_back = 2 m backwards along the trail.
  EXPECT_NEAR(out.path.back().x(), 4.45 - 2.0, 0.15);
  EXPECT_EQ(saesm_.recoveries(), 1u);
}

// A legged base that stepped sideways retraces that part stepping back, holding the heading it
// had; what it drove along it retraces driving backwards.
TEST_F(SaesmTest, ARecoveryStepsBackWhereTheRobotSteppedSideways) {
  RobotProfile legged = husky();
  legged.lateral_speed_max_mps = 0.5;
  SaesmConfig c;
  c.trail_spacing_m = 0.05;  // every 0.1 m pose below is a trail point
  Saesm saesm(c, legged);
  // Drive east to x = 2 facing east, then step north to y = 1 still facing east.
  Plan step = pathPlan(1, 0, {Vec2(0, 0), Vec2(2, 0), Vec2(2, 1.2)});
  step.path.back().sideways = true;
  step.path.back().yaw = 0.0;
  saesm.onPlan(step);
  ASSERT_EQ(saesm.update(ms(10), Pose2{0, 0, 0}, map_).state, SaesmState::Executing);
  int k = 1;
  for (int i = 1; i <= 20; ++i) saesm.update(ms(10 + 10 * k++), Pose2{0.1 * i, 0, 0}, map_);
  for (int i = 1; i <= 10; ++i) saesm.update(ms(10 + 10 * k++), Pose2{2.0, 0.1 * i, 0}, map_);
  saesm.pathBlocked(ms(10 + 10 * k), "test", map_, Pose2{2.0, 1.0, 0});
  const SaesmOutput out = saesm.update(ms(20 + 10 * k), Pose2{2.0, 1.0, 0}, map_);
  ASSERT_EQ(out.state, SaesmState::Recovering);
  ASSERT_EQ(out.yaw.size(), out.path.size());
  // T_back = 2 m: 1 m stepped back south holding heading 0, then 1 m driven back west.
  EXPECT_NEAR(out.path.back().x(), 1.0, 0.11);
  EXPECT_NEAR(out.path.back().y(), 0.0, 1e-9);
  for (std::size_t i = 1; i < out.path.size(); ++i) {
    const bool in_step = out.path[i - 1].x() > 2.0 - 1e-9 && out.path[i].x() > 2.0 - 1e-9;
    if (in_step) {
      EXPECT_EQ(out.yaw[i], 0.0) << i;
    } else {
      EXPECT_TRUE(std::isnan(out.yaw[i])) << i;
    }
  }
  // A wheeled base's trail never has sideways parts (it cannot move across its heading).
  Saesm wheeled(SaesmConfig{}, husky());
  wheeled.onPlan(pathPlan(1, 0, {Vec2(0, 0), Vec2(2, 0)}));
  ASSERT_EQ(wheeled.update(ms(10), Pose2{0, 0, 0}, map_).state, SaesmState::Executing);
  for (int i = 1; i <= 15; ++i) wheeled.update(ms(10 + 10 * i), Pose2{0.1 * i, 0, 0}, map_);
  wheeled.pathBlocked(ms(200), "test", map_, Pose2{1.5, 0, 0});
  EXPECT_TRUE(wheeled.update(ms(210), Pose2{1.5, 0, 0}, map_).yaw.empty());
}

TEST_F(SaesmTest, RecoveringToExploringAfterRetracingTBack) {
  for (int i = 0; i <= 40; ++i) saesm_.update(ms(i * 10), Pose2{0.1 * i, 0, 0}, map_);
  saesm_.onPlan(statusPlan(1, ms(500), PlanStatus::NoPath));
  ASSERT_EQ(saesm_.update(ms(510), Pose2{4.0, 0, 0}, map_).state, SaesmState::Recovering);
  SaesmOutput out = saesm_.update(ms(600), Pose2{3.0, 0, 0}, map_);
  EXPECT_EQ(out.state, SaesmState::Recovering);
  out = saesm_.update(ms(700), Pose2{2.0, 0, 0}, map_);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].from, SaesmState::Recovering);
  EXPECT_EQ(out.events[0].to, SaesmState::Exploring);
  EXPECT_NE(out.events[0].reason.find("T_back"), std::string::npos) << out.events[0].reason;
}

TEST_F(SaesmTest, ARepeatedPseudoCollisionRetracesFartherBack) {
  for (int i = 0; i <= 50; ++i) saesm_.update(ms(i * 10), Pose2{0.1 * i, 0, 0}, map_);
  saesm_.onPlan(statusPlan(1, ms(600), PlanStatus::NoPath));
  SaesmOutput out = saesm_.update(ms(610), Pose2{5.0, 0, 0}, map_);
  ASSERT_EQ(out.state, SaesmState::Recovering);
  out = saesm_.update(ms(700), Pose2{3.0, 0, 0}, map_);
  ASSERT_EQ(out.state, SaesmState::Exploring);
  saesm_.onPlan(statusPlan(2, ms(800), PlanStatus::NoPath));
  out = saesm_.update(ms(810), Pose2{3.0, 0, 0}, map_);
  ASSERT_EQ(out.state, SaesmState::Recovering);
  EXPECT_NEAR(out.path.back().x(), 1.0, 0.15);  // the next 2 m of the trail
  EXPECT_EQ(saesm_.recoveries(), 2u);
}

TEST_F(SaesmTest, RecoveringToExecutingWhenANewPathArrives) {
  for (int i = 0; i <= 40; ++i) saesm_.update(ms(i * 10), Pose2{0.1 * i, 0, 0}, map_);
  saesm_.onPlan(statusPlan(1, ms(500), PlanStatus::NoPath));
  ASSERT_EQ(saesm_.update(ms(510), Pose2{4.0, 0, 0}, map_).state, SaesmState::Recovering);
  // Backed off only 0.2 m: a new path does not end the recovery yet (min_recovery_m = 0.6).
  saesm_.onPlan(pathPlan(2, ms(520), {Vec2(3.8, 0), Vec2(3.8, 2.0)}));
  EXPECT_EQ(saesm_.update(ms(530), Pose2{3.8, 0, 0}, map_).state, SaesmState::Recovering);
  saesm_.onPlan(pathPlan(3, ms(540), {Vec2(3.3, 0), Vec2(3.3, 2.0)}));
  const SaesmOutput out = saesm_.update(ms(550), Pose2{3.3, 0, 0}, map_);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].from, SaesmState::Recovering);
  EXPECT_EQ(out.events[0].to, SaesmState::Executing);
  EXPECT_FALSE(out.reverse);
}

TEST_F(SaesmTest, NoPathWithNothingToRetraceReturnsToExploring) {
  saesm_.onPlan(statusPlan(1, 0, PlanStatus::NoPath));
  const SaesmOutput out = saesm_.update(ms(10), Pose2{0, 0, 0}, map_);
  ASSERT_EQ(out.events.size(), 2u);
  EXPECT_EQ(out.events[0].to, SaesmState::Recovering);
  EXPECT_EQ(out.events[1].to, SaesmState::Exploring);
  EXPECT_NE(out.events[1].reason.find("nothing to retrace"), std::string::npos)
      << out.events[1].reason;
}

TEST_F(SaesmTest, AnExitIsDrivenBackwardsFromExploringButNeverReplacesAPathBeingDriven) {
  Plan exit = pathPlan(1, 0, {Vec2(2, 0), Vec2(1, 0)});
  exit.exit = true;
  exit.reverse = true;
  saesm_.onPlan(exit);
  SaesmOutput out = saesm_.update(ms(10), Pose2{2, 0, 0}, map_);
  ASSERT_EQ(out.state, SaesmState::Executing);
  EXPECT_TRUE(out.reverse);
  ASSERT_EQ(out.path.size(), 2u);
  EXPECT_NEAR(out.path.back().x(), 1.0, 1e-9);
  // Driving a forward path now: a later exit is not taken (the robot is moving through a gap).
  saesm_.onPlan(pathPlan(2, ms(20), {Vec2(1, 0), Vec2(4, 0)}));
  out = saesm_.update(ms(30), Pose2{1, 0, 0}, map_);
  ASSERT_EQ(out.state, SaesmState::Executing);
  EXPECT_FALSE(out.reverse);
  Plan later = pathPlan(3, ms(40), {Vec2(1.2, 0), Vec2(0.4, 0)});
  later.exit = true;
  later.reverse = true;
  saesm_.onPlan(later);
  out = saesm_.update(ms(50), Pose2{1.2, 0, 0}, map_);
  EXPECT_EQ(out.state, SaesmState::Executing);
  EXPECT_FALSE(out.reverse);
  ASSERT_FALSE(out.path.empty());
  EXPECT_NEAR(out.path.back().x(), 4.0, 1e-9);
}

TEST_F(SaesmTest, IgnoresAStalePlanMadeFarFromTheRobot) {
  saesm_.onPlan(pathPlan(1, 0, {Vec2(0, 0), Vec2(3, 0)}));
  const SaesmOutput out = saesm_.update(ms(10), Pose2{0, 2.0, 0}, map_);
  EXPECT_EQ(out.state, SaesmState::Exploring);
}

TEST_F(SaesmTest, ReportsCompletionOnce) {
  saesm_.onPlan(statusPlan(1, 0, PlanStatus::Complete));
  SaesmOutput out = saesm_.update(ms(10), Pose2{0, 0, 0}, map_);
  EXPECT_TRUE(out.exploration_complete);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_NE(out.events[0].reason.find("complete"), std::string::npos);
  saesm_.onPlan(statusPlan(2, 0, PlanStatus::Complete));
  out = saesm_.update(ms(20), Pose2{0, 0, 0}, map_);
  EXPECT_TRUE(out.events.empty());
  EXPECT_TRUE(out.exploration_complete);
}

// The planner is sampling viewpoints again (abandoned sectors tried once more): the robot
// stands by, neither recovering nor complete.
TEST_F(SaesmTest, AWaitPlanHoldsTheRobotWithoutRecoveringOrCompleting) {
  saesm_.onPlan(statusPlan(1, 0, PlanStatus::Complete));
  SaesmOutput out = saesm_.update(ms(10), Pose2{0, 0, 0}, map_);
  ASSERT_TRUE(out.exploration_complete);
  saesm_.onPlan(statusPlan(2, ms(500), PlanStatus::Wait));
  out = saesm_.update(ms(510), Pose2{0, 0, 0}, map_);
  EXPECT_EQ(out.state, SaesmState::Exploring);
  EXPECT_FALSE(out.exploration_complete);
  EXPECT_TRUE(out.hold);
  EXPECT_TRUE(out.events.empty());
  saesm_.onPlan(pathPlan(3, ms(1000), {Vec2(0, 0), Vec2(3, 0)}));
  out = saesm_.update(ms(1010), Pose2{0, 0, 0}, map_);
  EXPECT_EQ(out.state, SaesmState::Executing);
}

// The planner finds nothing left to explore while a path is being driven: the robot stops
// there rather than drive to a viewpoint that no longer exists.
TEST_F(SaesmTest, ACompletePlanWhileExecutingStopsTheRobot) {
  saesm_.onPlan(pathPlan(1, 0, {Vec2(0, 0), Vec2(3, 0)}));
  SaesmOutput out = saesm_.update(ms(10), Pose2{0, 0, 0}, map_);
  ASSERT_EQ(out.state, SaesmState::Executing);
  saesm_.onPlan(statusPlan(2, ms(500), PlanStatus::Complete));
  out = saesm_.update(ms(510), Pose2{1, 0, 0}, map_);
  EXPECT_EQ(out.state, SaesmState::Exploring);
  EXPECT_TRUE(out.exploration_complete);
  EXPECT_TRUE(out.hold);
  EXPECT_TRUE(out.path.empty());
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_NE(out.events[0].reason.find("complete"), std::string::npos);
}

TEST(Footprint, BodyBoxHitsAnOccupiedCellOnlyWithinTheMargin) {
  OccupancyMap map{OccupancyConfig{}};
  rays(map, -2.0, 0.85, -0.1, 0.1, 0.3, 0.4, true);  // occupied cells at x ∈ [0.8, 0.9)
  const BodyBox body = BodyBox::of(husky(), 0.1);
  EXPECT_FALSE(bodyHitsOccupied(map, Pose2{0.0, 0, 0}, body, 0.1).has_value());  // 0.6 < 0.8
  EXPECT_TRUE(bodyHitsOccupied(map, Pose2{0.25, 0, 0}, body, 0.1).has_value());  // 0.85 > 0.8
  // Turned by 90°, the same place is clear again: the box is 0.6 m wide.
  EXPECT_FALSE(bodyHitsOccupied(map, Pose2{0.25, 0, kPi / 2}, body, 0.1).has_value());
}

}  // namespace
}  // namespace vantage::planning
