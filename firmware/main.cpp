// vantage: the onboard exploration and mapping process. Parses the command line, loads and
// checks the configuration, then hands over to the mission runner.
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include "firmware/app.h"
#include "firmware/config/config.h"
#include "firmware/logging.h"

int main(int argc, char** argv) {
  vantage::AppOptions opt;
  CLI::App app{"vantage — semantic exploration and dense mapping for ground robots"};
  app.add_option("--config", opt.config_file, "mission file (config/missions/<name>.yaml)");
  app.add_option("--out", opt.out_dir, "output folder (default out/<mission>)");
  app.add_option("--seed", opt.seed, "seed of every random generator (overrides the file)");
  app.add_option("--set", opt.overrides, "override a config value: path.to.key=value")
      ->take_all()
      ->allow_extra_args(false);
  app.add_option("--clock", opt.clock, "lockstep | realtime (default: by platform)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--duration-s", opt.duration_s, "stop after this much (clock) time")
      ->check(CLI::PositiveNumber);
  app.add_option("--log-level", opt.log_level, "trace | debug | info | warn | error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.add_flag("--print-config", opt.print_config, "print the effective configuration and exit");
  app.add_flag("--quiet", opt.quiet, "no progress line");
  bool version = false;
  app.add_flag("--version", version, "print the version and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : vantage::kExitUsage;
  }
  if (version) {
    std::puts("vantage " VANTAGE_VERSION);
    return 0;
  }
  vantage::setupLogging(opt.log_level);
  if (opt.config_file.empty()) {
    std::cerr << "vantage: --config FILE is required (e.g. config/missions/office.yaml)\n";
    return vantage::kExitUsage;
  }
  try {
    return vantage::runApp(opt);
  } catch (const vantage::cfg::Error& e) {
    std::cerr << e.what() << "\n";
    return vantage::kExitUsage;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return vantage::kExitRuntime;
  }
}
