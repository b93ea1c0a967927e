// Per-frame cost of the object pipeline (§IV-A, §IV-B): registering a 128 × 1024 sweep, fusing
// a 1920 × 880 panorama with its instance masks, DBSCAN of a close object, and the object model
// update (association, ray-cast back, re-centring, merging).
#include <benchmark/benchmark.h>

#include "core/mapping/dbscan.h"
#include "core/mapping/fusion.h"
#include "core/mapping/object_mapper.h"
#include "core/mapping/registered_scan.h"
#include "tests/unit/core/mapping/synthetic_scene.h"

namespace vantage::mapping {
namespace {

struct Frame {
  synth::Scene scene;
  Pose3 T_B_S = poseFromXyzRpy(0, 0, 0.6, 0, 0, 0);
  Pose3 T_B_C = poseFromXyzRpy(0.05, 0, 0.45, 0, 0, 0);
  PoseHistory poses;
  LidarScan scan;
  RegisteredScan reg;
  CameraFrame camera;
  DetectionFrame detections;
  FusionConfig fusion;

  Frame() {
    scene.boxes.push_back({Vec3(-6.1, -6.1, 0), Vec3(6.1, -6.0, 3), -1});
    scene.boxes.push_back({Vec3(-6.1, 6.0, 0), Vec3(6.1, 6.1, 3), -1});
    scene.boxes.push_back({Vec3(-6.1, -6.1, 0), Vec3(-6.0, 6.1, 3), -1});
    scene.boxes.push_back({Vec3(6.0, -6.1, 0), Vec3(6.1, 6.1, 3), -1});
    // Four chairs around the robot at 1.2 m to 4 m.
    const Vec3 at[] = {{1.2, -0.3, 0}, {-2.5, 1.0, 0}, {0.5, 3.0, 0}, {-1.0, -4.0, 0}};
    for (int i = 0; i < 4; ++i) scene.boxes.push_back({at[i], at[i] + Vec3(0.55, 0.55, 0.9), i});
    // The robot drives at 1 m/s during the sweep.
    const auto T_W_B = [](TimeNs t) { return poseFromXyzRpy(toSec(t) - 1.0, 0, 0, 0, 0, 0); };
    for (TimeNs t = 0; t <= 2 * kNsPerSec; t += 10 * kNsPerMs) poses.push(t, T_W_B(t));
    const TimeNs t0 = kNsPerSec;
    scan = synth::scanScene(scene, T_W_B, T_B_S,
                            synth::LidarModel{128, 1024, 45.0, 30.0, 100 * kNsPerMs}, t0, 0.015, 1);
    reg = registerScan(scan, poses, T_B_S);
    camera.stamp = t0 + 50 * kNsPerMs;
    camera.model.width = 1920;
    camera.model.height = 880;
    camera.T_B_C = T_B_C;
    camera.bgr = cv::Mat(880, 1920, CV_8UC3, cv::Scalar(90, 120, 150));
    detections.stamp = camera.stamp;
    const Pose3 T_W_C = T_W_B(camera.stamp) * T_B_C;
    for (int i = 0; i < 4; ++i) {
      if (auto d = synth::renderDetection(scene, i, T_W_C, camera.model, "chair")) {
        detections.detections.push_back(*d);
      }
    }
  }
};

const Frame& frame() {
  static const Frame f;
  return f;
}

void BM_RegisterSweep(benchmark::State& state) {
  const Frame& f = frame();
  for (auto _ : state) benchmark::DoNotOptimize(registerScan(f.scan, f.poses, f.T_B_S));
  state.counters["points"] = static_cast<double>(f.reg.size());
}
BENCHMARK(BM_RegisterSweep)->Unit(benchmark::kMillisecond);

void BM_FuseFrame(benchmark::State& state) {
  const Frame& f = frame();
  std::size_t points = 0;
  for (auto _ : state) {
    const FusionResult r = fuse(f.reg, f.camera, f.detections, f.poses, f.fusion);
    points = 0;
    for (const auto& z : r.measurements) points += z.W_points.size();
  }
  state.counters["detections"] = static_cast<double>(f.detections.detections.size());
  state.counters["object_points"] = static_cast<double>(points);
}
BENCHMARK(BM_FuseFrame)->Unit(benchmark::kMillisecond);

// The points of a chair 0.5 m away, at the LiDAR's spacing there (~3 mm): the worst case.
void BM_DbscanCloseObject(benchmark::State& state) {
  const auto pts = synth::boxSurface(Vec3(0, 0, 0), Vec3(0.55, 0.55, 0.9), 0.004);
  const DbscanConfig cfg;
  int clusters = 0;
  for (auto _ : state) clusters = dbscan(pts, cfg).clusters;
  state.counters["points"] = static_cast<double>(pts.size());
  state.counters["clusters"] = clusters;
}
BENCHMARK(BM_DbscanCloseObject)->Unit(benchmark::kMillisecond);

void BM_ObjectMapperFrame(benchmark::State& state) {
  const Frame& f = frame();
  const FusionResult r = fuse(f.reg, f.camera, f.detections, f.poses, f.fusion);
  // A mapper that has already seen the room for a while.
  ObjectMapper warm;
  for (int i = 0; i < 20; ++i) warm.integrate(r.measurements);
  for (auto _ : state) {
    state.PauseTiming();
    ObjectMapper m = warm;
    state.ResumeTiming();
    m.integrate(r.measurements);
    benchmark::DoNotOptimize(m.models().size());
  }
  state.counters["measurements"] = static_cast<double>(r.measurements.size());
  state.counters["models"] = static_cast<double>(warm.models().size());
}
BENCHMARK(BM_ObjectMapperFrame)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vantage::mapping
