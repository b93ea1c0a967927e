// Planning benchmarks: one full planning cycle (journal → frontiers → regions → PDLS → ATSP →
// A*) on a factory-sized map (45 × 70 × 5 m at 0.1 m) while the robot drives and scans, with
// p50/p99 over the cycles; the ATSP at 50 nodes; one SAESM tick.
//   build/bin/vantage_microbench --benchmark_filter=Planning
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include <time.h>

#include "core/mapping/occupancy_map.h"
#include "core/planning/atsp.h"
#include "core/planning/planner.h"
#include "core/planning/rng.h"
#include "core/planning/saesm.h"

namespace vantage::planning {
namespace {

// A factory hall: outer walls, racks in rows with aisles, machines, pillars.
class Factory {
 public:
  Factory() {
    hall_ = Aabb3::fromMinMax(Vec3(0, 0, 0), Vec3(45, 70, 5));
    auto add = [&](double x0, double y0, double z0, double x1, double y1, double z1) {
      boxes_.push_back(Aabb3::fromMinMax(Vec3(x0, y0, z0), Vec3(x1, y1, z1)));
    };
    for (int row = 0; row < 4; ++row) {  // racks along y, x = 6 … 20
      const double x = 6.0 + row * 4.0;
      add(x, 5, 0, x + 1.0, 25, 3.0);
      add(x, 30, 0, x + 1.0, 50, 3.0);
    }
    for (int i = 0; i < 6; ++i) {  // machines on the east side
      const double y = 6.0 + i * 10.0;
      add(28, y, 0, 31, y + 3, 2.0);
      add(36, y + 4, 0, 39, y + 6, 1.5);
    }
    for (double x = 10; x < 45; x += 10) {  // pillars
      for (double y = 10; y < 70; y += 10) add(x - 0.25, y - 0.25, 0, x + 0.25, y + 0.25, 5);
    }
    add(2, 55, 0, 18, 56, 2.5);  // a partition wall
  }

