// Microbenchmarks of the simulator's sensors in the office scene, one core: one OS-1-128 frame
// (128 × 1024 rays, the drivers' XYZ table, noise) and one 1920 × 880 Spot CAM panorama.
#include <benchmark/benchmark.h>

#include "tools/sim/lidar.h"
#include "tools/sim/render.h"
#include "tools/sim/robots.h"
#include "tools/sim/scene.h"

namespace vantage::sim {
namespace {

const World& office() {
  static const World w = buildWorld(loadScene("office"));
  return w;
}

void BM_SimLidarScanOffice128x1024(benchmark::State& state) {
  const World& w = office();
  const RobotProfile robot = huskyProfile();
  LidarSim lidar(w, LidarSimConfig{}, robot.lidar.pose(), 1);
  std::vector<SimReturn> returns;
  std::int64_t frame = 0;
  const Pose3 T_W_B = toPose3(Pose2{9.0, 8.0, 0.3});  // in the open-plan office
  for (auto _ : state) {
    lidar.simulateFrame(frame++, T_W_B, returns);
    benchmark::DoNotOptimize(returns.data());
  }
  state.counters["rays_per_s"] =
      benchmark::Counter(128.0 * 1024.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SimLidarScanOffice128x1024)->Unit(benchmark::kMillisecond);

// The same frame through the packet path the firmware uses (cast + encode 64 packets).
void BM_SimLidarPacketsOffice128x1024(benchmark::State& state) {
  const World& w = office();
  LidarSim lidar(w, LidarSimConfig{}, huskyProfile().lidar.pose(), 1);
  std::vector<std::vector<std::uint8_t>> packets;
  const Pose3 T_W_B = toPose3(Pose2{9.0, 8.0, 0.3});
  std::int64_t frame = 0;
  for (auto _ : state) {
    packets.clear();
    lidar.packets(
        frame * lidar.framePeriodNs(), (frame + 1) * lidar.framePeriodNs(),
        [&](TimeNs) { return T_W_B; }, packets);
    ++frame;
    benchmark::DoNotOptimize(packets.data());
  }
}
BENCHMARK(BM_SimLidarPacketsOffice128x1024)->Unit(benchmark::kMillisecond);

void BM_SimPanoramaOffice1920x880(benchmark::State& state) {
  const World& w = office();
  PanoramaModel model;  // 1920 × 880, 165° vertical
  const Pose3 T_W_C = toPose3(Pose2{9.0, 8.0, 0.3}) * huskyProfile().camera.pose();
  for (auto _ : state) {
    Panorama p = renderPanorama(w, model, T_W_C);
    benchmark::DoNotOptimize(p.bgr.data);
  }
  state.counters["rays_per_s"] =
      benchmark::Counter(1920.0 * 880.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SimPanoramaOffice1920x880)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vantage::sim
