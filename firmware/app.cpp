#include "firmware/app.h"

#include <spdlog/spdlog.h>

#include <iostream>

#include "firmware/settings.h"

namespace vantage {

int runApp(const AppOptions& opt) {
  std::vector<std::string> overrides = opt.overrides;
  if (opt.seed) overrides.push_back("seed=" + std::to_string(*opt.seed));
  if (!opt.clock.empty()) overrides.push_back("scheduler.clock=" + opt.clock);
  std::string effective;
  const VantageConfig cfg = loadVantageConfig(opt.config_file, overrides, &effective);
  if (opt.print_config) {
    std::cout << effective << "\n";
    return kExitOk;
  }
  spdlog::info("mission '{}' on {} ({}), seed {}", cfg.mission.name, cfg.robot.name,
               cfg.mission.platform, cfg.seed);
  spdlog::warn("the mission runner is not wired yet: configuration checked, nothing to run");
  return kExitOk;
}

}  // namespace vantage
