#include "scheduler/scheduler.h"

#include <pthread.h>
#include <sched.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace vantage::sched {

struct Scheduler::Task {
  int index = 0;
  int thread = 0;
  TaskSpec spec;
  double period_ns = 0;  // exact period (periodic)
  // Scheduling state. Lockstep: touched by the scheduler thread between ticks only.
  // Realtime: touched by the owning thread only.
  std::uint64_t k = 0;             // index of the next due time
  std::uint64_t seen_version = 0;  // on-data: channel version already handled
  std::uint64_t pending_version = 0;
  std::uint64_t runs = 0;
  bool ran_this_tick = false;
  // Counters, read concurrently by perf() and alive().
  mutable std::mutex perf_mutex;
  TaskPerf perf;
  std::atomic<TimeNs> last_start{-1};
  std::atomic<TimeNs> running_since{-1};
};

struct Scheduler::Thread {
  int index = 0;
  ThreadSpec spec;
  std::vector<int> tasks;  // in table order
  bool has_on_data = false;
  std::thread th;
  // Lockstep hand-off: the scheduler posts a batch, the thread runs it and reports back.
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::pair<int, TimeNs>> work;  // (task, due)
  bool has_work = false;
  bool quit = false;
  DurationNs charged = 0;
  TimeNs free_at = 0;
  // Realtime wake-ups from channels.
  std::mutex wm;
  std::condition_variable wcv;
  bool woken = false;
};

void TickContext::requestStop(const std::string& reason) {
  if (scheduler_) scheduler_->stop(reason);
}

Scheduler::Scheduler(SchedulerConfig config) : config_(std::move(config)) {
  if (config_.clock == ClockKind::Lockstep) {
    if (!(config_.tick_hz > 0)) throw std::invalid_argument("scheduler: tick_hz must be > 0");
    auto c = std::make_unique<LockstepClock>();
    lockstep_clock_ = c.get();
    clock_ = std::move(c);
  } else {
    clock_ = std::make_unique<RealtimeClock>();
  }
}

Scheduler::~Scheduler() {
  for (auto& t : threads_) {
    {
      std::lock_guard<std::mutex> lk(t->m);
      t->quit = true;
    }
    t->cv.notify_all();
    {
      std::lock_guard<std::mutex> lk(t->wm);
      t->woken = true;
    }
    t->wcv.notify_all();
  }
  for (auto& t : threads_) {
    if (t->th.joinable()) {
      // A thread stuck inside a task (a lockstep stall) cannot be joined; leave it behind.
      if (t->has_work) {
        t->th.detach();
      } else {
        t->th.join();
      }
    }
  }
  for (auto* c : channels_) c->setNotifier(nullptr);
}

void Scheduler::addThread(const ThreadSpec& spec) {
  if (ran_) throw std::logic_error("scheduler: addThread after run()");
  if (spec.name.empty()) throw std::invalid_argument("scheduler: a thread needs a name");
  for (const auto& t : threads_) {
    if (t->spec.name == spec.name) {
      throw std::invalid_argument("scheduler: thread '" + spec.name + "' declared twice");
    }
  }
  if (spec.priority < 0 || spec.priority > 99) {
    throw std::invalid_argument("scheduler: thread '" + spec.name + "': priority " +
                                std::to_string(spec.priority) + " is outside 0..99");
  }
  auto t = std::make_unique<Thread>();
  t->index = static_cast<int>(threads_.size());
  t->spec = spec;
  threads_.push_back(std::move(t));
}

void Scheduler::addChannel(ChannelBase& channel) {
  if (std::find(channels_.begin(), channels_.end(), &channel) == channels_.end()) {
    channels_.push_back(&channel);
  }
}

