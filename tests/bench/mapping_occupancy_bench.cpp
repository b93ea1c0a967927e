// Occupancy map benchmarks: one 128 × 1024 scan at 0.1 m / 8 m into our map and into OctoMap's
// insertPointCloud (the reference) in the same run, their ratio, the planner's queries, and the
// low-obstacle layer's cost per scan.
//
//   build/bin/vantage_microbench --benchmark_filter=Occupancy
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <time.h>

#include <random>

#include "core/mapping/low_obstacles.h"
#include "core/mapping/occupancy_map.h"
#include "tests/unit/core/mapping/occupancy_scene.h"

namespace vantage::mapping {
namespace {

using synthetic::RoomScene;
using synthetic::SyntheticScan;

// The scans of the benchmark: the room from its poses, 1.5 cm range noise, the sensor moving
// 0.1 m during each sweep (1 m/s at 10 Hz). OctoMap takes one origin per scan: the first.
const std::vector<SyntheticScan>& scans() {
  static const std::vector<SyntheticScan> s = [] {
    const RoomScene scene;
    std::vector<SyntheticScan> out;
    unsigned seed = 1;
    for (const Pose3& pose : RoomScene::poses()) {
      out.push_back(scene.scan(pose, 128, 1024, 0.015, Vec3(0.1, 0.0, 0.0), seed++));
    }
    return out;
  }();
  return s;
}

octomap::Pointcloud toOctomap(const SyntheticScan& s) {
  octomap::Pointcloud cloud;
  cloud.reserve(s.points.size());
  for (const Vec3f& p : s.points) cloud.push_back(p.x(), p.y(), p.z());
  return cloud;
}

octomap::point3d originOf(const SyntheticScan& s) {
  return octomap::point3d(s.origins.front().x(), s.origins.front().y(), s.origins.front().z());
}

// Steady state: the map already holds the other scans; each iteration inserts scan 0 again.
// Argument 1: one ray per end cell (OccupancyConfig::discretize, as the missions map).
void BM_OccupancyInsertScan(benchmark::State& state) {
  OccupancyConfig config;
  config.discretize = state.range(0) != 0;
  OccupancyMap map(config);
  for (std::size_t i = 1; i < scans().size(); ++i)
    map.insertScan(scans()[i].origins, scans()[i].points);
  const SyntheticScan& s = scans()[0];
  for (auto _ : state) map.insertScan(s.origins, s.points);
  const ScanStats& st = map.lastScanStats();
  state.counters["rays"] = static_cast<double>(st.rays);
  state.counters["merged"] = static_cast<double>(st.merged);
  state.counters["cells_walked"] = static_cast<double>(st.cells_walked);
  state.counters["cells_updated"] = static_cast<double>(st.cells_updated);
  state.counters["blocks"] = static_cast<double>(map.numBlocks());
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(st.rays),
                                                    benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_OccupancyInsertScan)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// The low-obstacle layer's cost per sweep for a Husky (band 0.04-0.1 m), next to the map's
// insertScan above in the same run: the mapping task pays both.
void BM_LowObstacleIntegrate(benchmark::State& state) {
  LowObstacleMap low(LowObstacleConfig{}, 0.1, 0.03);
  for (std::size_t i = 1; i < scans().size(); ++i)
    low.integrate(scans()[i].origins, scans()[i].points);
  const SyntheticScan& s = scans()[0];
  for (auto _ : state) low.integrate(s.origins, s.points);
  state.counters["blocked_columns"] = static_cast<double>(low.snapshot()->size());
}
BENCHMARK(BM_LowObstacleIntegrate)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// Exploring new ground: every iteration inserts the scan 40 m further along x into the same
// map, so every block it touches is new and every cell changes state (journal appends).
void BM_OccupancyInsertScanNewGround(benchmark::State& state) {
  const SyntheticScan& s = scans()[0];
  OccupancyMap map;
  SyntheticScan shifted = s;
  float shift = 0;
  for (auto _ : state) {
    state.PauseTiming();
    shift += 40.0f;
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      shifted.origins[i] = s.origins[i] + Vec3f(shift, 0, 0);
      shifted.points[i] = s.points[i] + Vec3f(shift, 0, 0);
    }
    state.ResumeTiming();
    map.insertScan(shifted.origins, shifted.points);
  }
  state.counters["changes"] = static_cast<double>(map.lastScanStats().changes);
}
BENCHMARK(BM_OccupancyInsertScanNewGround)->Unit(benchmark::kMillisecond);

// After a snapshot every block the scan touches is shared and must be copied first.
void BM_OccupancyInsertScanAfterSnapshot(benchmark::State& state) {
  OccupancyMap map;
  for (const SyntheticScan& s : scans()) map.insertScan(s.origins, s.points);
  const SyntheticScan& s = scans()[0];
  std::shared_ptr<const OccupancyMap> snap;
  for (auto _ : state) {
    state.PauseTiming();
    snap = map.snapshot();
    state.ResumeTiming();
    map.insertScan(s.origins, s.points);
  }
}
BENCHMARK(BM_OccupancyInsertScanAfterSnapshot)->Unit(benchmark::kMillisecond);

void BM_OctomapInsertPointCloud(benchmark::State& state) {
  octomap::OcTree tree(0.1);
  for (std::size_t i = 1; i < scans().size(); ++i) {
    tree.insertPointCloud(toOctomap(scans()[i]), originOf(scans()[i]), 8.0);
  }
  const octomap::Pointcloud cloud = toOctomap(scans()[0]);
  const octomap::point3d origin = originOf(scans()[0]);
  for (auto _ : state) tree.insertPointCloud(cloud, origin, 8.0);
}
BENCHMARK(BM_OctomapInsertPointCloud)->Unit(benchmark::kMillisecond)->Iterations(5);

// This thread's CPU time: the machine is shared, so wall time says more about the neighbours.
double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Both in one loop, alternating, so that machine load hits both alike; reports the ratio of
// their thread CPU times. Argument 1: both discretized (ours one ray per end cell, OctoMap's
// insertPointCloud(discretize = true) one ray per end cell's centre).
void BM_OccupancyVsOctomapRatio(benchmark::State& state) {
  const bool discretize = state.range(0) != 0;
  OccupancyConfig config;
  config.discretize = discretize;
  OccupancyMap map(config);
  octomap::OcTree tree(0.1);
  for (std::size_t i = 1; i < scans().size(); ++i) {
    map.insertScan(scans()[i].origins, scans()[i].points);
    tree.insertPointCloud(toOctomap(scans()[i]), originOf(scans()[i]), 8.0, false, discretize);
  }
  const SyntheticScan& s = scans()[0];
  const octomap::Pointcloud cloud = toOctomap(s);
  const octomap::point3d origin = originOf(s);
  double ours_s = 0, theirs_s = 0;
  int n = 0;
  for (auto _ : state) {
    const double t0 = threadCpuSeconds();
    map.insertScan(s.origins, s.points);
    const double t1 = threadCpuSeconds();
    tree.insertPointCloud(cloud, origin, 8.0, false, discretize);
    const double t2 = threadCpuSeconds();
    ours_s += t1 - t0;
    theirs_s += t2 - t1;
    ++n;
  }
  state.counters["ours_ms"] = 1e3 * ours_s / n;
  state.counters["octomap_ms"] = 1e3 * theirs_s / n;
  state.counters["octomap_over_ours"] = theirs_s / ours_s;
}
BENCHMARK(BM_OccupancyVsOctomapRatio)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(5);

// A map of all scans for the query benchmarks.
const OccupancyMap& fullMap() {
  static const OccupancyMap map = [] {
    OccupancyMap m;
    for (const SyntheticScan& s : scans()) m.insertScan(s.origins, s.points);
    return m;
  }();
  return map;
}

std::vector<CellKey> randomKeys(std::size_t n) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> x(-60, 100), y(-50, 50), z(0, 30);
  std::vector<CellKey> keys;
  for (std::size_t i = 0; i < n; ++i) keys.emplace_back(x(rng), y(rng), z(rng));
  return keys;
}

