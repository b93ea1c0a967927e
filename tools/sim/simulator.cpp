#include "tools/sim/simulator.h"

#include "tools/sim/random.h"

namespace vantage::sim {

std::string SimConfig::validate() const {
  if (scene.empty()) return "scene must name a scene";
  if (robot.lidar.z_m <= robot.ground_clearance_m) return "robot.lidar.z_m must be above the floor";
  return "";
}

Simulator::Simulator(const SimConfig& config, std::uint64_t seed) : config_(config) {
  const LoadedScene scene = loadScene(config.scene);
  scene_name_ = scene.config.name;
  world_ = std::make_unique<World>(buildWorld(scene));
  init(seed);
}

Simulator::Simulator(const SimConfig& config, World world, std::uint64_t seed,
                     const std::string& scene_name)
    : config_(config), scene_name_(scene_name) {
  if (!world.finalized()) world.finalize();
  world_ = std::make_unique<World>(std::move(world));
  init(seed);
}

Simulator::~Simulator() = default;

void Simulator::init(std::uint64_t seed) {
  seed_ = seed;
  const std::string err = config_.validate();
  if (!err.empty()) throw std::invalid_argument("sim config: " + err);
  Pose2 start = world_->start();
  if (config_.override_start) {
    start = Pose2{config_.start.x_m, config_.start.y_m, config_.start.yaw_deg * kPi / 180.0};
  }
  robot_ = std::make_unique<RobotSim>(*world_, config_.robot, start, config_.physics_rate_hz,
                                      config_.odometry, hashKeys(seed, 0x0D0));
  lidar_ = std::make_unique<LidarSim>(*world_, config_.lidar, config_.robot.lidar.pose(),
                                      hashKeys(seed, 0x11D));
}

void Simulator::step(TimeNs t, const VelocityCommand& cmd) {
  std::lock_guard<std::mutex> lock(mutex_);
  robot_->step(t, cmd);
}

TimeNs Simulator::time() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return robot_->time();
}

Odometry Simulator::odometry() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return robot_->odometry();
}

Pose3 Simulator::groundTruthPose() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return robot_->T_W_B();
}

Pose3 Simulator::groundTruthPoseAt(TimeNs t) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return robot_->T_W_B_at(t);
}

std::vector<CollisionEvent> Simulator::takeCollisions() {
  std::lock_guard<std::mutex> lock(mutex_);
  return robot_->takeCollisions();
}

std::size_t Simulator::collisionCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return robot_->collisionCount();
}

double Simulator::distanceTravelled() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return robot_->distanceTravelled();
}

void Simulator::lidarPackets(TimeNs t0, TimeNs t1, std::vector<std::vector<std::uint8_t>>& out) {
  std::lock_guard<std::mutex> lock(mutex_);
  lidar_->packets(
      t0, t1, [this](TimeNs t) { return robot_->T_W_B_at(t); }, out);
}

Simulator::CameraOutput Simulator::camera(TimeNs t) {
  CameraOutput out;
  const Pose3 T_B_C = config_.robot.camera.pose();
  const Pose3 T_W_C = groundTruthPoseAt(t) * T_B_C;
  Panorama pano = renderPanorama(*world_, config_.camera.model, T_W_C, config_.camera.max_range_m);
  out.frame.stamp = t;
  out.frame.bgr = std::move(pano.bgr);
  out.frame.model = config_.camera.model;
  out.frame.T_B_C = T_B_C;
  out.instance_ids = std::move(pano.instances);
  out.detections = detectInstances(*world_, out.instance_ids, config_.camera.detector,
                                   hashKeys(seed_, 0xCA4), static_cast<std::uint64_t>(t), t);
  return out;
}

GroundTruthSettings Simulator::groundTruthSettings() const {
  GroundTruthSettings s;
  s.config = config_.ground_truth;
  const RobotProfile& r = config_.robot;
  s.body_length_m = r.length_m;
  s.body_width_m = r.width_m;
  s.body_height_m = r.height_m;
  s.ground_clearance_m = r.ground_clearance_m;
  s.sensor_height_m = r.lidar.z_m;
  s.camera_height_m = r.camera.z_m;
  s.camera_xy_m = Vec2(r.camera.x_m, r.camera.y_m);
  s.lidar_xy_m = Vec2(r.lidar.x_m, r.lidar.y_m);
  s.panorama = config_.camera.model;
  s.camera_max_range_m = config_.camera.max_range_m;
  s.min_pixels = config_.camera.detector.min_pixels;
  s.lidar_columns = config_.lidar.columns;
  s.lidar_min_range_m = config_.lidar.min_range_m;
  const auto& alt = lidar_->metadata().beam_altitude_angles;
  if (!alt.empty()) {
    s.fov_up_deg = *std::max_element(alt.begin(), alt.end());
    s.fov_down_deg = -*std::min_element(alt.begin(), alt.end());
    s.beam_altitudes_deg.assign(alt.begin(), alt.end());
  }
  return s;
}

const GroundTruth& Simulator::groundTruth() {
  std::lock_guard<std::mutex> lock(gt_mutex_);
  if (!ground_truth_) {
    ground_truth_ =
        loadOrComputeGroundTruth(*world_, groundTruthSettings(), scene_name_, config_.cache_dir);
  }
  return *ground_truth_;
}

}  // namespace vantage::sim
