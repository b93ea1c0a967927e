#include "firmware/mission/events.h"

#include <cstdio>

namespace vantage {

void EventLog::add(TimeNs t, std::string source, std::string text) {
  std::lock_guard<std::mutex> lk(mutex_);
  events_.push_back({t, std::move(source), std::move(text)});
}

std::vector<Event> EventLog::events() const {
  std::lock_guard<std::mutex> lk(mutex_);
  return events_;
}

std::size_t EventLog::size() const {
  std::lock_guard<std::mutex> lk(mutex_);
  return events_.size();
}

std::string EventLog::format(const Event& e) {
  char head[64];
  std::snprintf(head, sizeof head, "%10.3f %-9s ", toSec(e.t), e.source.c_str());
  return head + e.text;
}

std::vector<std::string> EventLog::lines() const {
  std::lock_guard<std::mutex> lk(mutex_);
  std::vector<std::string> out;
  out.reserve(events_.size());
  for (const auto& e : events_) out.push_back(format(e));
  return out;
}

std::string EventLog::text() const {
  std::string s;
  for (const auto& l : lines()) s += l + "\n";
  return s;
}

std::size_t EventLog::count(const std::string& source, const std::string& prefix) const {
  std::lock_guard<std::mutex> lk(mutex_);
  std::size_t n = 0;
  for (const auto& e : events_) {
    if (e.source == source && e.text.compare(0, prefix.size(), prefix) == 0) ++n;
  }
  return n;
}

}  // namespace vantage