void Scheduler::addTask(TaskSpec spec) {
  if (ran_) throw std::logic_error("scheduler: addTask after run()");
  const std::string who = "scheduler: task '" + spec.name + "'";
  if (spec.name.empty()) throw std::invalid_argument("scheduler: a task needs a name");
  for (const auto& n : task_names_) {
    if (n == spec.name) throw std::invalid_argument(who + " declared twice");
  }
  if (!spec.fn) throw std::invalid_argument(who + " has no body");
  int thread = -1;
  for (const auto& t : threads_) {
    if (t->spec.name == spec.thread) thread = t->index;
  }
  if (thread < 0) throw std::invalid_argument(who + ": unknown thread '" + spec.thread + "'");
  if (spec.trigger == Trigger::Periodic && !(spec.rate_hz > 0 && std::isfinite(spec.rate_hz))) {
    throw std::invalid_argument(who + ": rate_hz must be > 0");
  }
  if (spec.trigger == Trigger::OnData && spec.on == nullptr) {
    throw std::invalid_argument(who + ": an on-data task needs a channel");
  }
  if (spec.budget_ns < 0) throw std::invalid_argument(who + ": budget must be >= 0");
  auto t = std::make_unique<Task>();
  t->index = static_cast<int>(tasks_.size());
  t->thread = thread;
  t->period_ns = spec.trigger == Trigger::Periodic ? 1e9 / spec.rate_hz : 0.0;
  t->perf.name = spec.name;
  t->perf.thread = spec.thread;
  t->perf.rate_hz = spec.trigger == Trigger::Periodic ? spec.rate_hz : 0.0;
  t->perf.budget_ns = spec.budget_ns;
  if (spec.on) {
    addChannel(*spec.on);
    threads_[thread]->has_on_data = true;
  }
  t->spec = std::move(spec);
  threads_[thread]->tasks.push_back(t->index);
  task_names_.push_back(t->spec.name);
  tasks_.push_back(std::move(t));
}

void Scheduler::stop(const std::string& reason) {
  {
    std::lock_guard<std::mutex> lk(stop_mutex_);
    if (!stop_.load() && stop_reason_.empty()) stop_reason_ = reason;
  }
  stop_.store(true);
  for (auto& t : threads_) {
    {
      std::lock_guard<std::mutex> lk(t->wm);
      t->woken = true;
    }
    t->wcv.notify_all();
  }
}

TimeNs Scheduler::dueTime(const Task& t, std::uint64_t k) const {
  const auto exact = static_cast<TimeNs>(std::llround(static_cast<double>(k) * t.period_ns));
  if (config_.clock == ClockKind::Realtime) return exact;
  const auto tick = static_cast<TimeNs>(std::llround(1e9 / config_.tick_hz));
  return (exact + tick - 1) / tick * tick;  // due times sit on the tick grid
}

void Scheduler::runTask(Task& task, TimeNs now, TimeNs due) {
  TickContext ctx;
  ctx.now = now;
  ctx.due = due;
  ctx.run = task.runs;
  ctx.period = static_cast<DurationNs>(std::llround(task.period_ns));
  ctx.scheduler_ = this;
  WriterContext& w = currentWriter();
  const bool lockstep = config_.clock == ClockKind::Lockstep;
  w.task_index = task.index;
  w.lockstep = lockstep;
  w.sequence = 0;
  task.last_start.store(now);
  task.running_since.store(now);
  const TimeNs t0 = lockstep ? threadCpuNs() : monotonicNs();
  try {
    task.spec.fn(ctx);
  } catch (const std::exception& e) {
    stop("task '" + task.spec.name + "' failed: " + e.what());
  } catch (...) {
    stop("task '" + task.spec.name + "' failed with an unknown exception");
  }
  const DurationNs exec = (lockstep ? threadCpuNs() : monotonicNs()) - t0;
  task.running_since.store(-1);
  w.task_index = -1;
  w.lockstep = false;
  ++task.runs;
  {
    std::lock_guard<std::mutex> lk(task.perf_mutex);
    TaskPerf& p = task.perf;
    ++p.runs;
    p.exec.add(exec);
    const DurationNs used = lockstep ? std::max(exec, ctx.charged()) : exec;
    if (task.spec.budget_ns > 0 && used > task.spec.budget_ns) ++p.overruns;
    if (task.spec.trigger == Trigger::Periodic && now - due >= ctx.period) ++p.slips;
  }
  if (lockstep) {
    Thread& th = *threads_[task.thread];
    th.charged += ctx.charged();
  }
}

