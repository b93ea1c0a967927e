#include "tools/sim/robots.h"

#include <filesystem>

#include "firmware/config/config.h"

namespace vantage::sim {

RobotProfile huskyProfile() {
  RobotProfile p;
  p.name = "husky";
  p.length_m = 0.99;
  p.width_m = 0.67;
  p.height_m = 0.85;
  p.ground_clearance_m = 0.13;
  p.linear_speed_min_mps = 0.5;  // the paper's benchmark range, 0.5–2.2 m/s
  p.linear_speed_max_mps = 2.2;
  p.angular_speed_min_radps = 0.6;
  p.angular_speed_max_radps = 1.2;
  p.linear_accel_mps2 = 1.0;
  p.angular_accel_radps2 = 2.0;
  p.lidar.z_m = 0.80;
  p.camera.z_m = 0.70;
  return p;
}

RobotProfile spotProfile() {
  RobotProfile p;
  p.name = "spot";
  p.length_m = 1.10;
  p.width_m = 0.50;
  p.height_m = 0.90;
  p.ground_clearance_m = 0.05;  // the legs sweep the whole footprint
  p.linear_speed_min_mps = 0.5;
  p.linear_speed_max_mps = 1.0;  // 0.7–0.9 m/s in the paper's runs
  p.angular_speed_min_radps = 0.4;
  p.angular_speed_max_radps = 0.8;
  p.linear_accel_mps2 = 1.0;
  p.angular_accel_radps2 = 2.0;
  p.lidar.x_m = -0.05;
  p.lidar.z_m = 0.85;
  p.camera.z_m = 0.72;
  return p;
}

RobotProfile loadRobotProfile(const std::string& name_or_path) {
  namespace fs = std::filesystem;
  if (fs::path(name_or_path).extension() == ".yaml" ||
      name_or_path.find('/') != std::string::npos) {
    return cfg::loadFile<RobotProfile>(name_or_path);
  }
  const fs::path file = fs::path(VANTAGE_SIM_ROBOT_DIR) / (name_or_path + ".yaml");
  if (fs::exists(file)) return cfg::loadFile<RobotProfile>(file.string());
  if (name_or_path == "husky") return huskyProfile();
  if (name_or_path == "spot") return spotProfile();
  throw cfg::Error("robot '" + name_or_path + "': no " + file.string() +
                   " and no built-in profile");
}

}  // namespace vantage::sim
