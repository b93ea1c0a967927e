#include "tools/sim/robots.h"

#include <filesystem>

#include "firmware/config/config.h"

namespace vantage::sim {

// Both equal config/robots/<name>.yaml (tests/unit/sim/robot_test.cpp checks it).
RobotProfile huskyProfile() {
  RobotProfile p;
  p.name = "husky";
  p.length_m = 0.99;
  p.width_m = 0.67;
  p.height_m = 0.85;
  p.ground_clearance_m = 0.03;   // the wheels: anything 3 cm high stops the base
  p.linear_speed_min_mps = 0.5;  // the paper's benchmark range, 0.5–2.2 m/s
  p.linear_speed_max_mps = 2.2;
  p.angular_speed_min_radps = 0.5;
  p.angular_speed_max_radps = 1.2;
  p.linear_accel_mps2 = 1.0;
  p.linear_decel_mps2 = 2.5;
  p.angular_accel_radps2 = 2.0;
  p.can_turn_in_place = true;
  p.lidar.z_m = 0.75;
  p.camera.x_m = 0.10;
  p.camera.z_m = 0.62;
  return p;
}

RobotProfile spotProfile() {
  RobotProfile p;
  p.name = "spot";
  p.length_m = 1.10;
  p.width_m = 0.50;
  p.height_m = 0.95;
  p.ground_clearance_m = 0.10;   // steps over what is lower
  p.linear_speed_min_mps = 0.7;  // the paper's runs, §V-C
  p.linear_speed_max_mps = 0.9;
  p.angular_speed_min_radps = 0.4;
  p.angular_speed_max_radps = 0.6;
  p.linear_accel_mps2 = 1.0;
  p.linear_decel_mps2 = 2.5;
  p.angular_accel_radps2 = 1.5;
  p.can_turn_in_place = true;
  p.lateral_speed_max_mps = 0.5;  // steps sideways
  p.lateral_accel_mps2 = 0.5;
  p.lidar.x_m = -0.05;
  p.lidar.z_m = 0.85;
  p.camera.x_m = 0.05;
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
