#include "tools/sim/robot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "firmware/config/config.h"
#include "tests/unit/sim/sim_test_util.h"
#include "tools/sim/robots.h"

namespace vantage::sim {
namespace {

RobotProfile husky() { return huskyProfile(); }

// The built-in profiles (the simulator without the repository's config/) are the YAML ones.
TEST(SimRobot, BuiltInProfilesEqualTheRepositorysRobotFiles) {
  for (const char* name : {"husky", "spot"}) {
    RobotProfile file = cfg::loadFile<RobotProfile>(std::string(VANTAGE_SOURCE_DIR) +
                                                    "/config/robots/" + name + ".yaml");
    RobotProfile built = std::string(name) == "husky" ? huskyProfile() : spotProfile();
    EXPECT_EQ(cfg::dump(built), cfg::dump(file)) << name;
  }
}

TEST(SimRobot, DrivingIntoAWallAt1mpsProducesACollisionEvent) {
  const World world = test::finalized(test::boxRoom(8, 6, 3));
  // 2 m from the east wall's inner face (x = 7.925), facing it.
  RobotSim robot(world, husky(), Pose2{7.925 - 2.0, 3.0, 0.0}, 200, {}, 1);
  for (int k = 1; k <= 400; ++k) robot.step(k * 10 * kNsPerMs, VelocityCommand{0, 1.0, 0.0});
  const auto events = robot.takeCollisions();
  ASSERT_EQ(events.size(), 1u);  // one contact, however long the base pushes on
  EXPECT_EQ(events[0].label, "wall");
  EXPECT_GT(events[0].blocked_steps, 10);
  // The front (0.495 m ahead of the centre) is 1.505 m from the wall; the 1 m/s² ramp takes
  // 1 s (0.5 m), then 1.005 m at 1 m/s: contact at 2.005 s.
  EXPECT_NEAR(toSec(events[0].stamp), 2.005, 0.01);
  EXPECT_NEAR(events[0].W_point.x(), 7.925, 0.02);
  // The base stopped at the wall, not inside it.
  EXPECT_LT(robot.pose().x + 0.495, 7.925);
  EXPECT_GT(robot.pose().x + 0.495, 7.925 - 0.02);
  EXPECT_EQ(robot.v(), 0.0);
  EXPECT_TRUE(robot.takeCollisions().empty());
}

// A legged base steps sideways within its lateral limits; a wheeled one ignores the command.
TEST(SimRobot, ALeggedBaseStepsSidewaysAndAWheeledOneDoesNot) {
  const World world = test::finalized(test::boxRoom(12, 12, 3));
  RobotSim spot(world, spotProfile(), Pose2{6, 6, 0.5 * kPi}, 200, {}, 1);
  // Facing +y, stepping to the body's left is -x: 1 s ramp at 0.5 m/s², then 1 s at 0.5 m/s.
  spot.step(2 * kNsPerSec, VelocityCommand{0, 0.0, 0.0, 2.0});
  EXPECT_NEAR(spot.vy(), 0.5, 1e-9);
  EXPECT_NEAR(spot.pose().x, 6.0 - 0.75, 0.01);
  EXPECT_NEAR(spot.pose().y, 6.0, 1e-6);
  EXPECT_NEAR(spot.pose().yaw, 0.5 * kPi, 1e-9);
  EXPECT_NEAR(spot.odometry().B_v.y(), 0.5, 1e-9);
  EXPECT_NEAR(spot.distanceTravelled(), 0.75, 0.01);
  RobotSim husky_sim(world, husky(), Pose2{6, 6, 0.0}, 200, {}, 1);
  husky_sim.step(2 * kNsPerSec, VelocityCommand{0, 0.0, 0.0, 2.0});
  EXPECT_EQ(husky_sim.vy(), 0.0);
  EXPECT_NEAR(husky_sim.pose().y, 6.0, 1e-9);
}

// Stepping sideways into a wall is a collision like driving into it.
TEST(SimRobot, SteppingSidewaysIntoAWallProducesACollisionEvent) {
  const World world = test::finalized(test::boxRoom(8, 6, 3));
  // Facing +x, its left side (0.25 m from the centre) 1 m from the north wall's inner face
  // (y = 5.925).
  RobotSim spot(world, spotProfile(), Pose2{4.0, 5.925 - 1.25, 0.0}, 200, {}, 1);
  for (int k = 1; k <= 600; ++k) spot.step(k * 10 * kNsPerMs, VelocityCommand{0, 0.0, 0.0, 0.5});
  const auto events = spot.takeCollisions();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].label, "wall");
  EXPECT_LE(spot.pose().y + 0.25, 5.925 + 1e-3);  // at the wall, not into it
  EXPECT_GT(spot.pose().y + 0.25, 5.925 - 0.02);
  EXPECT_EQ(spot.vy(), 0.0);
}

