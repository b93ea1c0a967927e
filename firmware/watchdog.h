// systemd integration: READY=1 once the task table runs, WATCHDOG=1 at 2 Hz only while every
// task is alive (a hung thread stops the petting and systemd restarts the service), STATUS=
// lines for `systemctl status`, STOPPING=1 on the way out. A no-op outside systemd.
#pragma once

#include <string>

namespace vantage {

class Watchdog {
 public:
  Watchdog();
  // True when started by systemd with WatchdogSec= set.
  bool enabled() const { return interval_us_ > 0; }
  unsigned long long intervalUs() const { return interval_us_; }

  void ready(const std::string& status);
  // Called by the watchdog task: pets systemd only when alive; always updates STATUS=.
  void tick(bool alive, const std::string& status);
  void stopping(const std::string& status);
  int petted() const { return petted_; }

 private:
  unsigned long long interval_us_ = 0;
  int petted_ = 0;
  bool last_alive_ = true;
};

}  // namespace vantage