  double cast(const Vec3& p, const Vec3& d) const {
    double t = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (d[a] > 0) t = std::min(t, (hall_.max[a] - p[a]) / d[a]);
      if (d[a] < 0) t = std::min(t, (hall_.min[a] - p[a]) / d[a]);
    }
    for (const Aabb3& b : boxes_) {
      double t0 = 0.0, t1 = t;
      for (int a = 0; a < 3 && t0 <= t1; ++a) {
        if (std::abs(d[a]) < 1e-12) {
          if (p[a] < b.min[a] || p[a] > b.max[a]) t0 = t1 + 1;
          continue;
        }
        double ta = (b.min[a] - p[a]) / d[a], tb = (b.max[a] - p[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (t0 <= t1) t = std::min(t, t0);
    }
    return t;
  }

  // An OS-1-like scan (beams over ±22.5°) from a sensor at (x, y, 0.7).
  void scan(double x, double y, int beams, int columns, std::vector<Vec3f>& o,
            std::vector<Vec3f>& p) const {
    o.clear();
    p.clear();
    const Vec3 s(x, y, 0.7);
    for (int c = 0; c < columns; ++c) {
      const double az = 2.0 * kPi * c / columns;
      for (int b = 0; b < beams; ++b) {
        const double el = (-22.5 + 45.0 * b / (beams - 1)) * kPi / 180.0;
        const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        const double t = std::min(cast(s, d), 30.0);
        o.push_back(s.cast<float>());
        p.push_back((s + t * d).cast<float>());
      }
    }
  }

 private:
  Aabb3 hall_;
  std::vector<Aabb3> boxes_;
};

// The robot's route: up the west aisle, across, down an aisle between the racks.
std::vector<Vec2> route() {
  std::vector<Vec2> r;
  auto leg = [&](Vec2 a, Vec2 b) {
    const int n = static_cast<int>((b - a).norm() / 0.2);  // a scan every 0.2 m (2 m/s, 10 Hz)
    for (int i = 0; i < n; ++i) r.push_back(a + (b - a) * (static_cast<double>(i) / n));
  };
  leg(Vec2(3, 3), Vec2(3, 52));
  leg(Vec2(3, 52), Vec2(24, 52));
  leg(Vec2(24, 52), Vec2(24, 28));
  leg(Vec2(24, 28), Vec2(42, 28));
  return r;
}

RobotProfile husky() {
  RobotProfile r;
  r.name = "husky";
  r.length_m = 0.99;
  r.width_m = 0.67;
  r.height_m = 0.7;
  r.linear_speed_min_mps = 0.5;
  r.linear_speed_max_mps = 2.2;
  r.angular_speed_max_radps = 1.0;
  r.lidar.z_m = 0.7;
  r.camera.z_m = 0.9;
  return r;
}

PlannerConfig factoryConfig() {
  PlannerConfig c;
  c.grid.bounds = BoundsConfig{0, 0, -0.2, 45, 70, 5};
  c.regions.grid_size_m = 15;
  c.regions.lph_half_m = 10;
  c.sensor.range_m = 8;
  return c;
}

// Thread CPU time: on a machine shared with other builds, wall time mostly measures them.
double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

// Scans along the first `prefill` route points go in unmeasured; then every iteration inserts
// the next scan (unmeasured) and runs one planning cycle on the new snapshot (measured).
void BM_PlanningCycleFactory(benchmark::State& state) {
  const Factory world;
  const std::vector<Vec2> r = route();
  mapping::OccupancyMap map;
  Planner planner(factoryConfig(), husky());
  std::vector<Vec3f> o, p;
  const std::size_t prefill = 120;
  for (std::size_t i = 0; i < prefill; ++i) {
    world.scan(r[i].x(), r[i].y(), 128, 512, o, p);
    map.insertScan(o, p);
    if (i % 10 == 0) {
      PlanInput in;
      auto snap = map.snapshot();
      in.map = snap.get();
      in.robot = Pose2{r[i].x(), r[i].y(), kPi / 2};
      in.stamp = static_cast<TimeNs>(i) * 100 * kNsPerMs;
      planner.plan(in);
    }
  }
  std::vector<double> ms, wall;
  std::size_t i = prefill;
  std::size_t complete = 0, paths = 0, frontier = 0, nodes = 0, changes = 0, igs = 0, atsp = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const Vec2 pos = r[i % r.size()];
    world.scan(pos.x(), pos.y(), 128, 512, o, p);
    map.insertScan(o, p);
    auto snap = map.snapshot();
    PlanInput in;
    in.map = snap.get();
    in.robot = Pose2{pos.x(), pos.y(), kPi / 2};
    in.stamp = static_cast<TimeNs>(i) * 100 * kNsPerMs;
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpuMs();
    const Plan plan = planner.plan(in);
    const double c1 = cpuMs();
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(plan.path.data());
    ms.push_back(c1 - c0);
    wall.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    complete += plan.exploration_complete;
    paths += plan.status == PlanStatus::Path;
    frontier = plan.stats.frontier_cells;
    nodes = static_cast<std::size_t>(plan.stats.prm_nodes);
    changes += plan.stats.map_changes;
    igs += static_cast<std::size_t>(plan.stats.ig_computed);
    atsp += static_cast<std::size_t>(plan.stats.atsp_nodes);
    ++i;
  }
  state.counters["p50_ms"] = percentile(ms, 0.50);
  state.counters["p99_ms"] = percentile(ms, 0.99);
  state.counters["max_ms"] = percentile(ms, 1.0);
  state.counters["wall_p50_ms"] = percentile(wall, 0.50);
  state.counters["wall_p99_ms"] = percentile(wall, 0.99);
  state.counters["paths"] = static_cast<double>(paths);
  state.counters["complete"] = static_cast<double>(complete);
  state.counters["frontier_cells"] = static_cast<double>(frontier);
  state.counters["prm_nodes"] = static_cast<double>(nodes);
  state.counters["ig_per_cycle"] = ms.empty() ? 0.0 : static_cast<double>(igs) / ms.size();
  state.counters["atsp_nodes"] = ms.empty() ? 0.0 : static_cast<double>(atsp) / ms.size();
  state.counters["changes_per_cycle"] = ms.empty() ? 0.0 : static_cast<double>(changes) / ms.size();
}
BENCHMARK(BM_PlanningCycleFactory)->Iterations(150)->Unit(benchmark::kMillisecond);

void BM_PlanningAtspFiftyNodes(benchmark::State& state) {
  Rng rng(50001);
  CostMatrix c(50);
  for (int a = 0; a < 50; ++a) {
    for (int b = 0; b < 50; ++b) c(a, b) = a == b ? 0.0 : 1.0 + rng.below(1000);
  }
  const AtspConfig config;
  double cost = 0.0;
  for (auto _ : state) cost = solveClosedTour(c, config).cost;
  state.counters["cost"] = cost;
}
BENCHMARK(BM_PlanningAtspFiftyNodes)->Unit(benchmark::kMillisecond);

// The planner's own problem at 50 nodes and its kick budget: the robot and 49 viewpoints in
// clusters over the hall, C_0k a detoured travel time plus turning, C_k0 = 0, C_kj = |VP_k −
// VP_j| / v, solved as an open path. Geometric costs: the branch and bound cannot prove these,
// so this is the local search's time.
void BM_PlanningAtspFiftyViewpoints(benchmark::State& state) {
  Rng rng(50002);
  const int n = 50;
  const double v_mps = 1.5;
  std::vector<Vec2> p = {Vec2(rng.uniform(0, 45), rng.uniform(0, 70))};
  std::vector<Vec2> centres;
  for (int k = 0; k < 6; ++k) centres.emplace_back(rng.uniform(0, 45), rng.uniform(0, 70));
  for (int k = 1; k < n; ++k) {
    p.push_back(centres[static_cast<std::size_t>(rng.below(6))] +
                Vec2(rng.uniform(-7.5, 7.5), rng.uniform(-7.5, 7.5)));
  }
  CostMatrix c(n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      const double d = (p[static_cast<std::size_t>(b)] - p[static_cast<std::size_t>(a)]).norm();
      if (a == b || b == 0) {
        c(a, b) = 0.0;
      } else {
        c(a, b) = a == 0 ? rng.uniform(1.0, 1.6) * d / v_mps + rng.uniform(0.0, kPi) : d / v_mps;
      }
    }
  }
  const AtspConfig config = GlobalConfig::plannerAtsp();
  std::vector<double> ms;
  double cost = 0.0;
  for (auto _ : state) {
    const double c0 = cpuMs();
    cost = solveOpenPath(c, config).cost;
    ms.push_back(cpuMs() - c0);
  }
  state.counters["cost"] = cost;
  state.counters["p50_ms"] = percentile(ms, 0.50);
  state.counters["p99_ms"] = percentile(ms, 0.99);
}
BENCHMARK(BM_PlanningAtspFiftyViewpoints)->Unit(benchmark::kMillisecond);

// One 100 Hz SAESM tick while executing a 12 m path through the mapped factory, with one new
// scan's journal to apply every tenth tick.
void BM_PlanningSaesmTick(benchmark::State& state) {
  const Factory world;
  mapping::OccupancyMap map;
  std::vector<Vec3f> o, p;
  for (double y = 3; y < 20; y += 1.0) {
    world.scan(3, y, 128, 512, o, p);
    map.insertScan(o, p);
  }
  Saesm saesm(SaesmConfig{}, husky());
  Plan plan;
  plan.sequence = 1;
  plan.status = PlanStatus::Path;
  plan.path = {{Vec2(3, 4), false}, {Vec2(3, 16), false}};
  plan.path_length_m = 12;
  saesm.onPlan(plan);
  saesm.update(0, Pose2{3, 4, kPi / 2}, map);
  int tick = 0;
  double y = 4.0;
  for (auto _ : state) {
    if (++tick % 10 == 0) {
      state.PauseTiming();
      world.scan(3, y, 128, 512, o, p);
      map.insertScan(o, p);
      state.ResumeTiming();
    }
    y = std::min(15.0, y + 0.02);
    const SaesmOutput out = saesm.update(tick * 10 * kNsPerMs, Pose2{3, y, kPi / 2}, map);
    benchmark::DoNotOptimize(out.free_distance_m);
  }
  state.counters["state"] = static_cast<double>(saesm.state());
}
BENCHMARK(BM_PlanningSaesmTick)->Iterations(500)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace vantage::planning
