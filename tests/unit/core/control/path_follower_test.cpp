#include "core/control/path_follower.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace vantage::control {
namespace {

RobotProfile husky() {
  RobotProfile r;
  r.linear_speed_min_mps = 0.5;
  r.linear_speed_max_mps = 2.2;
  r.angular_speed_min_radps = 0.5;
  r.angular_speed_max_radps = 1.2;
  r.linear_accel_mps2 = 1.0;
  r.angular_accel_radps2 = 2.0;
  return r;
}

// Integrates unicycle kinematics over the follower's commands, checking limits every step.
struct Drive {
  Pose2 pose;
  VelocityCommand last;
  int steps = 0;
  bool reached = false;
  double max_v = 0, max_w = 0, max_dv = 0, min_v = 0;
  void run(PathFollower& f, const RobotProfile& r, double dt, int max_steps) {
    for (; steps < max_steps; ++steps) {
      const FollowResult res = f.step(pose, last, dt);
      max_dv = std::max(max_dv, std::abs(res.cmd.v_mps - last.v_mps) / dt);
      max_v = std::max(max_v, std::abs(res.cmd.v_mps));
      min_v = std::min(min_v, res.cmd.v_mps);
      max_w = std::max(max_w, std::abs(res.cmd.w_radps));
      last = res.cmd;
      if (res.reached && std::abs(last.v_mps) < 1e-9) {
        reached = true;
        return;
      }
      pose.x += last.v_mps * std::cos(pose.yaw) * dt;
      pose.y += last.v_mps * std::sin(pose.yaw) * dt;
      pose.yaw = wrapAngle(pose.yaw + last.w_radps * dt);
    }
    (void)r;
  }
};

TEST(PathFollower, DrivesAStraightPathAtCruiseSpeedAndStopsAtTheEnd) {
  const RobotProfile r = husky();
  PathFollower f(FollowerConfig{}, r);
  f.setPath({Vec2(0, 0), Vec2(10, 0)});
  Drive d;
  d.run(f, r, 0.01, 3000);
  ASSERT_TRUE(d.reached);
  EXPECT_NEAR(d.pose.x, 10.0, 0.15);
  EXPECT_NEAR(d.pose.y, 0.0, 0.01);
  EXPECT_NEAR(d.max_v, 2.2, 0.05);  // reached cruise speed on the way
  EXPECT_LE(d.max_dv, 1.0 + 1e-9);  // never beyond the acceleration limit
  EXPECT_LT(d.steps, 800);          // ~ 10 m at 2.2 m/s with ramps
}

TEST(PathFollower, TurnsInPlaceBeforeDrivingToAGoalBehind) {
  const RobotProfile r = husky();
  PathFollower f(FollowerConfig{}, r);
  f.setPath({Vec2(0, 0), Vec2(-3, 0)});
  Drive d;
  const FollowResult first = f.step(d.pose, d.last, 0.01);
  EXPECT_DOUBLE_EQ(first.cmd.v_mps, 0.0);
  EXPECT_GT(std::abs(first.cmd.w_radps), 0.0);
  d.run(f, r, 0.01, 3000);
  ASSERT_TRUE(d.reached);
  EXPECT_NEAR(d.pose.x, -3.0, 0.15);
  EXPECT_LE(d.max_w, 1.2 + 1e-9);
  EXPECT_GE(d.min_v, -1e-9);  // never reversed to get there
}

TEST(PathFollower, FollowsACornerWithinTheYawRateLimit) {
  const RobotProfile r = husky();
  PathFollower f(FollowerConfig{}, r);
  f.setPath({Vec2(0, 0), Vec2(5, 0), Vec2(5, 5)});
  Drive d;
  d.run(f, r, 0.01, 4000);
  ASSERT_TRUE(d.reached);
  EXPECT_NEAR(d.pose.x, 5.0, 0.15);
  EXPECT_NEAR(d.pose.y, 5.0, 0.15);
  EXPECT_LE(d.max_w, 1.2 + 1e-9);
}

TEST(PathFollower, DrivesBackwardsAlongAPathInReverseMode) {
  const RobotProfile r = husky();
  PathFollower f(FollowerConfig{}, r);
  // Facing +x, retreat to x = -2 without turning around.
  f.setPath({Vec2(0, 0), Vec2(-2, 0)}, /*reverse=*/true);
  Drive d;
  d.run(f, r, 0.01, 3000);
  ASSERT_TRUE(d.reached);
  EXPECT_NEAR(d.pose.x, -2.0, 0.15);
  EXPECT_NEAR(std::abs(d.pose.yaw), 0.0, 0.05);  // still facing +x
  EXPECT_LT(d.min_v, -0.3);
}

TEST(PathFollower, SpeedLimitCapsForwardSpeed) {
  const RobotProfile r = husky();
  PathFollower f(FollowerConfig{}, r);
  f.setPath({Vec2(0, 0), Vec2(20, 0)});
  Pose2 pose;
  VelocityCommand last;
  double vmax = 0;
  for (int i = 0; i < 500; ++i) {
    last = f.step(pose, last, 0.01, 0.7).cmd;
    vmax = std::max(vmax, last.v_mps);
    pose.x += last.v_mps * 0.01;
  }
  EXPECT_NEAR(vmax, 0.7, 1e-9);
}

// A robot at rest 38° off a straight path (between turn_align_deg and turn_in_place_deg):
// the heading error when it first drives forward, and how far its front corner on that side
// swings beyond its position on the path (a Husky: 0.99 × 0.67 m).
struct StartDrive {
  double first_forward_err_deg = 180;
  double corner_outside_m = 0;
  bool reached = false;
};
StartDrive driveFromRestOffHeading(const FollowerConfig& config) {
  const RobotProfile r = husky();
  PathFollower f(config, r);
  f.setPath({Vec2(0, 0), Vec2(4, 0)});
  Pose2 pose;
  pose.yaw = 38.0 * kPi / 180.0;
  VelocityCommand last;
  StartDrive out;
  const double dt = 0.01;
  for (int n = 0; n < 3000; ++n) {
    const FollowResult res = f.step(pose, last, dt);
    last = res.cmd;
    if (res.reached && std::abs(last.v_mps) < 1e-9) {
      out.reached = true;
      break;
    }
    if (last.v_mps > 1e-9 && out.first_forward_err_deg == 180)
      out.first_forward_err_deg = std::abs(pose.yaw) * 180.0 / kPi;
    pose.x += last.v_mps * std::cos(pose.yaw) * dt;
    pose.y += last.v_mps * std::sin(pose.yaw) * dt;
    pose.yaw = wrapAngle(pose.yaw + last.w_radps * dt);
    // The front-left corner against the same corner of a body on the path (y 0.335).
    const double corner_y = pose.y + 0.495 * std::sin(pose.yaw) + 0.335 * std::cos(pose.yaw);
    if (last.v_mps > 1e-9) out.corner_outside_m = std::max(out.corner_outside_m, corner_y - 0.335);
  }
  return out;
}

TEST(PathFollower, StartsFromRestOnlyNearlyAlignedSoThatTheBodyStaysOnThePath) {
  FollowerConfig on;
  on.turn_align_deg = 10;
  const StartDrive aligned = driveFromRestOffHeading(on);
  ASSERT_TRUE(aligned.reached);
  EXPECT_LE(aligned.first_forward_err_deg, 10.0);
  EXPECT_LT(aligned.corner_outside_m, 0.1);
  // Off, the default (driving off at once below turn_in_place_deg): the corner swings well
  // outside.
  const StartDrive swung = driveFromRestOffHeading(FollowerConfig{});
  ASSERT_TRUE(swung.reached);
  EXPECT_GT(swung.first_forward_err_deg, 37.0);
  EXPECT_GT(swung.corner_outside_m, 2.0 * aligned.corner_outside_m);
  std::printf("front corner outside: %.3f m aligned first, %.3f m driving off at 38 deg\n",
              aligned.corner_outside_m, swung.corner_outside_m);
}

// The largest distance of the robot from the path while it drives a bend of `turn_deg` between
// two 10 m legs at the Husky's cruise speed, and the time it takes.
struct BendDrive {
  double deviation_m = 0;
  double time_s = 0;
  bool reached = false;
};
BendDrive driveBend(const FollowerConfig& config, double turn_deg) {
  const RobotProfile r = husky();
  PathFollower f(config, r);
  const double a = turn_deg * kPi / 180.0;
  const Vec2 v(10, 0), e = v + 10.0 * Vec2(std::cos(a), std::sin(a));
  f.setPath({Vec2(0, 0), v, e});
  auto distance = [](const Vec2& q, const Vec2& p0, const Vec2& p1) {
    const Vec2 ab = p1 - p0;
    const double t = std::clamp((q - p0).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return (p0 + t * ab - q).norm();
  };
  BendDrive out;
  Pose2 pose;
  VelocityCommand last;
  const double dt = 0.01;
  for (int n = 0; n < 6000; ++n) {
    last = f.step(pose, last, dt).cmd;
    if (!f.active() || (std::abs(last.v_mps) < 1e-9 && (Vec2(pose.x, pose.y) - e).norm() < 0.2)) {
      out.reached = true;
      out.time_s = n * dt;
      break;
    }
    pose.x += last.v_mps * std::cos(pose.yaw) * dt;
    pose.y += last.v_mps * std::sin(pose.yaw) * dt;
    pose.yaw = wrapAngle(pose.yaw + last.w_radps * dt);
    const Vec2 q(pose.x, pose.y);
    out.deviation_m =
        std::max(out.deviation_m, std::min(distance(q, Vec2(0, 0), v), distance(q, v, e)));
  }
  return out;
}

TEST(CornerSpeed, GentleBendsAreFreeSharpOnesAreTurnedOnTheSpot) {
  const RobotProfile r = husky();
  FollowerConfig c;  // turn_in_place_deg 50
  c.corner_deviation_m = 0.1;
  EXPECT_TRUE(std::isinf(cornerSpeed(0.0, c, r)));
  // 20°: an arc at 1.2 rad/s through 0.1 m of the vertex allows 7.8 m/s, beyond cruise.
  EXPECT_NEAR(cornerSpeed(20 * kPi / 180, c, r), 1.2 * 0.1 / (1 / std::cos(10 * kPi / 180) - 1),
              1e-9);
  EXPECT_GT(cornerSpeed(20 * kPi / 180, c, r), 2.2);
  // 45°: about 1.5 m/s; the same bend the other way round is the same.
  EXPECT_NEAR(cornerSpeed(45 * kPi / 180, c, r), 1.45, 0.05);
  EXPECT_DOUBLE_EQ(cornerSpeed(-45 * kPi / 180, c, r), cornerSpeed(45 * kPi / 180, c, r));
  // Above turn_in_place_deg: a creep at half the slowest speed.
  EXPECT_DOUBLE_EQ(cornerSpeed(90 * kPi / 180, c, r), 0.25);
  FollowerConfig off = c;
  off.corner_deviation_m = 0.0;
  EXPECT_TRUE(std::isinf(cornerSpeed(90 * kPi / 180, off, r)));
}

TEST(PathFollower, StaysOnThePathThroughSharpBendsAtCruiseSpeed) {
  // The SAESM verified a path with a turning circle at each vertex: a robot at 2.2 m/s that
  // overshoots a 90° bend by a metre has left what was verified. With corner speeds it slows
  // down in time and turns at the vertex.
  FollowerConfig c;  // the settings measured on the Husky missions (docs/experiments.md)
  c.lookahead_m = 1.2;
  c.corner_deviation_m = 0.1;
  FollowerConfig before = c;
  before.corner_deviation_m = 0.0;
  for (const double turn : {45.0, 60.0, 90.0, 135.0, 170.0}) {
    SCOPED_TRACE(turn);
    const BendDrive now = driveBend(c, turn);
    const BendDrive old = driveBend(before, turn);
    ASSERT_TRUE(now.reached);
    ASSERT_TRUE(old.reached);
    EXPECT_LT(now.deviation_m, 0.18);
    if (turn >= 90.0) {
      EXPECT_GT(old.deviation_m, 0.6);  // what it was without corner speeds
    }
    EXPECT_LT(now.time_s, old.time_s + 4.0);  // a few seconds per sharp bend at most
  }
}

TEST(LimitCommand, ClampsToProfileAndAcceleration) {
  const RobotProfile r = husky();
  const VelocityCommand out = limitCommand({0, 5.0, -5.0}, {0, 0.0, 0.0}, r, 0.1);
  EXPECT_DOUBLE_EQ(out.v_mps, 0.1);  // 1 m/s² × 0.1 s
  EXPECT_DOUBLE_EQ(out.w_radps, -0.2);
  const VelocityCommand fast = limitCommand({0, 5.0, 5.0}, {0, 2.2, 1.2}, r, 0.1);
  EXPECT_DOUBLE_EQ(fast.v_mps, 2.2);
  EXPECT_DOUBLE_EQ(fast.w_radps, 1.2);
}

TEST(LimitCommand, SidewaysSpeedOnlyForABaseThatStepsSidewaysAndWithinItsLimits) {
  RobotProfile r = husky();
  // A wheeled base: never sideways.
  EXPECT_DOUBLE_EQ(limitCommand({0, 0.0, 0.0, 0.3}, {}, r, 0.1).vy_mps, 0.0);
  r.lateral_speed_max_mps = 0.5;
  r.lateral_accel_mps2 = 0.5;
  EXPECT_DOUBLE_EQ(limitCommand({0, 0.0, 0.0, 2.0}, {}, r, 0.1).vy_mps, 0.05);  // 0.5 m/s² × 0.1 s
  EXPECT_DOUBLE_EQ(limitCommand({0, 0.0, 0.0, 2.0}, {0, 0, 0, 0.48}, r, 0.1).vy_mps, 0.5);
  EXPECT_DOUBLE_EQ(limitCommand({0, 0.0, 0.0, -2.0}, {0, 0, 0, -0.48}, r, 0.1).vy_mps, -0.5);
}

// A legged base (Spot) reaches a point in a strip it fits only lengthwise by stepping in from
// the side: it drives to the step's start, stops, turns to the step's heading, and translates
// holding it; the body never faces along the step.
TEST(PathFollower, StepsSidewaysHoldingTheHeadingAfterTurningToItAtTheStepsStart) {
  RobotProfile r = husky();
  r.lateral_speed_max_mps = 0.5;
  r.lateral_accel_mps2 = 0.5;
  PathFollower f(FollowerConfig{}, r);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Drive east to (3, 0), then step north to (3, 1.2) facing east (yaw 0).
  f.setPath({Vec2(0, 0), Vec2(3, 0), Vec2(3, 1.2)}, false, {nan, nan, 0.0});
  Pose2 pose{0, 0, 0.4};
  VelocityCommand last;
  const double dt = 0.01;
  bool reached = false;
  double max_vy = 0.0, max_yaw_off_in_step = 0.0;
  for (int k = 0; k < 6000 && !reached; ++k) {
    const FollowResult res = f.step(pose, last, dt);
    last = res.cmd;
    max_vy = std::max(max_vy, std::abs(last.vy_mps));
    if (pose.y > 0.2) max_yaw_off_in_step = std::max(max_yaw_off_in_step, std::abs(pose.yaw));
    // Sideways speed only on the step (past the turn at its start).
    if (pose.x < 2.7) {
      EXPECT_NEAR(last.vy_mps, 0.0, 1e-9) << "at x " << pose.x;
    }
    if (res.reached && std::hypot(last.v_mps, last.vy_mps) < 1e-9) reached = true;
    const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
    pose.x += (last.v_mps * c - last.vy_mps * s) * dt;
    pose.y += (last.v_mps * s + last.vy_mps * c) * dt;
    pose.yaw = wrapAngle(pose.yaw + last.w_radps * dt);
  }
  ASSERT_TRUE(reached);
  EXPECT_NEAR(pose.x, 3.0, 0.1);
  EXPECT_NEAR(pose.y, 1.2, FollowerConfig{}.goal_tolerance_m + 1e-9);
  EXPECT_LT(max_yaw_off_in_step, 0.12);  // faced east (within the alignment tolerance) on it
  EXPECT_GT(max_vy, 0.3);                // stepped at about the lateral speed
  EXPECT_LE(max_vy, 0.5 + 1e-9);
  // The step's heading may be taken either way round (the box is the same): from facing
  // west it holds west.
  f.setPath({Vec2(3, 0), Vec2(3, 1.2)}, false, {nan, 0.0});
  pose = Pose2{3, 0, kPi - 0.05};
  last = {};
  reached = false;
  for (int k = 0; k < 6000 && !reached; ++k) {
    const FollowResult res = f.step(pose, last, dt);
    last = res.cmd;
    if (res.reached && std::hypot(last.v_mps, last.vy_mps) < 1e-9) reached = true;
    const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
    pose.x += (last.v_mps * c - last.vy_mps * s) * dt;
    pose.y += (last.v_mps * s + last.vy_mps * c) * dt;
    pose.yaw = wrapAngle(pose.yaw + last.w_radps * dt);
    EXPECT_GT(std::abs(pose.yaw), kPi - 0.12);
  }
  ASSERT_TRUE(reached);
  EXPECT_NEAR(pose.y, 1.2, FollowerConfig{}.goal_tolerance_m + 1e-9);
}

TEST(PathFollower, DrivesALatticePathStepByStepForwardsBackwardsAndTurningOnlyBetweenSteps) {
  // A base that cannot step sideways, on a lattice path: east 2 m facing east, back 1 m still
  // facing east, then (turned on the spot to 90°) north 1.5 m, each a step of its own.
  const RobotProfile r = husky();
  PathFollower f(FollowerConfig{}, r);
  const double north = 0.5 * kPi;
  f.setPath({Vec2(0, 0), Vec2(2, 0), Vec2(1, 0), Vec2(1, 1.5)}, false, {0.0, 0.0, 0.0, north},
            true);
  Pose2 pose{0, 0, 0.03};
  VelocityCommand last;
  const double dt = 0.01;
  bool reached = false;
  double max_off = 0.0, max_x = 0.0, max_yaw_off = 0.0;
  bool backed = false;
  for (int k = 0; k < 20000 && !reached; ++k) {
    const FollowResult res = f.step(pose, last, dt);
    last = res.cmd;
    EXPECT_NEAR(last.vy_mps, 0.0, 1e-12);
    if (res.reached && std::abs(last.v_mps) < 1e-9) reached = true;
    backed = backed || last.v_mps < -0.1;
    // Moving (not braking at a step's end), the body holds its step's heading and stays on the
    // step's line.
    if (std::abs(last.v_mps) > 0.25) {
      if (res.segment < 2) {
        max_off = std::max(max_off, std::abs(pose.y));
        max_yaw_off = std::max(max_yaw_off, std::abs(std::sin(pose.yaw)));
      } else {
        max_off = std::max(max_off, std::abs(pose.x - 1.0));
        // (either way round: the body box is the same)
        max_yaw_off = std::max(max_yaw_off, std::abs(std::sin(pose.yaw - north)));
      }
    }
    max_x = std::max(max_x, pose.x);
    pose.x += last.v_mps * std::cos(pose.yaw) * dt;
    pose.y += last.v_mps * std::sin(pose.yaw) * dt;
    pose.yaw = wrapAngle(pose.yaw + last.w_radps * dt);
  }
  ASSERT_TRUE(reached);
  EXPECT_TRUE(backed);            // the second step is driven backwards, not turned for
  EXPECT_NEAR(max_x, 2.0, 0.05);  // the first step's end is reached, not cut
  EXPECT_LT(max_off, 0.05);       // on each step's line
  EXPECT_LT(max_yaw_off, 0.12);   // holding its heading
  EXPECT_NEAR(pose.x, 1.0, 0.05);
  EXPECT_NEAR(pose.y, 1.5, 0.05);  // a lattice path's end is reached closely
}

TEST(PathFollower, SameHeadingsTreatsNaNAsEqual) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(sameHeadings({nan, 0.5}, {nan, 0.5}));
  EXPECT_FALSE(sameHeadings({nan, 0.5}, {nan, 0.6}));
  EXPECT_FALSE(sameHeadings({nan, nan}, {nan, 0.5}));
  EXPECT_FALSE(sameHeadings({nan}, {nan, nan}));
  EXPECT_TRUE(sameHeadings({}, {}));
}

TEST(PathFollower, EmptyPathBrakesToAStop) {
  const RobotProfile r = husky();
  PathFollower f(FollowerConfig{}, r);
  const FollowResult res = f.step(Pose2{}, {0, 1.0, 0.5}, 0.1);
  EXPECT_TRUE(res.reached);
  EXPECT_DOUBLE_EQ(res.cmd.v_mps, 0.9);
  EXPECT_DOUBLE_EQ(res.cmd.w_radps, 0.3);
}

}  // namespace
}  // namespace vantage::control