std::string Scheduler::run(TimeNs until) {
  if (ran_) throw std::logic_error("scheduler: run() may be called once");
  ran_ = true;
  if (tasks_.empty()) return "no tasks";
  return config_.clock == ClockKind::Lockstep ? runLockstep(until) : runRealtime(until);
}

std::string Scheduler::runLockstep(TimeNs until) {
  const auto tick = static_cast<TimeNs>(std::llround(1e9 / config_.tick_hz));
  std::mutex done_m;
  std::condition_variable done_cv;
  int remaining = 0;

  // One real thread per declared thread; each runs the batches it is handed.
  for (auto& tp : threads_) {
    Thread* th = tp.get();
    th->th = std::thread([this, th, &done_m, &done_cv, &remaining] {
      pthread_setname_np(pthread_self(), th->spec.name.substr(0, 15).c_str());
      for (;;) {
        std::vector<std::pair<int, TimeNs>> work;
        {
          std::unique_lock<std::mutex> lk(th->m);
          th->cv.wait(lk, [th] { return th->has_work || th->quit; });
          if (th->quit && !th->has_work) return;
          work = th->work;
        }
        const TimeNs now = lockstep_clock_->now();
        for (const auto& [ti, due] : work) {
          if (th->charged > 0) break;  // the thread is busy: the rest start late
          Task& task = *tasks_[ti];
          task.ran_this_tick = true;
          runTask(task, now, due);
        }
        {
          std::lock_guard<std::mutex> lk(th->m);
          th->has_work = false;
        }
        {
          std::lock_guard<std::mutex> lk(done_m);
          --remaining;
        }
        done_cv.notify_one();
      }
    });
  }

  TimeNs t = 0;
  std::string result;
  const auto stall = std::chrono::milliseconds(
      static_cast<long long>(std::max(0.001, config_.stall_timeout_s) * 1000.0));
  while (!stop_.load() && t < until) {
    lockstep_clock_->advanceTo(t);
    // Collect the due tasks of every free thread, in table order.
    int batches = 0;
    for (auto& th : threads_) {
      th->work.clear();
      th->charged = 0;
    }
    for (auto& tp : tasks_) {
      Task& task = *tp;
      task.ran_this_tick = false;
      Thread& th = *threads_[task.thread];
      if (th.free_at > t) continue;
      if (task.spec.trigger == Trigger::Periodic) {
        const TimeNs due = dueTime(task, task.k);
        if (due <= t) th.work.emplace_back(task.index, due);
      } else {
        const std::uint64_t v = task.spec.on->version();
        if (v > task.seen_version) {
          task.pending_version = v;
          th.work.emplace_back(task.index, t);
        }
      }
    }
    for (auto& th : threads_) {
      if (th->work.empty()) continue;
      ++batches;
    }
    {
      std::lock_guard<std::mutex> lk(done_m);
      remaining = batches;
    }
    for (auto& th : threads_) {
      if (th->work.empty()) continue;
      {
        std::lock_guard<std::mutex> lk(th->m);
        th->has_work = true;
      }
      th->cv.notify_one();
    }
    {
      std::unique_lock<std::mutex> lk(done_m);
      if (!done_cv.wait_for(lk, stall, [&] { return remaining == 0; })) {
        std::string who;
        for (auto& tp : tasks_) {
          if (tp->running_since.load() >= 0) who += (who.empty() ? "" : ", ") + tp->spec.name;
        }
        result = "lockstep stall: task(s) " + (who.empty() ? std::string("?") : who) +
                 " did not finish within " + std::to_string(config_.stall_timeout_s) + " s";
        spdlog::error("scheduler: {}", result);
        stop(result);
        return result;
      }
    }
    // Book-keeping of what ran; trace in table order.
    for (auto& tp : tasks_) {
      Task& task = *tp;
      if (!task.ran_this_tick) continue;
      if (config_.trace) trace_.push_back({t, task.index, task.runs - 1});
      if (task.spec.trigger == Trigger::Periodic) {
        const std::uint64_t k0 = task.k;
        std::uint64_t k = task.k + 1;
        while (dueTime(task, k) <= t) ++k;
        task.k = k;
        if (k - k0 > 1) {
          std::lock_guard<std::mutex> lk(task.perf_mutex);
          task.perf.skipped += k - k0 - 1;
        }
      } else {
        task.seen_version = task.pending_version;
      }
    }
    for (auto& th : threads_) {
      th->free_at = th->charged > 0 ? t + (th->charged + tick - 1) / tick * tick : t;
    }
    for (auto* c : channels_) c->commit();

    // The next tick: the earliest due time, data or end of a busy period.
    TimeNs next = std::numeric_limits<TimeNs>::max();
    for (auto& tp : tasks_) {
      const Task& task = *tp;
      const TimeNs free_at = threads_[task.thread]->free_at;
      TimeNs cand = std::numeric_limits<TimeNs>::max();
      if (task.spec.trigger == Trigger::Periodic) {
        cand = std::max(dueTime(task, task.k), free_at);
      } else if (task.spec.on->version() > task.seen_version) {
        cand = std::max(t + tick, free_at);
      }
      next = std::min(next, cand);
    }
    if (next == std::numeric_limits<TimeNs>::max()) break;  // nothing will ever be due
    t = std::max(next, t + tick);
  }
  if (!stop_.load()) lockstep_clock_->advanceTo(std::min(t, until));
  for (auto& th : threads_) {
    {
      std::lock_guard<std::mutex> lk(th->m);
      th->quit = true;
    }
    th->cv.notify_all();
    th->th.join();
  }
  std::lock_guard<std::mutex> lk(stop_mutex_);
  return stop_reason_;
}

