#include "firmware/app.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <iostream>

#include "firmware/mission/mission.h"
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
  MissionOptions mo;
  mo.out_dir = opt.out_dir;
  mo.duration_s = opt.duration_s;
  mo.quiet = opt.quiet;
  mo.effective_yaml = effective;
  Mission mission(cfg, mo);
  const MissionResult r = mission.run();
  const auto& s = r.summary;
  std::printf(
      "%s: %s%s — runtime %.1f s, path %.1f m, map %.1f %%, VP %d/%d, collisions %d, "
      "recoveries %d, %.1fx real time\n",
      cfg.mission.name.c_str(), r.status.c_str(), r.failure.empty() ? "" : (" (" + r.failure + ")").c_str(),
      s.value("runtime_s", 0.0), s.value("path_length_m", 0.0),
      100.0 * (s["map_completeness"].is_number() ? s["map_completeness"].get<double>() : 0.0),
      s.value("vp_observed", 0), s.value("vp_expected", 0), s.value("collisions", 0),
      s.value("recoveries", 0), s.value("realtime_factor", 0.0));
  std::printf("report: %s/report.html\n", r.out_dir.c_str());
  return r.status == "complete" ? kExitOk : kExitRuntime;
}

}  // namespace vantage
