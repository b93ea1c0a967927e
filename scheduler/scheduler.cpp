#include "scheduler/scheduler.h"

#include <pthread.h>
#include <sched.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace vantage::sched {
namespace {

struct Task {
  int index = 0;
  int thread = 0;
  TaskSpec spec;
  double period_ns = 0;  // exact period (periodic)
  // Scheduling state. Lockstep: touched by the scheduler thread between ticks only.
  // Realtime: touched by the owning thread only.
  std::uint64_t k = 0;             // index of the next due time
  std::uint64_t seen_version = 0;  // on-data: channel version already handled
  std::uint64_t pending_version = 0;
  std::uint64_t runs = 0;        // runs completed (the running one excluded)
  std::uint64_t dispatched = 0;  // runs started (lockstep book-keeping, deterministic)
  bool ran_this_tick = false;
  // Counters, read concurrently by perf() and alive().
  mutable std::mutex perf_mutex;
  TaskPerf perf;
  std::atomic<TimeNs> last_start{-1};
  std::atomic<TimeNs> running_since{-1};
};

struct Thread {
  int index = 0;
  ThreadSpec spec;
  std::vector<int> tasks;  // in table order
  bool has_on_data = false;
  std::thread th;
  // Lockstep hand-off: the scheduler posts a batch, the thread runs it and reports back.
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::pair<int, TimeNs>> work;  // (task, due)
  bool has_work = false;                     // a batch is posted and not yet taken
  bool busy = false;                         // the thread is inside a batch
  bool quit = false;
  DurationNs charged = 0;
  TimeNs free_at = 0;
  std::size_t sync_count = 0;   // the batch's first sync_count entries are ordinary tasks
  TimeNs async_commit_at = -1;  // >= 0 while the batch's latency tasks are in flight
  bool async_done = false;
  // Realtime wake-ups from channels.
  std::mutex wm;
  std::condition_variable wcv;
  bool woken = false;
};

}  // namespace

struct Scheduler::State {
  SchedulerConfig config;
  std::unique_ptr<Clock> clock;
  LockstepClock* lockstep_clock = nullptr;
  std::vector<std::unique_ptr<Thread>> threads;
  std::vector<std::unique_ptr<Task>> tasks;
  std::vector<std::string> task_names;
  std::vector<ChannelBase*> channels;
  std::vector<TraceEvent> trace;
  std::mutex trace_mutex;
  std::atomic<bool> stop{false};
  std::mutex stop_mutex;
  std::string stop_reason;
  bool ran = false;
  // Lockstep tick completion.
  std::mutex done_m;
  std::condition_variable done_cv;
  int remaining = 0;

  bool lockstep() const { return config.clock == ClockKind::Lockstep; }

  TimeNs tickNs() const { return static_cast<TimeNs>(std::llround(1e9 / config.tick_hz)); }

  TimeNs dueTime(const Task& t, std::uint64_t k) const {
    const auto exact = static_cast<TimeNs>(std::llround(static_cast<double>(k) * t.period_ns));
    if (!lockstep()) return exact;
    const TimeNs tick = tickNs();
    return (exact + tick - 1) / tick * tick;  // due times sit on the tick grid
  }

  void requestStop(const std::string& reason) {
    {
      std::lock_guard<std::mutex> lk(stop_mutex);
      if (!stop.load() && stop_reason.empty()) stop_reason = reason;
    }
    stop.store(true);
    for (auto& t : threads) {
      {
        std::lock_guard<std::mutex> lk(t->wm);
        t->woken = true;
      }
      t->wcv.notify_all();
    }
  }

  // Advances a periodic task past the due times at or before `now`, counting skipped ones.
  void advancePeriodic(Task& task, TimeNs now) {
    const std::uint64_t k0 = task.k;
    std::uint64_t k = task.k + 1;
    while (dueTime(task, k) <= now) ++k;
    task.k = k;
    if (k - k0 > 1) {
      std::lock_guard<std::mutex> lk(task.perf_mutex);
      task.perf.skipped += k - k0 - 1;
    }
  }

