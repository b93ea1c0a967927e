// Dense cloud microbenchmarks: insertion of one 128 × 1024 sweep and memory per occupied voxel,
// ours (reservoir of K quantised points per voxel) next to the reference that stores every
// point (float xyz per point in a hashed voxel list, as the paper's 4,179.70 B/voxel implies).
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <unordered_map>

#include "core/mapping/dense_cloud.h"
#include "core/mapping/registered_scan.h"
#include "tests/unit/core/mapping/synthetic_scene.h"

namespace vantage::mapping {
namespace {

// A furnished 20 m × 12 m hall and sweeps taken along a path through it.
struct Sweeps {
  std::vector<RegisteredScan> scans;
  Sweeps() {
    synth::Scene scene;
    scene.boxes.push_back({Vec3(-10.1, -6.1, 0), Vec3(10.1, -6.0, 3.5), -1});
    scene.boxes.push_back({Vec3(-10.1, 6.0, 0), Vec3(10.1, 6.1, 3.5), -1});
    scene.boxes.push_back({Vec3(-10.1, -6.1, 0), Vec3(-10.0, 6.1, 3.5), -1});
    scene.boxes.push_back({Vec3(10.0, -6.1, 0), Vec3(10.1, 6.1, 3.5), -1});
    for (int i = 0; i < 11; ++i) {
      const Vec3 c(-8.0 + 1.6 * i, 2.5 * ((i % 3) - 1), 0.0);
      scene.boxes.push_back({c, c + Vec3(0.55, 0.55, 0.9), i});
    }
    const synth::LidarModel lidar{128, 1024, 45.0, 30.0, 100 * kNsPerMs};
    const Pose3 T_B_S = poseFromXyzRpy(0, 0, 0.6, 0, 0, 0);
    for (int k = 0; k < 30; ++k) {
      const Pose3 T_W_B = poseFromXyzRpy(-9.0 + 0.6 * k, 0.8 * std::sin(0.4 * k), 0, 0, 0, 0.1 * k);
      const TimeNs t0 = k * kNsPerSec / 10;
      const LidarScan s = synth::scanScene(
          scene, [&](TimeNs) { return T_W_B; }, T_B_S, lidar, t0, 0.015,
          static_cast<std::uint32_t>(k));
      scans.push_back(
          registerScan(s, synth::staticPoses(T_W_B, t0 - kNsPerSec, t0 + kNsPerSec), T_B_S));
    }
  }
};

const Sweeps& sweeps() {
  static const Sweeps s;
  return s;
}

// The reference: every return kept as float xyz in its voxel's list.
class EveryPointCloud {
 public:
  void insert(const RegisteredScan& scan, double max_range) {
    for (std::size_t i = 0; i < scan.size(); ++i) {
      if (scan.range_m[i] < 0.3f || scan.range_m[i] > max_range) continue;
      const Vec3f& p = scan.W_points[i];
      const CellKey k(static_cast<int>(std::floor(p.x() * 10.0f)),
                      static_cast<int>(std::floor(p.y() * 10.0f)),
                      static_cast<int>(std::floor(p.z() * 10.0f)));
      voxels_[k].push_back(p);
    }
  }
  std::size_t size() const { return voxels_.size(); }

 private:
  std::unordered_map<CellKey, std::vector<Vec3f>, CellKeyHash> voxels_;
};

std::size_t heapInUse() { return mallinfo2().uordblks; }

// Insertion of one sweep into a cloud that already holds the others (the steady state).
void BM_DenseInsertSweep(benchmark::State& state) {
  const auto& s = sweeps().scans;
  DenseCloud cloud;
  for (std::size_t k = 1; k < s.size(); ++k) cloud.insert(s[k]);
  for (auto _ : state) cloud.insert(s[0]);
  state.counters["points"] = static_cast<double>(s[0].size());
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(s[0].size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_DenseInsertSweep)->Unit(benchmark::kMillisecond);

void BM_DenseInsertSweepEveryPointReference(benchmark::State& state) {
  const auto& s = sweeps().scans;
  for (auto _ : state) {
    state.PauseTiming();
    auto cloud = std::make_unique<EveryPointCloud>();
    for (std::size_t k = 1; k < 10; ++k) cloud->insert(s[k], 8.0);
    state.ResumeTiming();
    cloud->insert(s[0], 8.0);
    state.PauseTiming();
    cloud.reset();
    state.ResumeTiming();
  }
  state.counters["points"] = static_cast<double>(s[0].size());
}
BENCHMARK(BM_DenseInsertSweepEveryPointReference)->Unit(benchmark::kMillisecond);

// Memory after range(0) passes over the 30 sweeps (3 s of scanning per pass): our own account
// and the allocator's (mallinfo2), both per occupied voxel. Ours is bounded by K per voxel; the
// reference grows with the time spent near a surface.
void BM_DenseBytesPerOccupiedVoxel(benchmark::State& state) {
  const auto& s = sweeps().scans;
  std::size_t voxels = 0, counted = 0, heap = 0, stored = 0;
  for (auto _ : state) {
    const std::size_t before = heapInUse();
    auto cloud = std::make_unique<DenseCloud>();
    for (int pass = 0; pass < state.range(0); ++pass) {
      for (const auto& scan : s) cloud->insert(scan);
    }
    heap = heapInUse() - before;
    voxels = cloud->numVoxels();
    counted = cloud->memoryBytes();
    stored = cloud->numStored();
    benchmark::DoNotOptimize(cloud.get());
  }
  state.counters["voxels"] = static_cast<double>(voxels);
  state.counters["points_kept"] = static_cast<double>(stored);
  state.counters["bytes_per_voxel"] = static_cast<double>(counted) / voxels;
  state.counters["heap_bytes_per_voxel"] = static_cast<double>(heap) / voxels;
}
BENCHMARK(BM_DenseBytesPerOccupiedVoxel)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Arg(1)
    ->Arg(3);

void BM_DenseBytesPerOccupiedVoxelEveryPointReference(benchmark::State& state) {
  const auto& s = sweeps().scans;
  std::size_t voxels = 0, heap = 0;
  for (auto _ : state) {
    const std::size_t before = heapInUse();
    auto cloud = std::make_unique<EveryPointCloud>();
    for (int pass = 0; pass < state.range(0); ++pass) {
      for (const auto& scan : s) cloud->insert(scan, 8.0);
    }
    heap = heapInUse() - before;
    voxels = cloud->size();
    benchmark::DoNotOptimize(cloud.get());
  }
  state.counters["voxels"] = static_cast<double>(voxels);
  state.counters["heap_bytes_per_voxel"] = static_cast<double>(heap) / voxels;
}
BENCHMARK(BM_DenseBytesPerOccupiedVoxelEveryPointReference)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Arg(1)
    ->Arg(3);

void BM_DenseExtract(benchmark::State& state) {
  const auto& s = sweeps().scans;
  DenseCloud cloud;
  for (const auto& scan : s) cloud.insert(scan);
  std::size_t n = 0;
  for (auto _ : state) n = cloud.extract().size();
  state.counters["points"] = static_cast<double>(n);
}
BENCHMARK(BM_DenseExtract)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vantage::mapping
