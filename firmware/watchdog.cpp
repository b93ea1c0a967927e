#include "firmware/watchdog.h"

#include <spdlog/spdlog.h>
#include <systemd/sd-daemon.h>

namespace vantage {

Watchdog::Watchdog() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) interval_us_ = usec;
}

void Watchdog::ready(const std::string& status) {
  sd_notifyf(0, "READY=1\nSTATUS=%s", status.c_str());
}

void Watchdog::tick(bool alive, const std::string& status) {
  if (alive) {
    sd_notifyf(0, "WATCHDOG=1\nSTATUS=%s", status.c_str());
    ++petted_;
  } else {
    // Not petting is the point: systemd kills and restarts us after WatchdogSec.
    sd_notifyf(0, "STATUS=%s", status.c_str());
    if (last_alive_) spdlog::error("watchdog: not alive ({}), no longer petting systemd", status);
  }
  last_alive_ = alive;
}

void Watchdog::stopping(const std::string& status) {
  sd_notifyf(0, "STOPPING=1\nSTATUS=%s", status.c_str());
}

}  // namespace vantage