  void runTask(Task& task, TimeNs now, TimeNs due, Scheduler* owner, TimeNs commit_at = 0) {
    TickContext ctx;
    ctx.now = now;
    ctx.due = due;
    ctx.run = task.runs;
    ctx.period = static_cast<DurationNs>(std::llround(task.period_ns));
    ctx.scheduler_ = owner;
    WriterContext& w = currentWriter();
    w.task_index = task.index;
    w.lockstep = lockstep();
    w.sequence = 0;
    w.commit_at = commit_at;
    w.view_time = lockstep() ? now : kForever;
    task.last_start.store(now);
    task.running_since.store(now);
    const TimeNs t0 = lockstep() ? threadCpuNs() : monotonicNs();
    try {
      task.spec.fn(ctx);
    } catch (const std::exception& e) {
      requestStop("task '" + task.spec.name + "' failed: " + e.what());
    } catch (...) {
      requestStop("task '" + task.spec.name + "' failed with an unknown exception");
    }
    const DurationNs exec = (lockstep() ? threadCpuNs() : monotonicNs()) - t0;
    task.running_since.store(-1);
    w.task_index = -1;
    w.lockstep = false;
    w.view_time = kForever;
    ++task.runs;
    {
      std::lock_guard<std::mutex> lk(task.perf_mutex);
      TaskPerf& p = task.perf;
      ++p.runs;
      p.exec.add(exec);
      const DurationNs used = lockstep() ? std::max(exec, ctx.charged()) : exec;
      if (task.spec.budget_ns > 0 && used > task.spec.budget_ns) ++p.overruns;
      if (task.spec.trigger == Trigger::Periodic && now - due >= ctx.period) ++p.slips;
    }
    // A run with a latency keeps its thread busy for that latency; charges count for the
    // ordinary runs of a tick only (the scheduler resets them between ticks).
    if (lockstep() && commit_at == now) threads[task.thread]->charged += ctx.charged();
  }
};

void TickContext::requestStop(const std::string& reason) {
  if (scheduler_) scheduler_->stop(reason);
}

Scheduler::Scheduler(SchedulerConfig config) : st_(std::make_shared<State>()) {
  st_->config = std::move(config);
  if (st_->config.clock == ClockKind::Lockstep) {
    if (!(st_->config.tick_hz > 0)) throw std::invalid_argument("scheduler: tick_hz must be > 0");
    auto c = std::make_unique<LockstepClock>();
    st_->lockstep_clock = c.get();
    st_->clock = std::move(c);
  } else {
    st_->clock = std::make_unique<RealtimeClock>();
  }
}

