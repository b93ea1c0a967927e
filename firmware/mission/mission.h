// A mission: the task table of DESIGN.md wired to a platform (the in-process simulator in
// lockstep, or real sensors in realtime), run until the planner reports exploration complete
// (or a failure), with every output written atomically into the output folder.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "firmware/settings.h"

namespace vantage {

struct MissionOptions {
  std::string out_dir;         // "" = out/<mission name>
  double duration_s = 0;       // > 0: stop (aborted) after this much clock time
  bool quiet = false;          // no progress line
  std::string effective_yaml;  // the effective configuration, saved with the outputs
};

struct MissionResult {
  std::string status;   // complete | failed | aborted
  std::string failure;  // "" or the reason
  nlohmann::json summary;
  std::string out_dir;
};

class Mission {
 public:
  Mission(const VantageConfig& config, MissionOptions options);
  ~Mission();
  Mission(const Mission&) = delete;
  Mission& operator=(const Mission&) = delete;

  // Runs to the end and writes the outputs. Throws std::runtime_error on a setup failure
  // (scene, sensor, output folder).
  MissionResult run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage
