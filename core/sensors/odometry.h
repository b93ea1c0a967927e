// Odometry and velocity commands: the robot's state estimate in, motion commands out.
#pragma once

#include <Eigen/Core>

#include "core/common/time.h"
#include "core/geometry/types.h"

namespace vantage {

struct Odometry {
  TimeNs stamp = 0;
  Pose3 T_W_B = Pose3::Identity();  // body in the odometry world frame
  Vec3 B_v = Vec3::Zero();          // linear velocity in the body frame, m/s
  Vec3 B_w = Vec3::Zero();          // angular velocity in the body frame, rad/s
  Eigen::Matrix<double, 6, 6> pose_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> twist_covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

// Planar velocity command for a unicycle-like base (Husky) or a legged base walking forward,
// turning and stepping sideways (Spot): forward speed, yaw rate and sideways speed in the body
// frame. vy_mps is 0 for a base that cannot move sideways (RobotProfile::lateral_speed_max_mps).
struct VelocityCommand {
  TimeNs stamp = 0;
  double v_mps = 0.0;    // forward, m/s (negative = backwards)
  double w_radps = 0.0;  // yaw rate, rad/s (counter-clockwise positive)
  double vy_mps = 0.0;   // sideways, m/s (to the body's left positive)
};

}  // namespace vantage