void Scheduler::applyThreadAttributes(const Thread& th) {
  static std::once_flag warn_prio, warn_cpu;
  if (th.spec.priority > 0) {
    sched_param sp{};
    sp.sched_priority = th.spec.priority;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (err != 0) {
      std::call_once(warn_prio, [&] {
        spdlog::warn(
            "scheduler: SCHED_FIFO priority for thread '{}' not permitted ({}); threads run "
            "with the normal policy (grant CAP_SYS_NICE or LimitRTPRIO to enable)",
            th.spec.name, std::strerror(err));
      });
    }
  }
  if (th.spec.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(th.spec.cpu, &set);
    const int err = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    if (err != 0) {
      std::call_once(warn_cpu, [&] {
        spdlog::warn("scheduler: pinning thread '{}' to CPU {} failed ({}); threads float",
                     th.spec.name, th.spec.cpu, std::strerror(err));
      });
    }
  }
}

void Scheduler::realtimeLoop(Thread& th, TimeNs until) {
  pthread_setname_np(pthread_self(), th.spec.name.substr(0, 15).c_str());
  applyThreadAttributes(th);
  const auto* rt = static_cast<const RealtimeClock*>(clock_.get());
  while (!stop_.load()) {
    TimeNs now = clock_->now();
    if (now >= until) break;
    for (int ti : th.tasks) {
      Task& task = *tasks_[ti];
      if (stop_.load()) break;
      if (task.spec.trigger == Trigger::Periodic) {
        const TimeNs due = dueTime(task, task.k);
        if (due > now) continue;
        runTask(task, now, due);
        const std::uint64_t k0 = task.k;
        std::uint64_t k = task.k + 1;
        while (dueTime(task, k) <= now) ++k;
        task.k = k;
        if (k - k0 > 1) {
          std::lock_guard<std::mutex> lk(task.perf_mutex);
          task.perf.skipped += k - k0 - 1;
        }
      } else {
        const std::uint64_t v = task.spec.on->version();
        if (v <= task.seen_version) continue;
        task.seen_version = v;
        runTask(task, now, now);
      }
      if (config_.trace) {
        std::lock_guard<std::mutex> lk(trace_mutex_);
        trace_.push_back({now, task.index, task.runs - 1});
      }
      now = clock_->now();
    }
    // Sleep until the next deadline, or until a channel of ours has data.
    TimeNs deadline = std::min(until, now + 100 * kMillisecond);  // re-check stop regularly
    bool data_pending = false;
    for (int ti : th.tasks) {
      const Task& task = *tasks_[ti];
      if (task.spec.trigger == Trigger::Periodic) {
        deadline = std::min(deadline, dueTime(task, task.k));
      } else if (task.spec.on->version() > task.seen_version) {
        data_pending = true;
      }
    }
    if (data_pending) continue;
    if (!th.has_on_data) {
      clock_->sleepUntil(deadline);
      continue;
    }
    std::unique_lock<std::mutex> lk(th.wm);
    const auto tp = std::chrono::steady_clock::time_point(
        std::chrono::nanoseconds(rt->epochMonotonicNs() + deadline));
    th.wcv.wait_until(lk, tp, [&] { return th.woken || stop_.load(); });
    th.woken = false;
  }
}

