// Robot profiles for the simulator: config/robots/<name>.yaml when the repository has it, else the
// built-in Husky and Spot the paper runs (§V), so that the simulator stands on its own.
#pragma once

#include <string>

#include "core/robot/profile.h"

namespace vantage::sim {

RobotProfile huskyProfile();  // Clearpath Husky with the OS-1 and a panoramic camera mast
RobotProfile spotProfile();   // Boston Dynamics Spot with Spot CAM and the OS-1 on top

// A profile by name ("husky", "spot": config/robots/<name>.yaml if present, else built in) or by
// path to a YAML file. Throws cfg::Error.
RobotProfile loadRobotProfile(const std::string& name_or_path);

}  // namespace vantage::sim
