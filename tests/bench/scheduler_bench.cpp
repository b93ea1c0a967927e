// Scheduler microbenchmarks: realtime jitter of a 100 Hz task (start time minus due time) over
// 10 s, and the cost of one lockstep tick with tasks on three threads.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "scheduler/scheduler.h"

namespace vantage::sched {
namespace {

void BM_RealtimeJitter100Hz(benchmark::State& state) {
  for (auto _ : state) {
    Scheduler s({ClockKind::Realtime, 1000, 60, false});
    s.addThread({"safety", 50, -1});
    std::vector<double> late_us;
    late_us.reserve(1100);
    TaskSpec t;
    t.name = "safety";
    t.thread = "safety";
    t.rate_hz = 100;
    t.budget_ns = kMillisecond;
    t.fn = [&](TickContext& c) { late_us.push_back(static_cast<double>(c.now - c.due) * 1e-3); };
    s.addTask(t);
    s.run(10 * kSecond);
    std::sort(late_us.begin(), late_us.end());
    auto q = [&](double f) { return late_us[static_cast<std::size_t>(f * (late_us.size() - 1))]; };
    state.counters["runs"] = static_cast<double>(late_us.size());
    state.counters["jitter_p50_us"] = q(0.50);
    state.counters["jitter_p99_us"] = q(0.99);
    state.counters["jitter_max_us"] = late_us.back();
  }
}
BENCHMARK(BM_RealtimeJitter100Hz)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void BM_LockstepTick(benchmark::State& state) {
  for (auto _ : state) {
    Scheduler s({ClockKind::Lockstep, 1000, 60, false});
    s.addThread({"a"});
    s.addThread({"b"});
    s.addThread({"c"});
    Latest<int> ch("ch");
    s.addChannel(ch);
    for (const char* th : {"a", "b", "c"}) {
      TaskSpec t;
      t.name = std::string("t_") + th;
      t.thread = th;
      t.rate_hz = 1000;
      t.fn = [&](TickContext& c) { ch.write(static_cast<int>(c.run)); };
      s.addTask(t);
    }
    s.run(kSecond);  // 1000 ticks
  }
  state.SetItemsProcessed(state.iterations() * 1000);
}
BENCHMARK(BM_LockstepTick)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vantage::sched