std::string Scheduler::runRealtime(TimeNs until) {
  // Channels wake the threads whose on-data tasks they trigger.
  for (auto* c : channels_) {
    std::vector<Thread*> subs;
    for (auto& tp : tasks_) {
      if (tp->spec.on == c) {
        Thread* th = threads_[tp->thread].get();
        if (std::find(subs.begin(), subs.end(), th) == subs.end()) subs.push_back(th);
      }
    }
    if (subs.empty()) continue;
    c->setNotifier([subs] {
      for (Thread* th : subs) {
        {
          std::lock_guard<std::mutex> lk(th->wm);
          th->woken = true;
        }
        th->wcv.notify_one();
      }
    });
  }
  for (auto& tp : threads_) {
    Thread* th = tp.get();
    if (th->tasks.empty()) continue;
    th->th = std::thread([this, th, until] { realtimeLoop(*th, until); });
  }
  for (auto& tp : threads_) {
    if (tp->th.joinable()) tp->th.join();
  }
  for (auto* c : channels_) c->setNotifier(nullptr);
  std::lock_guard<std::mutex> lk(stop_mutex_);
  return stop_reason_;
}

std::vector<TaskPerf> Scheduler::perf() const {
  std::vector<TaskPerf> out;
  out.reserve(tasks_.size());
  for (const auto& t : tasks_) {
    std::lock_guard<std::mutex> lk(t->perf_mutex);
    out.push_back(t->perf);
  }
  return out;
}

bool Scheduler::alive(std::string* why) const {
  const TimeNs now = clock_->now();
  for (const auto& tp : tasks_) {
    const Task& t = *tp;
    const TimeNs since = t.running_since.load();
    const DurationNs stall_limit = std::max<DurationNs>(10 * t.spec.budget_ns, 2 * kSecond);
    if (since >= 0 && now - since > stall_limit) {
      if (why) *why = "task '" + t.spec.name + "' is stuck in a run";
      return false;
    }
    if (t.spec.trigger == Trigger::Periodic) {
      const TimeNs last = t.last_start.load();
      const auto limit = std::max<DurationNs>(static_cast<DurationNs>(3 * t.period_ns), kSecond);
      const TimeNs ref = last >= 0 ? last : 0;
      if (now - ref > limit) {
        if (why) *why = "task '" + t.spec.name + "' has not run for " +
                        std::to_string((now - ref) / kMillisecond) + " ms";
        return false;
      }
    }
  }
  return true;
}

}  // namespace vantage::sched
