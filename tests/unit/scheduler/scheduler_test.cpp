#include "scheduler/scheduler.h"

#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <sstream>
#include <thread>

namespace vantage::sched {
namespace {

TaskSpec periodic(std::string name, std::string thread, double rate_hz, DurationNs budget,
                  std::function<void(TickContext&)> fn) {
  TaskSpec t;
  t.name = std::move(name);
  t.thread = std::move(thread);
  t.trigger = Trigger::Periodic;
  t.rate_hz = rate_hz;
  t.budget_ns = budget;
  t.fn = std::move(fn);
  return t;
}

TaskSpec onData(std::string name, std::string thread, ChannelBase& ch, DurationNs budget,
                std::function<void(TickContext&)> fn) {
  TaskSpec t;
  t.name = std::move(name);
  t.thread = std::move(thread);
  t.trigger = Trigger::OnData;
  t.on = &ch;
  t.budget_ns = budget;
  t.fn = std::move(fn);
  return t;
}

const TaskPerf& perfOf(const std::vector<TaskPerf>& perf, const std::string& name) {
  for (const auto& p : perf) {
    if (p.name == name) return p;
  }
  throw std::runtime_error("no task " + name);
}

// Burns CPU on another thread so the OS scheduling of the task threads varies between runs.
class CpuBurner {
 public:
  explicit CpuBurner(unsigned seed)
      : th_([this, seed] {
          std::mt19937 rng(seed);
          volatile double x = 0;
          while (!stop_.load()) {
            const int n = 1000 + static_cast<int>(rng() % 200000);
            for (int i = 0; i < n; ++i) x = x + 1e-9 * i;
            if (rng() % 4 == 0) std::this_thread::yield();
          }
        }) {}
  ~CpuBurner() {
    stop_.store(true);
    th_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread th_;
};

// The determinism table of the issue: 100, 10 and 7 Hz tasks and an on-data task on three
// threads, exchanging data through channels. Each task logs what it saw into its own log.
std::string runDeterminismTable(unsigned burner_seed) {
  CpuBurner burner(burner_seed);
  Scheduler s({ClockKind::Lockstep, 1000, 60, true});
  s.addThread({"fast"});
  s.addThread({"slow"});
  s.addThread({"io"});
  Latest<std::int64_t> counter("counter");
  Latest<std::int64_t> mixed("mixed");
  BoundedQueue<std::int64_t> queue("queue", 4);
  s.addChannel(counter);
  s.addChannel(mixed);
  s.addChannel(queue);
  std::vector<std::string> log_a, log_b, log_c, log_d;
  std::int64_t n = 0;
  s.addTask(periodic("a100", "fast", 100, 0, [&](TickContext& c) {
    counter.write(++n * 3 + c.now / kMillisecond);
    log_a.push_back(std::to_string(c.now) + ":" + std::to_string(n));
  }));
  s.addTask(periodic("b10", "slow", 10, 0, [&](TickContext& c) {
    auto v = counter.read();
    const std::int64_t x = v ? *v : -1;
    mixed.write(x * 7 + static_cast<std::int64_t>(c.run));
    queue.push(x);
    log_b.push_back(std::to_string(c.now) + ":" + std::to_string(x));
  }));
  s.addTask(periodic("c7", "io", 7, 0, [&](TickContext& c) {
    auto a = counter.read();
    auto b = mixed.read();
    queue.push((a ? *a : -1) + (b ? *b : -1));
    log_c.push_back(std::to_string(c.now) + ":" + std::to_string(a ? *a : -1) + "," +
                    std::to_string(b ? *b : -1));
  }));
  s.addTask(onData("d_on_queue", "fast", queue, 0, [&](TickContext& c) {
    std::vector<std::int64_t> items;
    queue.drain(items);
    std::string line = std::to_string(c.now) + ":";
    for (auto i : items) line += std::to_string(i) + " ";
    log_d.push_back(line);
  }));
  // A task with a latency, on its own thread, whose wall-clock duration varies from run to run.
  s.addThread({"slowpoke"});
  std::vector<std::string> log_e;
  std::mt19937 jitter(burner_seed);
  TaskSpec e = periodic("e_latency", "slowpoke", 5, 0, [&](TickContext& c) {
    std::this_thread::sleep_for(std::chrono::microseconds(jitter() % 3000));
    auto a = counter.read();
    queue.push(a ? -*a : 0);
    log_e.push_back(std::to_string(c.now) + ":" + std::to_string(a ? *a : -1));
  });
  e.latency_ns = 30 * kMillisecond;
  s.addTask(e);
  EXPECT_EQ(s.run(10 * kSecond), "");
  std::ostringstream out;
  for (const auto& e : s.trace()) out << e.t << ' ' << e.task << ' ' << e.run << '\n';
  for (auto* log : {&log_a, &log_b, &log_c, &log_d, &log_e}) {
    for (const auto& l : *log) out << l << '\n';
    out << "--\n";
  }
  return out.str();
}

TEST(LockstepScheduler, SameTableGivesIdenticalEventLogsUnderCpuLoad) {
  const std::string first = runDeterminismTable(1);
  ASSERT_FALSE(first.empty());
  for (unsigned i = 2; i <= 20; ++i) {
    EXPECT_EQ(runDeterminismTable(i), first) << "run " << i << " differs";
  }
}

TEST(LockstepScheduler, OutputsOfATaskWithLatencyAppearThatMuchLater) {
  Scheduler s({ClockKind::Lockstep, 1000, 60, false});
  s.addThread({"slow"});
  s.addThread({"r"});
  Latest<TimeNs> out("out");
  s.addChannel(out);
  TaskSpec w = periodic("writer", "slow", 10, 0, [&](TickContext& c) { out.write(c.now); });
  w.latency_ns = 50 * kMillisecond;
  s.addTask(w);
  std::vector<std::pair<TimeNs, TimeNs>> seen;
  s.addTask(periodic("reader", "r", 100, 0, [&](TickContext& c) {
    auto v = out.read();
    seen.emplace_back(c.now, v ? *v : -1);
  }));
  s.run(200 * kMillisecond);
  // Written at 0 ms, committed at the end of the 50 ms tick: first seen at 60 ms.
  ASSERT_EQ(seen.size(), 20u);
  for (const auto& [t, v] : seen) {
    const TimeNs want =
        t <= 50 * kMillisecond ? -1 : (t <= 150 * kMillisecond ? 0 : 100 * kMillisecond);
    EXPECT_EQ(v, want) << t;
  }
}

TEST(LockstepScheduler, ATaskWithLatencySeesOnlyWhatWasCommittedBeforeItsTick) {
  Scheduler s({ClockKind::Lockstep, 1000, 60, false});
  s.addThread({"fast"});
  s.addThread({"slow"});
  Latest<TimeNs> ticks("ticks");
  BoundedQueue<TimeNs> q("q", 5000);
  s.addChannel(ticks);
  s.addChannel(q);
  s.addTask(periodic("writer", "fast", 1000, 0, [&](TickContext& c) {
    ticks.write(c.now);
    q.push(c.now);
  }));
  TimeNs read_value = -1, read_now = -1;
  std::size_t drained = 0;
  TaskSpec slow = periodic("slow", "slow", 1, 0, [&](TickContext& c) {
    if (c.now == 0) return;
    // The writer's ticks go on meanwhile (this task has a latency): reads must not see them.
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    read_now = c.now;
    read_value = *ticks.read();
    std::vector<TimeNs> items;
    drained = q.drain(items);
  });
  slow.latency_ns = 500 * kMillisecond;
  s.addTask(slow);
  s.run(1200 * kMillisecond);
  EXPECT_EQ(read_now, kSecond);
  EXPECT_EQ(read_value, kSecond - kMillisecond);  // committed at the end of the 999 ms tick
  EXPECT_EQ(drained, 1000u);                      // pushed at 0 … 999 ms
}

TEST(LockstepScheduler, RunsPeriodicTasksAtTheirRates) {
  Scheduler s({ClockKind::Lockstep, 1000, 60, true});
  s.addThread({"t1"});
  s.addThread({"t2"});
  int a = 0, b = 0, c = 0;
  s.addTask(periodic("a", "t1", 100, 0, [&](TickContext&) { ++a; }));
  s.addTask(periodic("b", "t2", 10, 0, [&](TickContext&) { ++b; }));
  s.addTask(periodic("c", "t2", 7, 0, [&](TickContext&) { ++c; }));
  s.run(10 * kSecond);
  EXPECT_EQ(a, 1000);
  EXPECT_EQ(b, 100);
  EXPECT_EQ(c, 70);  // due at round(k / 7 s) on the 1 ms grid, k = 0..69
  const auto perf = s.perf();
  EXPECT_EQ(perfOf(perf, "a").slips, 0u);
  EXPECT_EQ(perfOf(perf, "c").overruns, 0u);
}

TEST(LockstepScheduler, TaskSeesOnlyValuesCommittedBeforeItsTick) {
  Scheduler s({ClockKind::Lockstep, 1000, 60, false});
  s.addThread({"w"});
  s.addThread({"r"});
  Latest<TimeNs> ch("ch");
  s.addChannel(ch);
  std::vector<std::pair<TimeNs, TimeNs>> seen;  // (reader now, value read)
  s.addTask(periodic("writer", "w", 100, 0, [&](TickContext& c) { ch.write(c.now); }));
  s.addTask(periodic("reader", "r", 100, 0, [&](TickContext& c) {
    auto v = ch.read();
    seen.emplace_back(c.now, v ? *v : -1);
  }));
  s.run(50 * kMillisecond);
  ASSERT_EQ(seen.size(), 5u);
  EXPECT_EQ(seen[0].second, -1);  // the writer's first value is not visible in its own tick
  for (std::size_t i = 1; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].second, seen[i - 1].first);  // always the previous tick's value
  }
}

TEST(LockstepScheduler, OnDataTaskRunsOneTickAfterTheCommit) {
  Scheduler s({ClockKind::Lockstep, 1000, 60, false});
  s.addThread({"p"});
  s.addThread({"c"});
  BoundedQueue<int> q("q", 8);
  std::vector<TimeNs> runs;
  std::vector<int> got;
  s.addTask(
      periodic("producer", "p", 10, 0, [&](TickContext& c) { q.push(static_cast<int>(c.run)); }));
  s.addTask(onData("consumer", "c", q, 0, [&](TickContext& c) {
    runs.push_back(c.now);
    while (auto v = q.pop()) got.push_back(*v);
  }));
  s.run(350 * kMillisecond);
  EXPECT_EQ(runs, (std::vector<TimeNs>{1 * kMillisecond, 101 * kMillisecond, 201 * kMillisecond,
                                       301 * kMillisecond}));
  EXPECT_EQ(got, (std::vector<int>{0, 1, 2, 3}));
}

TEST(LockstepScheduler, CountsAnOverrunForEveryRunPastItsBudget) {
  Scheduler s({ClockKind::Lockstep, 1000, 60, false});
  s.addThread({"t"});
  s.addThread({"u"});
  s.addTask(periodic("charged", "t", 10, 1 * kMillisecond,
                     [](TickContext& c) { c.charge(2 * kMillisecond); }));
  s.addTask(periodic("busy", "u", 10, 1 * kMillisecond, [](TickContext&) {
    const TimeNs t0 = threadCpuNs();
    while (threadCpuNs() - t0 < 3 * kMillisecond) {
    }
  }));
  s.addTask(periodic("quick", "u", 10, 100 * kMillisecond, [](TickContext&) {}));
  s.run(1 * kSecond);
  const auto perf = s.perf();
  EXPECT_EQ(perfOf(perf, "charged").runs, 10u);
  EXPECT_EQ(perfOf(perf, "charged").overruns, 10u);
  EXPECT_EQ(perfOf(perf, "busy").runs, 10u);
  EXPECT_EQ(perfOf(perf, "busy").overruns, 10u);
  EXPECT_GE(perfOf(perf, "busy").exec.quantile(0.5), 3 * kMillisecond);
  EXPECT_EQ(perfOf(perf, "quick").overruns, 0u);
}

TEST(LockstepScheduler, CountsSlipsOfATaskStarvedBySlowOneOnItsThread) {
  Scheduler s({ClockKind::Lockstep, 1000, 60, true});
  s.addThread({"shared"});
  s.addThread({"other"});
  std::vector<TimeNs> fast_starts;
  s.addTask(periodic("slow", "shared", 1, 100 * kMillisecond,
                     [](TickContext& c) { c.charge(250 * kMillisecond); }));
  s.addTask(periodic("fast", "shared", 100, 1 * kMillisecond,
                     [&](TickContext& c) { fast_starts.push_back(c.now); }));
  s.addTask(periodic("alone", "other", 100, 1 * kMillisecond, [](TickContext&) {}));
  s.run(2 * kSecond);
  const auto perf = s.perf();
  // slow runs at 0 s and 1 s and keeps the thread busy 250 ms each time; fast, behind it in the
  // table, starts at 250 ms and 1250 ms — two slips — and skips the due times it missed.
  EXPECT_EQ(perfOf(perf, "slow").runs, 2u);
  EXPECT_EQ(perfOf(perf, "slow").overruns, 2u);
  EXPECT_EQ(perfOf(perf, "fast").slips, 2u);
  EXPECT_EQ(perfOf(perf, "fast").runs, 150u);
  EXPECT_EQ(perfOf(perf, "fast").skipped, 50u);  // 25 due times missed each time
  ASSERT_FALSE(fast_starts.empty());
  EXPECT_EQ(fast_starts.front(), 250 * kMillisecond);
  EXPECT_EQ(fast_starts[1], 260 * kMillisecond);
  EXPECT_EQ(perfOf(perf, "alone").slips, 0u);
  EXPECT_EQ(perfOf(perf, "alone").runs, 200u);
}

TEST(LockstepScheduler, StopRequestedByATaskEndsTheRunWithItsReason) {
  Scheduler s({ClockKind::Lockstep, 1000, 60, false});
  s.addThread({"t"});
  int runs = 0;
  s.addTask(periodic("stopper", "t", 100, 0, [&](TickContext& c) {
    if (++runs == 5) c.requestStop("mission complete");
  }));
  EXPECT_EQ(s.run(10 * kSecond), "mission complete");
  EXPECT_EQ(runs, 5);
  EXPECT_EQ(s.now(), 40 * kMillisecond);
}

TEST(LockstepScheduler, ATaskThatThrowsStopsTheRunNamingTheTask) {
  Scheduler s({ClockKind::Lockstep, 1000, 60, false});
  s.addThread({"t"});
  s.addTask(
      periodic("broken", "t", 10, 0, [](TickContext&) { throw std::runtime_error("bad input"); }));
  EXPECT_EQ(s.run(kSecond), "task 'broken' failed: bad input");
}

TEST(LockstepScheduler, AStuckTaskStopsTheRunAfterTheStallTimeout) {
  Scheduler s({ClockKind::Lockstep, 1000, 0.2, false});
  s.addThread({"t"});
  auto release = std::make_shared<std::atomic<bool>>(false);
  s.addTask(periodic("hang", "t", 10, 0, [release](TickContext&) {
    while (!release->load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }));
  const std::string why = s.run(kSecond);
  EXPECT_EQ(why, "lockstep stall: task(s) hang did not finish within 0.2 s");
  release->store(true);  // the detached thread finishes on its own state
}

TEST(Scheduler, RejectsBadTableEntries) {
  Scheduler s;
  s.addThread({"t"});
  EXPECT_THROW(s.addThread({"t"}), std::invalid_argument);
  EXPECT_THROW(s.addTask(periodic("x", "nope", 10, 0, [](TickContext&) {})), std::invalid_argument);
  EXPECT_THROW(s.addTask(periodic("x", "t", 0, 0, [](TickContext&) {})), std::invalid_argument);
  TaskSpec no_channel = periodic("y", "t", 1, 0, [](TickContext&) {});
  no_channel.trigger = Trigger::OnData;
  EXPECT_THROW(s.addTask(no_channel), std::invalid_argument);
  s.addTask(periodic("z", "t", 1, 0, [](TickContext&) {}));
  EXPECT_THROW(s.addTask(periodic("z", "t", 1, 0, [](TickContext&) {})), std::invalid_argument);
  EXPECT_THROW(s.addThread({"p", 120, -1}), std::invalid_argument);
}

TEST(Scheduler, AliveUntilAPeriodicTaskStopsRunning) {
  Scheduler s({ClockKind::Lockstep, 1000, 60, false});
  s.addThread({"t"});
  s.addThread({"w"});
  bool alive_at_1s = false;
  bool alive_at_3s = true;
  std::string why;
  s.addTask(periodic("stops_at_1s", "t", 10, 0, [&](TickContext& c) {
    if (c.now >= kSecond) c.charge(10 * kSecond);  // hogs its thread from 1 s on
  }));
  s.addTask(periodic("watch", "w", 2, 0, [&](TickContext& c) {
    if (c.now == kSecond) alive_at_1s = s.alive();
    if (c.now == 3 * kSecond) alive_at_3s = s.alive(&why);
  }));
  s.run(3500 * kMillisecond);
  EXPECT_TRUE(alive_at_1s);
  EXPECT_FALSE(alive_at_3s);
  EXPECT_NE(why.find("stops_at_1s"), std::string::npos) << why;
}

TEST(RealtimeScheduler, RunsPeriodicAndOnDataTasksOnTheMonotonicClock) {
  // run(until) is in clock time, whose epoch is the scheduler's construction: take t0 first.
  const TimeNs t0 = monotonicNs();
  Scheduler s({ClockKind::Realtime, 1000, 60, false});
  s.addThread({"a"});
  s.addThread({"b", 10, -1});  // SCHED_FIFO may not be permitted: falls back with a warning
  BoundedQueue<int> q("q", 64);
  std::atomic<int> produced{0}, consumed{0};
  std::atomic<TimeNs> max_late{0};
  s.addTask(periodic("producer", "a", 100, 5 * kMillisecond, [&](TickContext& c) {
    q.push(produced.fetch_add(1));
    max_late.store(std::max(max_late.load(), c.now - c.due));
  }));
  s.addTask(onData("consumer", "b", q, 5 * kMillisecond, [&](TickContext&) {
    while (q.pop()) consumed.fetch_add(1);
  }));
  s.run(300 * kMillisecond);
  const TimeNs wall = monotonicNs() - t0;
  EXPECT_GE(wall, 300 * kMillisecond);
  EXPECT_GE(s.now(), 300 * kMillisecond);
  EXPECT_LT(wall, 2 * kSecond);
  // 30 due times in 300 ms; a loaded machine may skip some, never run more.
  EXPECT_GE(produced.load(), 5);
  EXPECT_LE(produced.load(), 30);
  EXPECT_EQ(consumed.load(), produced.load());  // every push reached the on-data task
}

}  // namespace
}  // namespace vantage::sched
