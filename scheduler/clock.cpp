#include "scheduler/clock.h"

#include <cerrno>
#include <ctime>

namespace vantage::sched {

const char* toString(ClockKind k) { return k == ClockKind::Lockstep ? "lockstep" : "realtime"; }

TimeNs clockNs(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kSecond + ts.tv_nsec;
}

RealtimeClock::RealtimeClock() : epoch_(monotonicNs()) {}

TimeNs RealtimeClock::now() const { return monotonicNs() - epoch_; }

void RealtimeClock::sleepUntil(TimeNs t) const {
  const TimeNs abs = epoch_ + t;
  timespec ts{};
  ts.tv_sec = abs / kSecond;
  ts.tv_nsec = abs % kSecond;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace vantage::sched