void BM_OccupancyStateRandom(benchmark::State& state) {
  const OccupancyMap& map = fullMap();
  const std::vector<CellKey> keys = randomKeys(1 << 16);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(map.state(keys[i]));
    i = (i + 1) & (keys.size() - 1);
  }
}
BENCHMARK(BM_OccupancyStateRandom);

void BM_OccupancyAccessorRandom(benchmark::State& state) {
  const OccupancyMap& map = fullMap();
  const std::vector<CellKey> keys = randomKeys(1 << 16);
  OccupancyMap::Accessor acc = map.accessor();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(acc.state(keys[i]));
    i = (i + 1) & (keys.size() - 1);
  }
}
BENCHMARK(BM_OccupancyAccessorRandom);

// Neighbourhood scans (frontier checks, inflation): keys in x-fastest order over a 2 m cube.
void BM_OccupancyAccessorNeighbourhood(benchmark::State& state) {
  const OccupancyMap& map = fullMap();
  std::size_t occupied = 0;
  for (auto _ : state) {
    OccupancyMap::Accessor acc = map.accessor();
    for (int z = 0; z < 20; ++z)
      for (int y = -10; y < 10; ++y)
        for (int x = 0; x < 20; ++x)
          occupied += acc.state(CellKey(x, y, z)) == Occupancy::Occupied ? 1 : 0;
  }
  benchmark::DoNotOptimize(occupied);
  state.counters["cells"] = 8000;
}
BENCHMARK(BM_OccupancyAccessorNeighbourhood)->Unit(benchmark::kMicrosecond);

