// The mission's event log: every lifecycle transition, SAESM transition, recovery and fault,
// stamped with scheduler time. Thread-safe; written to events.log atomically at checkpoints.
#pragma once

#include <mutex>
#include <string>
#include <vector>

#include "core/common/time.h"

namespace vantage {

struct Event {
  TimeNs t = 0;
  std::string source;  // mission | safety | planning | mapping | sim | driver | watchdog
  std::string text;
};

class EventLog {
 public:
  void add(TimeNs t, std::string source, std::string text);
  std::vector<Event> events() const;
  std::size_t size() const;
  // "   12.340 safety    exploring -> executing: ..." lines, oldest first.
  std::vector<std::string> lines() const;
  std::string text() const;
  // Number of events from `source` whose text starts with `prefix`.
  std::size_t count(const std::string& source, const std::string& prefix) const;

  static std::string format(const Event& e);

 private:
  mutable std::mutex mutex_;
  std::vector<Event> events_;
};

}  // namespace vantage
