// Basic geometric types shared across vantage. Frames are prefixes: W_p is a point in the
// world frame, T_W_B the pose of the body B in the world W (maps B coordinates into W).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace vantage {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;
using Vec3i = Eigen::Vector3i;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Pose3 = Eigen::Isometry3d;

constexpr double kPi = 3.14159265358979323846;

// Planar pose of a ground robot: position on the floor and heading about +z.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;  // rad, counter-clockwise from +x
};

inline double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  return a - kPi;
}

// Pose of a planar pose lifted to 3D at height z.
inline Pose3 toPose3(const Pose2& p, double z = 0.0) {
  Pose3 T = Pose3::Identity();
  T.linear() = Eigen::AngleAxisd(p.yaw, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = Vec3(p.x, p.y, z);
  return T;
}

inline double yawOf(const Pose3& T) {
  const Mat3& R = T.linear();
  return std::atan2(R(1, 0), R(0, 0));
}

inline Pose2 toPose2(const Pose3& T) {
  return Pose2{T.translation().x(), T.translation().y(), yawOf(T)};
}

// Pose from translation and roll/pitch/yaw (rad), applied as Rz(yaw) * Ry(pitch) * Rx(roll).
inline Pose3 poseFromXyzRpy(double x, double y, double z, double roll, double pitch, double yaw) {
  Pose3 T = Pose3::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                Eigen::AngleAxisd(roll, Vec3::UnitX()))
                   .toRotationMatrix();
  T.translation() = Vec3(x, y, z);
  return T;
}

}  // namespace vantage