// Information-gain style: 8 m rays from a viewpoint, walked cell by cell until occupied.
void BM_OccupancyRayWalk(benchmark::State& state) {
  const OccupancyMap& map = fullMap();
  const Vec3 from(1.0, -1.0, 0.8);
  std::vector<Vec3> ends;
  for (int i = 0; i < 1024; ++i) {
    const double az = 2 * kPi * i / 1024, el = 0.3 * std::sin(i * 0.37);
    ends.push_back(
        from + 8.0 * Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)));
  }
  std::size_t cells = 0;
  for (auto _ : state) {
    OccupancyMap::Accessor acc = map.accessor();
    std::size_t unknown = 0;
    for (const Vec3& e : ends) {
      for (VoxelRay ray(from, e, map.resolution()); !ray.done(); ray.next()) {
        ++cells;
        const Occupancy o = acc.state(ray.key());
        if (o == Occupancy::Occupied) break;
        unknown += o == Occupancy::Unknown ? 1 : 0;
      }
    }
    benchmark::DoNotOptimize(unknown);
  }
  // Divide the time by this for the cost per cell.
  state.counters["cells"] =
      benchmark::Counter(static_cast<double>(cells), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_OccupancyRayWalk)->Unit(benchmark::kMicrosecond);

void BM_OccupancyFirstAlong(benchmark::State& state) {
  const OccupancyMap& map = fullMap();
  const unsigned mask = 1u << static_cast<unsigned>(Occupancy::Occupied);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> x(-5, 9), y(-4, 4), z(0.3, 1.5);
  std::vector<std::pair<Vec3, Vec3>> edges;
  for (int i = 0; i < 1024; ++i) {
    const Vec3 a(x(rng), y(rng), z(rng));
    const Vec3 d = Vec3(x(rng), y(rng), 0.0).normalized();
    edges.emplace_back(a, a + 2.0 * d);  // PRM edge of 2 m
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(map.firstAlong(edges[i].first, edges[i].second, mask));
    i = (i + 1) & 1023;
  }
}
BENCHMARK(BM_OccupancyFirstAlong);

void BM_OccupancySnapshot(benchmark::State& state) {
  const OccupancyMap& map = fullMap();
  for (auto _ : state) benchmark::DoNotOptimize(map.snapshot());
  state.counters["blocks"] = static_cast<double>(map.numBlocks());
}
BENCHMARK(BM_OccupancySnapshot)->Unit(benchmark::kMicrosecond);

void BM_OccupancyFrontierCells(benchmark::State& state) {
  const OccupancyMap& map = fullMap();
  std::size_t n = 0;
  for (auto _ : state) n = map.frontierCells().size();
  state.counters["frontiers"] = static_cast<double>(n);
  state.counters["known"] = static_cast<double>(map.numFree() + map.numOccupied());
}
BENCHMARK(BM_OccupancyFrontierCells)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vantage::mapping
