// The deterministic task scheduler. The timing design of a program is a table of threads and
// tasks (name, thread, trigger, rate, budget); the scheduler owns time and runs every task at
// its declared rate on its own thread. A task never reads a clock: it gets `now` from its
// TickContext.
//
// Lockstep (simulated time): time advances in ticks of 1/tick_hz. At each tick the scheduler
// collects the tasks that are due — periodic tasks whose due time has come, on-data tasks whose
// channel gained committed writes — and runs them, each on its own thread, concurrently. Every
// task of a tick sees the channel values committed before the tick; what it writes is staged
// and committed after all of the tick's tasks finished, in task-table order. Hence the same
// table and inputs give the same event sequence however the OS schedules the threads.
// A task may declare a latency: its outputs then become visible that much later and the task
// keeps running while the ticks in between proceed (seeing, like every run, only what was
// committed before its own tick) — deterministic, and it lets long tasks overlap the others.
// Simulated execution time is zero unless a task charges some (TickContext::charge): a charged
// run keeps its thread busy, so later tasks on that thread start late (slips) exactly as they
// would on a real core.
//
// Realtime: CLOCK_MONOTONIC; every thread sleeps on absolute deadlines (clock_nanosleep) or on
// its channels, optionally SCHED_FIFO and pinned to a CPU.
#pragma once

#include <atomic>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "scheduler/channel.h"
#include "scheduler/clock.h"
#include "scheduler/perf.h"
#include "scheduler/time.h"

namespace vantage::sched {

struct ThreadSpec {
  std::string name;
  int priority = 0;  // SCHED_FIFO priority 1..99 in realtime; 0 = the normal time-sharing policy
  int cpu = -1;      // pin to this CPU in realtime; -1 = any
};

enum class Trigger { Periodic, OnData };

class Scheduler;

// What a task run knows about its time. Handed to the task body; valid during the run only.
class TickContext {
 public:
  TimeNs now = 0;         // start of this run on the scheduler clock
  TimeNs due = 0;         // when this run was due (periodic) or its data committed (on-data)
  std::uint64_t run = 0;  // 0-based index of this run of the task
  DurationNs period = 0;  // 0 for on-data tasks

  // Lockstep: declares the simulated execution time of this run (its thread is busy that long).
  // Ignored in realtime, where execution takes the time it takes.
  void charge(DurationNs d) { charged_ += d; }
  DurationNs charged() const { return charged_; }
  // Asks the scheduler to stop after this tick (thread-safe).
  void requestStop(const std::string& reason);

 private:
  friend class Scheduler;
  Scheduler* scheduler_ = nullptr;
  DurationNs charged_ = 0;
};

struct TaskSpec {
  std::string name;
  std::string thread;
  Trigger trigger = Trigger::Periodic;
  double rate_hz = 0;         // periodic tasks
  ChannelBase* on = nullptr;  // on-data tasks: new writes to this channel trigger a run
  DurationNs budget_ns = 0;   // 0 = no budget
  // Lockstep: the run's outputs become visible this long after it starts (its processing
  // latency, e.g. a mapping pipeline), and it runs concurrently with the ticks in between;
  // its thread is busy meanwhile. 0 = outputs visible from the next tick.
  DurationNs latency_ns = 0;
  std::function<void(TickContext&)> fn;
};

struct SchedulerConfig {
  ClockKind clock = ClockKind::Lockstep;
  double tick_hz = 1000;        // lockstep quantum; on-data tasks run one tick after a commit
  double stall_timeout_s = 60;  // lockstep: a tick longer than this (wall) stops the run
  bool trace = false;           // record every run in trace()
};

struct TraceEvent {
  TimeNs t = 0;
  int task = 0;
  std::uint64_t run = 0;
  bool operator==(const TraceEvent&) const = default;
};

class Scheduler {
 public:
  explicit Scheduler(SchedulerConfig config = {});
  ~Scheduler();
  Scheduler(const Scheduler&) = delete;
  Scheduler& operator=(const Scheduler&) = delete;

  // The table. Threads first, then tasks naming them; throws std::invalid_argument on a bad
  // entry (unknown thread, non-positive rate, on-data task without a channel, duplicate name).
  void addThread(const ThreadSpec& spec);
  void addTask(TaskSpec spec);
  // Channels written by tasks must be registered so lockstep ticks commit them (on-data
  // trigger channels are registered automatically). Registration order = commit order.
  void addChannel(ChannelBase& channel);

  // Runs until clock time `until` or stop(). Returns the stop reason ("" when time ran out).
  std::string run(TimeNs until = std::numeric_limits<TimeNs>::max());
  void stop(const std::string& reason = "stop requested");
  bool stopping() const;

  const Clock& clock() const;
  TimeNs now() const { return clock().now(); }
  ClockKind kind() const;

  std::vector<TaskPerf> perf() const;
  // Every run in order (lockstep: tick, then table order). Empty unless config.trace.
  const std::vector<TraceEvent>& trace() const;
  const std::vector<std::string>& taskNames() const;

  // True while every task is alive: periodic tasks ran within max(3 periods, 1 s) and no task
  // has been inside one run for longer than max(10 budgets, 2 s). `why` names the first culprit.
  bool alive(std::string* why = nullptr) const;

 private:
  // Everything the worker threads touch lives in State, shared with them, so that a thread
  // stuck inside a task (a lockstep stall) never outlives what it reads.
  struct State;
  std::string runLockstep(TimeNs until);
  std::string runRealtime(TimeNs until);
  std::shared_ptr<State> st_;
};

}  // namespace vantage::sched
