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

// Planar velocity command for a unicycle-like base (Husky) or a legged base walking forward
// and turning (Spot): forward speed and yaw rate in the body frame.
struct VelocityCommand {
  TimeNs stamp = 0;
  double v_mps = 0.0;    // forward, m/s (negative = backwards)
  double w_radps = 0.0;  // yaw rate, rad/s (counter-clockwise positive)
};

}  // namespace vantage
