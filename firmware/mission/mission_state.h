// Data the mission's tasks exchange through the scheduler's channels, and what the outputs are
// made from after the run.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/common/time.h"
#include "core/geometry/types.h"
#include "core/planning/saesm.h"
#include "core/sensors/camera_frame.h"
#include "core/sensors/odometry.h"

namespace vantage {

using Packet = std::vector<std::uint8_t>;  // one UDP payload

struct FrameIn {
  CameraFrame frame;
  DetectionFrame detections;
};

// What the safety task decided this step.
struct SafetyStatus {
  TimeNs stamp = 0;
  planning::SaesmState state = planning::SaesmState::Exploring;
  bool hold = true;
  std::string stop;  // why the robot is held still ("" = moving or nothing to do)
  std::size_t recoveries = 0;
  bool exploration_complete = false;
  std::uint64_t refused_plan = 0;  // newest plan the SAESM refused (fed back to the planner)
  std::vector<Vec2> path;          // being followed
  bool reverse = false;
  VelocityCommand cmd;
};

struct SimStatus {
  TimeNs stamp = 0;
  std::size_t collisions = 0;
  Pose3 T_W_B = Pose3::Identity();  // ground truth
  std::string last_collision;
};

// Observed sectors (ground truth instance, sector), recorded from valid detections.
struct VpStatus {
  std::set<std::pair<int, int>> observed;
  int expected = 0;
  int observedExpected() const { return static_cast<int>(observed.size()); }
};

struct TrajectoryRow {
  TimeNs t = 0;
  double x = 0, y = 0, z = 0, yaw = 0, v = 0;
  std::string state;
};

// The status task's view, for the progress line and DDS status.
struct Progress {
  TimeNs t = 0;
  std::string mission_state = "idle";
  std::string saesm_state = "exploring";
  double map_completeness = 0;  // sim: share of observable voxels known; else known voxels
  double vp_completeness = 0;
  int vp_observed = 0, vp_expected = 0;
  double path_length_m = 0;
  std::size_t recoveries = 0;
  std::size_t objects = 0;
  std::size_t collisions = 0;
};

}  // namespace vantage
