// The two clocks of the scheduler. Lockstep: simulated time that only the scheduler advances.
// Realtime: CLOCK_MONOTONIC, measured from the scheduler's start, with absolute-deadline sleeps.
#pragma once

#include <atomic>
#include <ctime>

#include "scheduler/time.h"

namespace vantage::sched {

enum class ClockKind { Lockstep, Realtime };

const char* toString(ClockKind k);

class Clock {
 public:
  virtual ~Clock() = default;
  virtual ClockKind kind() const = 0;
  // Current time on this clock, ns since the scheduler started.
  virtual TimeNs now() const = 0;
  // Sleeps until the absolute time t (no-op in lockstep: the scheduler jumps there).
  virtual void sleepUntil(TimeNs t) const = 0;
};

class LockstepClock final : public Clock {
 public:
  ClockKind kind() const override { return ClockKind::Lockstep; }
  TimeNs now() const override { return now_.load(std::memory_order_acquire); }
  void sleepUntil(TimeNs) const override {}
  void advanceTo(TimeNs t) { now_.store(t, std::memory_order_release); }

 private:
  std::atomic<TimeNs> now_{0};
};

class RealtimeClock final : public Clock {
 public:
  RealtimeClock();
  ClockKind kind() const override { return ClockKind::Realtime; }
  TimeNs now() const override;
  // clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) on the absolute deadline.
  void sleepUntil(TimeNs t) const override;
  // CLOCK_MONOTONIC ns of this clock's zero.
  TimeNs epochMonotonicNs() const { return epoch_; }

 private:
  TimeNs epoch_;
};

// A POSIX clock (CLOCK_MONOTONIC, CLOCK_REALTIME, …) in ns: the one place that reads one.
TimeNs clockNs(clockid_t clock);
// CLOCK_MONOTONIC and the calling thread's CPU time, ns.
inline TimeNs monotonicNs() { return clockNs(CLOCK_MONOTONIC); }
inline TimeNs threadCpuNs() { return clockNs(CLOCK_THREAD_CPUTIME_ID); }

}  // namespace vantage::sched
