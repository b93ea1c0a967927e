// The simulator facade the firmware drives in lockstep (platform: sim) and vantage-sim drives in
// real time (hil): a world, the robot base, the OS-1-128 and the Spot CAM, and ground truth.
// Same config + seed ⇒ identical outputs: every random draw is keyed by (seed, what, when).
// Thread-safe: the firmware's tasks may call it from their threads; the base state is guarded
// by one mutex (held briefly by camera(), which renders outside it), ground truth by another.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/common/config_fields.h"
#include "core/robot/profile.h"
#include "core/sensors/camera_frame.h"
#include "core/sensors/odometry.h"
#include "tools/sim/camera.h"
#include "tools/sim/ground_truth.h"
#include "tools/sim/lidar.h"
#include "tools/sim/robot.h"
#include "tools/sim/robots.h"
#include "tools/sim/scene.h"
#include "tools/sim/world.h"

namespace vantage::sim {

struct SimConfig {
  // A scene name (config/scenes/<scene>.yaml) or a path to a scene YAML (which may name an SDF
  // world and its label map).
  std::string scene = "office";
  RobotProfile robot = huskyProfile();
  LidarSimConfig lidar;
  CameraSimConfig camera;
  OdometryNoiseConfig odometry;
  bool override_start = false;  // use `start` instead of the scene's start pose
  StartConfig start;
  double physics_rate_hz = 200.0;
  GroundTruthConfig ground_truth;  // effective range, sectors, sampling (mission settings)
  std::string cache_dir;  // ground-truth cache; "" = $VANTAGE_CACHE_DIR or ~/.cache/vantage

  template <class V>
  void visit(V& v) {
    v.field("scene", scene, "scene name or scene YAML path");
    v.section("robot", robot);
    v.section("lidar", lidar);
    v.section("camera", camera);
    v.section("odometry", odometry);
    v.field("override_start", override_start, "start at `start` instead of the scene's start");
    v.section("start", start);
    v.field("physics_rate_hz", physics_rate_hz, "base integration and collision-check rate",
            cfg::Range{10, 10000}, "Hz");
    v.section("ground_truth", ground_truth);
    v.field("cache_dir", cache_dir, "ground-truth cache folder (empty = default)");
  }
  std::string validate() const;
};

class Simulator {
 public:
  // Loads and builds the scene; throws cfg::Error / std::runtime_error naming the problem.
  Simulator(const SimConfig& config, std::uint64_t seed);
  // With a world built by the caller (tests); `scene_name` names its cache files.
  Simulator(const SimConfig& config, World world, std::uint64_t seed,
            const std::string& scene_name = "custom");
  ~Simulator();

  const World& world() const { return *world_; }
  const SimConfig& config() const { return config_; }
  TimeNs time() const;

  // Advances the base to time t with the command held (unicycle, accel limits, collision check
  // every physics step).
  void step(TimeNs t, const VelocityCommand& cmd);
  Odometry odometry() const;  // ground truth (+ optional drift)
  Pose3 groundTruthPose() const;
  Pose3 groundTruthPoseAt(TimeNs t) const;
  std::vector<CollisionEvent> takeCollisions();
  std::size_t collisionCount() const;
  double distanceTravelled() const;

  const std::string& lidarMetadataJson() const { return lidar_->metadataJson(); }
  const LidarSim& lidar() const { return *lidar_; }
  // UDP payloads of the lidar packets whose columns fired in (t0, t1] (call after step(t1)); each
  // column is cast from the body pose at its own firing time (motion distortion).
  void lidarPackets(TimeNs t0, TimeNs t1, std::vector<std::vector<std::uint8_t>>& out);

  struct CameraOutput {
    CameraFrame frame;
    cv::Mat instance_ids;  // CV_32S, kNoInstance where nothing was hit
    DetectionFrame detections;
  };
  // Renders the panorama at the body pose of time t (≤ time()) and runs the simulated detector.
  CameraOutput camera(TimeNs t);

  GroundTruthSettings groundTruthSettings() const;
  // Computed on first use, or loaded from the on-disk cache.
  const GroundTruth& groundTruth();

 private:
  void init(std::uint64_t seed);

  SimConfig config_;
  std::string scene_name_;
  std::unique_ptr<World> world_;
  std::unique_ptr<RobotSim> robot_;
  std::unique_ptr<LidarSim> lidar_;
  std::uint64_t seed_ = 0;
  mutable std::mutex mutex_;  // robot_ (its state and trajectory)
  std::mutex gt_mutex_;
  std::optional<GroundTruth> ground_truth_;
};

}  // namespace vantage::sim
