// A robot profile (config/robots/*.yaml): body size, speed limits, sensor mounts. The body
// frame B sits on the floor under the body's centre, x forward, z up.
#pragma once

#include <string>

#include "core/common/config_fields.h"
#include "core/geometry/types.h"

namespace vantage {

// A rigid mount of a sensor on the body: translation and roll/pitch/yaw.
struct Mount {
  double x_m = 0, y_m = 0, z_m = 0;
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;

  template <class V>
  void visit(V& v) {
    v.field("x_m", x_m, "forward offset", cfg::Range{-5, 5}, "m");
    v.field("y_m", y_m, "left offset", cfg::Range{-5, 5}, "m");
    v.field("z_m", z_m, "height above the floor", cfg::Range{-1, 5}, "m");
    v.field("roll_deg", roll_deg, "roll", cfg::Range{-180, 180}, "deg");
    v.field("pitch_deg", pitch_deg, "pitch", cfg::Range{-180, 180}, "deg");
    v.field("yaw_deg", yaw_deg, "yaw", cfg::Range{-180, 180}, "deg");
  }
  Pose3 pose() const {
    const double d = kPi / 180.0;
    return poseFromXyzRpy(x_m, y_m, z_m, roll_deg * d, pitch_deg * d, yaw_deg * d);
  }
};

struct RobotProfile {
  std::string name = "robot";
  // Body box, centred on B in x/y, from ground_clearance_m up to height_m.
  double length_m = 1.0;
  double width_m = 0.6;
  double height_m = 0.7;
  double ground_clearance_m = 0.05;
  // The speeds the paper runs each robot at (§V): the planner's expected speeds and the
  // follower's limits.
  double linear_speed_min_mps = 0.5;
  double linear_speed_max_mps = 1.0;
  double angular_speed_min_radps = 0.4;
  double angular_speed_max_radps = 0.6;
  double linear_accel_mps2 = 1.0;
  double linear_decel_mps2 = 2.5;  // braking (emergency stops); at least linear_accel_mps2
  double angular_accel_radps2 = 2.0;
  bool can_turn_in_place = true;
  // Stepping sideways (a legged base): 0 = the base cannot (a wheeled one). The planner then
  // may reach a viewpoint in a strip the body fits only lengthwise by stepping into it.
  double lateral_speed_max_mps = 0.0;
  double lateral_accel_mps2 = 0.5;
  Mount lidar;
  Mount camera;

  template <class V>
  void visit(V& v) {
    v.field("name", name, "profile name");
    v.field("length_m", length_m, "body length (x)", cfg::Range{0.1, 5}, "m");
    v.field("width_m", width_m, "body width (y)", cfg::Range{0.1, 5}, "m");
    v.field("height_m", height_m, "body height incl. payload", cfg::Range{0.1, 3}, "m");
    v.field("ground_clearance_m", ground_clearance_m, "lowest body point above the floor",
            cfg::Range{0, 1}, "m");
    v.field("linear_speed_min_mps", linear_speed_min_mps, "cruise speed in tight places",
            cfg::Range{0.05, 5}, "m/s");
    v.field("linear_speed_max_mps", linear_speed_max_mps, "cruise speed in the open",
            cfg::Range{0.05, 5}, "m/s");
    v.field("angular_speed_min_radps", angular_speed_min_radps, "slow turn rate",
            cfg::Range{0.05, 5}, "rad/s");
    v.field("angular_speed_max_radps", angular_speed_max_radps, "fast turn rate",
            cfg::Range{0.05, 5}, "rad/s");
    v.field("linear_accel_mps2", linear_accel_mps2, "linear acceleration limit",
            cfg::Range{0.05, 10}, "m/s^2");
    v.field("linear_decel_mps2", linear_decel_mps2, "braking deceleration (emergency stops)",
            cfg::Range{0.05, 20}, "m/s^2");
    v.field("angular_accel_radps2", angular_accel_radps2, "angular acceleration limit",
            cfg::Range{0.05, 20}, "rad/s^2");
    v.field("can_turn_in_place", can_turn_in_place, "whether the base can turn on the spot");
    v.field("lateral_speed_max_mps", lateral_speed_max_mps,
            "sideways speed limit (0: the base cannot step sideways)", cfg::Range{0, 3}, "m/s");
    v.field("lateral_accel_mps2", lateral_accel_mps2, "sideways acceleration limit",
            cfg::Range{0.05, 10}, "m/s^2");
    v.section("lidar", lidar);
    v.section("camera", camera);
  }

  std::string validate() const {
    if (linear_speed_min_mps > linear_speed_max_mps)
      return "linear_speed_min_mps must not exceed linear_speed_max_mps";
    if (angular_speed_min_radps > angular_speed_max_radps)
      return "angular_speed_min_radps must not exceed angular_speed_max_radps";
    if (ground_clearance_m >= height_m) return "ground_clearance_m must be below height_m";
    if (linear_decel_mps2 < linear_accel_mps2)
      return "linear_decel_mps2 must be at least linear_accel_mps2";
    if (lidar.z_m <= 0) return "lidar.z_m must be above the floor";
    return "";
  }
};

}  // namespace vantage