TEST(SimRobot, AccelerationLimitsTheSpeedUp) {
  const World world = test::finalized(test::boxRoom(30, 6, 3));
  RobotSim robot(world, husky(), Pose2{2, 3, 0}, 200, {}, 1);
  robot.step(500 * kNsPerMs, VelocityCommand{0, 2.0, 0.0});
  EXPECT_NEAR(robot.v(), 0.5, 1e-9);  // 1 m/s² for 0.5 s
  EXPECT_NEAR(robot.pose().x, 2.0 + 0.5 * 1.0 * 0.25, 0.01);
  robot.step(3 * kNsPerSec, VelocityCommand{0, 5.0, 0.0});
  EXPECT_NEAR(robot.v(), husky().linear_speed_max_mps, 1e-9);  // clamped to the profile
}

TEST(SimRobot, UnicycleDrivesAFullCircleBackToItsStart) {
  const World world = test::finalized(test::boxRoom(12, 12, 3));
  RobotProfile p = husky();
  p.linear_accel_mps2 = 10;
  p.angular_accel_radps2 = 20;
  RobotSim robot(world, p, Pose2{6, 4, 0}, 1000, {}, 1);
  const double v = 0.5, w = 0.5;  // radius 1 m
  const TimeNs period = fromSec(2 * kPi / w);
  robot.step(period, VelocityCommand{0, v, w});
  EXPECT_NEAR(robot.pose().x, 6.0, 0.02);
  EXPECT_NEAR(robot.pose().y, 4.0, 0.02);
  EXPECT_NEAR(std::abs(wrapAngle(robot.pose().yaw)), 0.0, 0.02);
  EXPECT_NEAR(robot.distanceTravelled(), 2 * kPi * 1.0, 0.05);
  EXPECT_EQ(robot.collisionCount(), 0u);
}

TEST(SimRobot, PoseAtPastTimesIsInterpolatedFromTheTrajectory) {
  const World world = test::finalized(test::boxRoom(30, 6, 3));
  RobotProfile p = husky();
  p.linear_accel_mps2 = 10;
  RobotSim robot(world, p, Pose2{2, 3, 0}, 200, {}, 1);
  robot.step(2 * kNsPerSec, VelocityCommand{0, 1.0, 0.0});
  const double x1 = robot.T_W_B_at(1 * kNsPerSec).translation().x();
  const double x15 = robot.T_W_B_at(1500 * kNsPerMs).translation().x();
  EXPECT_NEAR(x15 - x1, 0.5, 1e-3);
}

TEST(SimRobot, OdometryIsGroundTruthWithoutDriftAndDriftsWhenAsked) {
  const World world = test::finalized(test::boxRoom(30, 6, 3));
  RobotSim exact(world, husky(), Pose2{2, 3, 0}, 200, {}, 1);
  OdometryNoiseConfig noise;
  noise.translation_sigma_per_sqrt_m = 0.05;
  noise.yaw_sigma_per_sqrt_m = 0.01;
  RobotSim drifting(world, husky(), Pose2{2, 3, 0}, 200, noise, 1);
  for (RobotSim* r : {&exact, &drifting}) r->step(10 * kNsPerSec, VelocityCommand{0, 1.5, 0.0});
  EXPECT_TRUE(exact.odometry().T_W_B.isApprox(exact.T_W_B()));
  const double err =
      (drifting.odometry().T_W_B.translation() - drifting.T_W_B().translation()).norm();
  EXPECT_GT(err, 0.01);
  EXPECT_LT(err, 1.5);
  EXPECT_DOUBLE_EQ(drifting.T_W_B().translation().x(), exact.T_W_B().translation().x());
}

}  // namespace
}  // namespace vantage::sim
