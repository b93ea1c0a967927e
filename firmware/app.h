// The vantage program behind main(): options of the command line and the run itself.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vantage {

constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;  // the run failed (mission failed, fault, I/O error)
constexpr int kExitUsage = 2;    // bad command line or configuration

struct AppOptions {
  std::string config_file;
  std::string out_dir;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> overrides;
  std::string clock;
  double duration_s = 0;
  std::string log_level = "info";
  bool print_config = false;
  bool quiet = false;
};

// Loads the configuration (throws cfg::Error on a mistake) and runs. Returns the exit code.
int runApp(const AppOptions& opt);

}  // namespace vantage
