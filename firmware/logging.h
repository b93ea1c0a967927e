// Logging setup: coloured, timestamped lines on a terminal; plain "<level> message" lines when
// stderr is not a TTY (under systemd the journal adds its own time and priority).
#pragma once

#include <string>

namespace vantage {

// level: trace | debug | info | warn | error. Returns false for an unknown level.
bool setupLogging(const std::string& level = "info");

}  // namespace vantage
