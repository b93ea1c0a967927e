#include "scheduler/clock.h"

#include <cerrno>
#include <ctime>

namespace vantage::sched {

const char* toString(ClockKind k) { return k == ClockKind::Lockstep ? "lockstep" : "realtime"; }

TimeNs monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kSecond + ts.tv_nsec;
}

TimeNs threadCpuNs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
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