Scheduler::~Scheduler() {
  State& s = *st_;
  for (auto& t : s.threads) {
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
  for (auto* c : s.channels) c->setNotifier(nullptr);
  for (auto& t : s.threads) {
    if (!t->th.joinable()) continue;
    // A thread stuck inside a task (lockstep stall) cannot be joined: it keeps its own
    // reference to the state and frees it when (if ever) it returns.
    bool busy = false;
    {
      std::lock_guard<std::mutex> lk(t->m);
      busy = t->busy || t->has_work;
    }
    if (busy) {
      t->th.detach();
    } else {
      t->th.join();
    }
  }
}

const Clock& Scheduler::clock() const { return *st_->clock; }
ClockKind Scheduler::kind() const { return st_->config.clock; }
bool Scheduler::stopping() const { return st_->stop.load(); }
const std::vector<TraceEvent>& Scheduler::trace() const { return st_->trace; }
const std::vector<std::string>& Scheduler::taskNames() const { return st_->task_names; }

void Scheduler::addThread(const ThreadSpec& spec) {
  State& s = *st_;
  if (s.ran) throw std::logic_error("scheduler: addThread after run()");
  if (spec.name.empty()) throw std::invalid_argument("scheduler: a thread needs a name");
  for (const auto& t : s.threads) {
    if (t->spec.name == spec.name) {
      throw std::invalid_argument("scheduler: thread '" + spec.name + "' declared twice");
    }
  }
  if (spec.priority < 0 || spec.priority > 99) {
    throw std::invalid_argument("scheduler: thread '" + spec.name + "': priority " +
                                std::to_string(spec.priority) + " is outside 0..99");
  }
  auto t = std::make_unique<Thread>();
  t->index = static_cast<int>(s.threads.size());
  t->spec = spec;
  s.threads.push_back(std::move(t));
}

void Scheduler::addChannel(ChannelBase& channel) {
  auto& ch = st_->channels;
  if (std::find(ch.begin(), ch.end(), &channel) == ch.end()) ch.push_back(&channel);
}

void Scheduler::addTask(TaskSpec spec) {
  State& s = *st_;
  if (s.ran) throw std::logic_error("scheduler: addTask after run()");
  const std::string who = "scheduler: task '" + spec.name + "'";
  if (spec.name.empty()) throw std::invalid_argument("scheduler: a task needs a name");
  for (const auto& n : s.task_names) {
    if (n == spec.name) throw std::invalid_argument(who + " declared twice");
  }
  if (!spec.fn) throw std::invalid_argument(who + " has no body");
  int thread = -1;
  for (const auto& t : s.threads) {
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
  if (spec.latency_ns < 0) throw std::invalid_argument(who + ": latency must be >= 0");
  auto t = std::make_unique<Task>();
  t->index = static_cast<int>(s.tasks.size());
  t->thread = thread;
  t->period_ns = spec.trigger == Trigger::Periodic ? 1e9 / spec.rate_hz : 0.0;
  t->perf.name = spec.name;
  t->perf.thread = spec.thread;
  t->perf.rate_hz = spec.trigger == Trigger::Periodic ? spec.rate_hz : 0.0;
  t->perf.budget_ns = spec.budget_ns;
  if (spec.on) {
    addChannel(*spec.on);
    s.threads[thread]->has_on_data = true;
  }
  t->spec = std::move(spec);
  s.threads[thread]->tasks.push_back(t->index);
  s.task_names.push_back(t->spec.name);
  s.tasks.push_back(std::move(t));
}

void Scheduler::stop(const std::string& reason) { st_->requestStop(reason); }

std::string Scheduler::run(TimeNs until) {
  if (st_->ran) throw std::logic_error("scheduler: run() may be called once");
  st_->ran = true;
  if (st_->tasks.empty()) return "no tasks";
  return st_->lockstep() ? runLockstep(until) : runRealtime(until);
}

std::string Scheduler::runLockstep(TimeNs until) {
  State& s = *st_;
  const TimeNs tick = s.tickNs();

  // One real thread per declared thread; each runs the batches it is handed.
  for (auto& tp : s.threads) {
    Thread* th = tp.get();
    th->th = std::thread([st = st_, th, self = this] {
      pthread_setname_np(pthread_self(), th->spec.name.substr(0, 15).c_str());
      for (;;) {
        std::vector<std::pair<int, TimeNs>> work;
        {
          std::unique_lock<std::mutex> lk(th->m);
          th->cv.wait(lk, [th] { return th->has_work || th->quit; });
          if (!th->has_work) return;
          work = th->work;
          th->has_work = false;  // taken: the scheduler may post the next batch any time now
          th->busy = true;
        }
        const TimeNs now = st->lockstep_clock->now();
        std::size_t sync_count = 0;
        TimeNs commit_at = now;
        {
          std::lock_guard<std::mutex> lk(th->m);
          sync_count = th->sync_count;
          commit_at = th->async_commit_at;
        }
        // Ordinary tasks first; the tick waits for them only.
        for (std::size_t i = 0; i < sync_count; ++i) {
          if (th->charged > 0) break;  // the thread is busy: the rest start late
          Task& task = *st->tasks[work[i].first];
          task.ran_this_tick = true;
          st->runTask(task, now, work[i].second, self, now);
        }
        {
          std::lock_guard<std::mutex> lk(st->done_m);
          --st->remaining;
        }
        st->done_cv.notify_one();
        // Then the tasks with a latency, while the following ticks go on.
        for (std::size_t i = sync_count; i < work.size(); ++i) {
          Task& task = *st->tasks[work[i].first];
          st->runTask(task, now, work[i].second, self, commit_at);
        }
        {
          std::lock_guard<std::mutex> lk(th->m);
          th->busy = false;
          th->async_done = true;
        }
        { std::lock_guard<std::mutex> lk(st->done_m); }
        st->done_cv.notify_all();
      }
    });
  }

  TimeNs t = 0;
  const auto stall = std::chrono::milliseconds(
      static_cast<long long>(std::max(0.001, s.config.stall_timeout_s) * 1000.0));
  while (!s.stop.load() && t < until) {
    s.lockstep_clock->advanceTo(t);
    // Collect the due tasks of every free thread, in table order.
    for (auto& th : s.threads) {
      th->work.clear();
      th->charged = 0;
    }
    for (auto& tp : s.tasks) {
      Task& task = *tp;
      task.ran_this_tick = false;
      Thread& th = *s.threads[task.thread];
      if (th.free_at > t || th.async_commit_at >= 0) continue;
      if (task.spec.trigger == Trigger::Periodic) {
        const TimeNs due = s.dueTime(task, task.k);
        if (due <= t) th.work.emplace_back(task.index, due);
      } else {
        const std::uint64_t v = task.spec.on->version();
        if (v > task.seen_version) {
          task.pending_version = v;
          th.work.emplace_back(task.index, t);
        }
      }
    }
    // Within a thread's batch: ordinary tasks first, then those with a latency (both in
    // table order); the latency ones commit together at the largest of their latencies.
    int batches = 0;
    for (auto& th : s.threads) {
      if (th->work.empty()) continue;
      ++batches;
      std::stable_partition(th->work.begin(), th->work.end(),
                            [&](const auto& w) { return s.tasks[w.first]->spec.latency_ns == 0; });
      std::size_t sync_count = 0;
      DurationNs latency = 0;
      for (const auto& w : th->work) {
        const DurationNs l = s.tasks[w.first]->spec.latency_ns;
        if (l == 0) ++sync_count;
        latency = std::max(latency, l);
      }
      const bool async = sync_count < th->work.size();
      std::lock_guard<std::mutex> lk(th->m);
      th->sync_count = sync_count;
      th->async_commit_at = async ? t + (latency + tick - 1) / tick * tick : -1;
      th->async_done = false;
    }
    {
      std::lock_guard<std::mutex> lk(s.done_m);
      s.remaining = batches;
    }
    for (auto& th : s.threads) {
      if (th->work.empty()) continue;
      {
        std::lock_guard<std::mutex> lk(th->m);
        th->has_work = true;
      }
      th->cv.notify_one();
    }
    {
      std::unique_lock<std::mutex> lk(s.done_m);
      if (!s.done_cv.wait_for(lk, stall, [&] { return s.remaining == 0; })) {
        std::string who;
        for (auto& tp : s.tasks) {
          if (tp->running_since.load() >= 0) who += (who.empty() ? "" : ", ") + tp->spec.name;
        }
        char secs[32];
        std::snprintf(secs, sizeof secs, "%g", s.config.stall_timeout_s);
        const std::string result = "lockstep stall: task(s) " +
                                   (who.empty() ? std::string("?") : who) +
                                   " did not finish within " + secs + " s";
        spdlog::error("scheduler: {}", result);
        s.requestStop(result);
        // Threads that finished their batch are released; stuck ones are detached later.
        return result;
      }
    }
    // Tasks with a latency were dispatched (they run on): book-keep them with the others.
    for (auto& th : s.threads) {
      for (std::size_t i = th->sync_count; i < th->work.size(); ++i) {
        s.tasks[th->work[i].first]->ran_this_tick = true;
      }
    }
    // Book-keeping of what ran; trace in table order.
    for (auto& tp : s.tasks) {
      Task& task = *tp;
      if (!task.ran_this_tick) continue;
      if (s.config.trace) s.trace.push_back({t, task.index, task.dispatched});
      ++task.dispatched;
      if (task.spec.trigger == Trigger::Periodic) {
        s.advancePeriodic(task, t);
      } else {
        task.seen_version = task.pending_version;
      }
    }
    for (auto& th : s.threads) {
      if (th->work.empty()) continue;  // an idle thread keeps its busy period
      th->free_at = th->charged > 0 ? t + (th->charged + tick - 1) / tick * tick : t;
      if (th->async_commit_at >= 0) th->free_at = std::max(th->free_at, th->async_commit_at);
      th->work.resize(th->sync_count);  // the latency part is now the thread's own business
    }
    // End of tick: runs with a latency due now must have finished; then everything due
    // becomes visible, stamped with this tick.
    for (auto& th : s.threads) {
      if (th->async_commit_at < 0 || th->async_commit_at > t) continue;
      std::unique_lock<std::mutex> lk(s.done_m);
      const bool ok = s.done_cv.wait_for(lk, stall, [&] {
        std::lock_guard<std::mutex> tl(th->m);
        return th->async_done;
      });
      if (!ok) {
        const std::string result = "lockstep stall: a task on thread '" + th->spec.name +
                                   "' did not finish within its latency plus the stall timeout";
        spdlog::error("scheduler: {}", result);
        lk.unlock();
        s.requestStop(result);
        return result;
      }
      th->async_commit_at = -1;
    }
    for (auto* c : s.channels) c->commit(t);

    // The next tick: the earliest due time, data or end of a busy period.
    TimeNs next = std::numeric_limits<TimeNs>::max();
    for (auto& tp : s.tasks) {
      const Task& task = *tp;
      const TimeNs free_at = s.threads[task.thread]->free_at;
      TimeNs cand = std::numeric_limits<TimeNs>::max();
      if (task.spec.trigger == Trigger::Periodic) {
        cand = std::max(s.dueTime(task, task.k), free_at);
      } else if (task.spec.on->version() > task.seen_version) {
        cand = std::max(t + tick, free_at);
      }
      next = std::min(next, cand);
    }
    for (auto& th : s.threads) {
      if (th->async_commit_at >= 0) next = std::min(next, th->async_commit_at);
    }
    if (next == std::numeric_limits<TimeNs>::max()) break;  // nothing will ever be due
    t = std::max(next, t + tick);
  }
  if (!s.stop.load()) s.lockstep_clock->advanceTo(std::min(t, until));
  // Runs still in flight finish; their outputs are committed for whoever reads after the run.
  for (auto& th : s.threads) {
    if (th->async_commit_at < 0) continue;
    std::unique_lock<std::mutex> lk(s.done_m);
    s.done_cv.wait_for(lk, stall, [&] {
      std::lock_guard<std::mutex> tl(th->m);
      return th->async_done;
    });
  }
  for (auto* c : s.channels) c->commit(kForever - 1);
  for (auto& th : s.threads) {
    {
      std::lock_guard<std::mutex> lk(th->m);
      th->quit = true;
    }
    th->cv.notify_all();
    th->th.join();
  }
  std::lock_guard<std::mutex> lk(s.stop_mutex);
  return s.stop_reason;
}

namespace {

void applyThreadAttributes(const Thread& th) {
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

}  // namespace

std::string Scheduler::runRealtime(TimeNs until) {
  State& s = *st_;
  // Channels wake the threads whose on-data tasks they trigger.
  for (auto* c : s.channels) {
    std::vector<Thread*> subs;
    for (auto& tp : s.tasks) {
      if (tp->spec.on == c) {
        Thread* th = s.threads[tp->thread].get();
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
  const auto* rt = static_cast<const RealtimeClock*>(s.clock.get());
  for (auto& tp : s.threads) {
    Thread* th = tp.get();
    if (th->tasks.empty()) continue;
    th->th = std::thread([&s, th, until, rt, self = this] {
      pthread_setname_np(pthread_self(), th->spec.name.substr(0, 15).c_str());
      applyThreadAttributes(*th);
      while (!s.stop.load()) {
        TimeNs now = s.clock->now();
        if (now >= until) break;
        for (int ti : th->tasks) {
          Task& task = *s.tasks[ti];
          if (s.stop.load()) break;
          if (task.spec.trigger == Trigger::Periodic) {
            const TimeNs due = s.dueTime(task, task.k);
            if (due > now) continue;
            s.runTask(task, now, due, self);
            s.advancePeriodic(task, now);
          } else {
            const std::uint64_t v = task.spec.on->version();
            if (v <= task.seen_version) continue;
            task.seen_version = v;
            s.runTask(task, now, now, self);
          }
          if (s.config.trace) {
            std::lock_guard<std::mutex> lk(s.trace_mutex);
            s.trace.push_back({now, task.index, task.runs - 1});
          }
          now = s.clock->now();
        }
        // Sleep until the next deadline, or until a channel of ours has data.
        TimeNs deadline = std::min(until, now + 100 * kMillisecond);  // re-check stop
        bool data_pending = false;
        for (int ti : th->tasks) {
          const Task& task = *s.tasks[ti];
          if (task.spec.trigger == Trigger::Periodic) {
            deadline = std::min(deadline, s.dueTime(task, task.k));
          } else if (task.spec.on->version() > task.seen_version) {
            data_pending = true;
          }
        }
        if (data_pending) continue;
        if (!th->has_on_data) {
          s.clock->sleepUntil(deadline);
          continue;
        }
        std::unique_lock<std::mutex> lk(th->wm);
        const auto tp = std::chrono::steady_clock::time_point(
            std::chrono::nanoseconds(rt->epochMonotonicNs() + deadline));
        th->wcv.wait_until(lk, tp, [&] { return th->woken || s.stop.load(); });
        th->woken = false;
      }
    });
  }
  for (auto& tp : s.threads) {
    if (tp->th.joinable()) tp->th.join();
  }
  for (auto* c : s.channels) c->setNotifier(nullptr);
  std::lock_guard<std::mutex> lk(s.stop_mutex);
  return s.stop_reason;
}

std::vector<TaskPerf> Scheduler::perf() const {
  std::vector<TaskPerf> out;
  out.reserve(st_->tasks.size());
  for (const auto& t : st_->tasks) {
    std::lock_guard<std::mutex> lk(t->perf_mutex);
    out.push_back(t->perf);
  }
  return out;
}

bool Scheduler::alive(std::string* why) const {
  const TimeNs now = st_->clock->now();
  for (const auto& tp : st_->tasks) {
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
        if (why) {
          *why = "task '" + t.spec.name + "' has not run for " +
                 std::to_string((now - ref) / kMillisecond) + " ms";
        }
        return false;
      }
    }
  }
  return true;
}

}  // namespace vantage::sched
