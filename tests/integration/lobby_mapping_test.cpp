// Issue 5's acceptance on the lobby (§V-C): a short scripted drive of Spot through the lobby
// scene, lockstep and seeded, with the mission's own settings (config/missions/lobby.yaml: 5 m
// effective range, OS-1-128 with σ = 1.5 cm range noise, ground-truth odometry as the sim
// mission uses), through the real pipeline — simulated Ouster packets → packet decoder and scan
// assembler → MappingPipeline (occupancy, dense cloud, fusion, object models) → labelled dense
// clouds — measured as summary.json measures them (metrics::denseMapAccuracy).
//
// The ground truth is the simulator's (the scene's surface samples, 1 cm apart, in observable
// voxels), restricted to the surface this drive scanned: a sample counts when a noise-free
// return of the drive's own beams (same poses, same OS-1-128 pattern, within the dense cloud's
// 0.3–5 m range gate) hit the same instance within 2.5 cm of it — an object's samples by its
// own returns, the background's by returns on any non-target instance. Surface a short drive
// never sampled (the far floor between the rings at 4–5 m, the far sides of the chairs) is
// left to the full mission; everything the beams did hit counts, leg bottoms under the ground
// cut, grazing views and far parts included. (Line of sight within range and field of view
// instead would count the gaps between the rings: the raw dense cloud itself covers only 98 %
// of the background by that definition.) The object figures are over the models that are
// ground-truth objects, as the paper reports its objects; false positives are checked apart.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <vector>

#include "core/mapping/semantic_cloud.h"
#include "core/metrics/dense_map_metrics.h"
#include "core/metrics/object_metrics.h"
#include "core/metrics/point_grid.h"
#include "drivers/ouster/metadata.h"
#include "drivers/ouster/scan_assembler.h"
#include "firmware/mission/outputs.h"
#include "firmware/mission/pipeline.h"
#include "firmware/settings.h"
#include "tools/sim/simulator.h"

namespace vantage {
namespace {

// The scripted drive: velocity commands held for a duration, from the scene's start pose
// (6.0, 1.5) facing north, between the lounge's armchairs (west) and the café's dining chairs
// (east), towards the pillars.
struct Leg {
  double duration_s;
  double v_mps;
  double w_radps;
};
const std::vector<Leg> kRoute = {
    {1.0, 0.0, 0.0},  // standing: a first sweep and frame from the start
    {6.0, 0.9, 0.0},  // north, 5 m at the mission's 0.9 m/s
    {1.0, 0.0, 0.0},  // stop
};

struct Drive {
  VantageConfig cfg;
  std::unique_ptr<sim::Simulator> sim;
  std::unique_ptr<ouster::ScanAssembler> assembler;
  std::unique_ptr<MappingPipeline> pipeline;
  std::vector<Pose3> T_W_S;  // LiDAR pose at every scan's end
  // The drive's LiDAR returns without range noise, per instance (index = instance id - 1),
  // within the dense cloud's range gate: the surface the drive actually scanned.
  std::vector<std::vector<Vec3f>> clean_hits;
  std::size_t collisions = 0;
  double wall_s = 0;

  // The noise-free returns of the columns that fire in (t0, t1], from the poses the drive had.
  void scanClean(const sim::LidarSim& clean, TimeNs t0, TimeNs t1, const Pose3& T_B_S,
                 std::vector<sim::SimReturn>& col) {
    const DurationNs T = clean.framePeriodNs();
    const float lo = static_cast<float>(cfg.mapping.dense.min_range_m);
    const float hi = static_cast<float>(cfg.mapping.dense.max_range_m);
    for (std::int64_t f = t0 / T; f <= t1 / T; ++f) {
      for (int mid = 0; mid < clean.columns(); ++mid) {
        const TimeNs tc = clean.columnTime(f, mid);
        if (tc <= t0 || tc > t1) continue;
        const Pose3 T_W_Sc = sim->groundTruthPoseAt(tc) * T_B_S;
        clean.simulateColumn(f, mid, T_W_Sc, col);
        for (int row = 0; row < clean.rows(); ++row) {
          const sim::SimReturn& r = col[row];
          if (r.range_m < lo || r.range_m > hi || r.instance == sim::kNoInstance) continue;
          const Vec3 S_p =
              (clean.lut().offset(row, mid) + r.range_m * clean.lut().direction(row, mid))
                  .cast<double>();
          clean_hits[r.instance - 1].push_back((T_W_Sc * S_p).cast<float>());
        }
      }
    }
  }

  void run() {
    const auto wall0 = std::chrono::steady_clock::now();
    cfg = loadVantageConfig(std::string(VANTAGE_SOURCE_DIR) + "/config/missions/lobby.yaml", {});
    sim = std::make_unique<sim::Simulator>(cfg.sim, cfg.seed);
    assembler =
        std::make_unique<ouster::ScanAssembler>(ouster::parseMetadata(sim->lidarMetadataJson()));
    pipeline = std::make_unique<MappingPipeline>(cfg.mapping, cfg.robot, cfg.sectors);
    const Pose3 T_B_S = cfg.robot.lidar.pose();
    // The mission's lockstep rates: physics, odometry and packets at the sim_world task's
    // 100 Hz, camera frames at the sim camera's rate rendered one physics step back.
    constexpr TimeNs kDt = 10 * kNsPerMs;
    const auto camera_period = static_cast<TimeNs>(1e9 / cfg.sim.camera.rate_hz);
    double end_s = 0;
    for (const Leg& l : kRoute) end_s += l.duration_s;
    sim::LidarSimConfig clean_cfg = cfg.sim.lidar;
    clean_cfg.noise_sigma_m = 0.0;
    const sim::LidarSim clean(sim->world(), clean_cfg, T_B_S, 0);
    clean_hits.resize(sim->world().instances().size());
    std::vector<sim::SimReturn> col;
    std::vector<std::vector<std::uint8_t>> packets;
    TimeNs prev = -1;
    for (TimeNs t = 0; t <= fromSec(end_s); t += kDt) {
      VelocityCommand u;
      u.stamp = t;
      double t0 = 0;
      for (const Leg& l : kRoute) {
        if (toSec(t) < t0 + l.duration_s) {
          u.v_mps = l.v_mps;
          u.w_radps = l.w_radps;
          break;
        }
        t0 += l.duration_s;
      }
      sim->step(t, u);
      Odometry o = sim->odometry();
      o.stamp = t;
      pipeline->addOdometry(o);
      if (t > 0 && t % camera_period == 0) {
        auto cam = sim->camera(t - kDt);
        pipeline->addFrame(cam.frame, cam.detections);
      }
      if (prev >= 0) {
        scanClean(clean, prev, t, T_B_S, col);
        packets.clear();
        sim->lidarPackets(prev, t, packets);
        for (const auto& p : packets) assembler->addPacket(p);
        while (auto scan = assembler->popScan()) {
          pipeline->addScan(*scan);
          T_W_S.push_back(sim->groundTruthPoseAt(scan->column_time_ns.back()) * T_B_S);
          assembler->recycle(std::move(*scan));
        }
      }
      prev = t;
    }
    collisions = sim->collisionCount();
    wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  }
};

// The samples of `s` within radius_m of one of `hits` (see the file comment).
void keepScanned(const metrics::SurfaceSamples& s, const std::vector<Vec3f>& hits, double radius_m,
                 metrics::SurfaceSamples& out) {
  out.spacing_m = s.spacing_m;
  if (hits.empty()) return;
  const metrics::PointGrid grid(hits, radius_m);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    if (!grid.anyWithin(s.points[i], radius_m)) continue;
    out.points.push_back(s.points[i]);
    out.normals.push_back(s.normals[i]);
  }
}

class LobbyMapping : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    drive_ = new Drive;
    drive_->run();
    Drive& d = *drive_;
    const sim::GroundTruth& gt = d.sim->groundTruth();
    const sim::World& world = d.sim->world();
    constexpr double kRadius_m = 0.025;
    // Objects: each object's samples near its own returns. Background: the background's samples
    // near returns on any non-target instance.
    surfaces_ = new metrics::GtSurfaces;
    for (const auto& o : gt.objects) {
      metrics::SurfaceSamples one;
      one.points = o.points;
      one.normals = o.normals;
      one.spacing_m = gt.surface_spacing_m;
      metrics::SurfaceSamples scanned;
      keepScanned(one, d.clean_hits[o.instance - 1], kRadius_m, scanned);
      std::printf("ground truth %s: %zu of %zu samples scanned\n", o.name.c_str(),
                  scanned.points.size(), o.points.size());
      auto& all = surfaces_->objects;
      all.spacing_m = scanned.spacing_m;
      all.points.insert(all.points.end(), scanned.points.begin(), scanned.points.end());
      all.normals.insert(all.normals.end(), scanned.normals.begin(), scanned.normals.end());
    }
    std::vector<Vec3f> background_hits;
    for (const sim::Instance& inst : world.instances()) {
      if (inst.target) continue;
      const auto& h = d.clean_hits[inst.id - 1];
      background_hits.insert(background_hits.end(), h.begin(), h.end());
    }
    metrics::SurfaceSamples bg;
    bg.points = gt.background_points;
    bg.normals = gt.background_normals;
    bg.spacing_m = gt.surface_spacing_m;
    keepScanned(bg, background_hits, kRadius_m, surfaces_->background);

    scene_ = new mapping::LabelledCloud(
        mapping::extractSceneCloud(d.pipeline->dense(), d.pipeline->objects()));
    summaries_ = d.pipeline->objects().summaries();
    match_ = metrics::matchObjects(gtObjects(gt), summaries_);
    result_ = metrics::denseMapAccuracy(*surfaces_, *scene_, summaries_, match_, kRadius_m);
    const auto& r = result_;
    std::printf(
        "lobby drive: %zu scans, %.1f s wall; models %zu (matched %zu, fragments %zu, false "
        "positives %zu with %zu points)\n"
        "objects: %.2f %% within 2.5 cm of %zu gt points, mean error %.2f cm over %zu points "
        "(all models: %.2f %%, %.2f cm)\n"
        "background: %.2f %% of %zu gt points, mean error %.2f cm over %zu points\n",
        d.T_W_S.size(), d.wall_s, match_.mapped, match_.matched, match_.fragments,
        match_.false_positive, r.false_positive_points, 100 * r.objects.completeness,
        r.objects.gt_points, 100 * r.objects.mean_error_m, r.objects.reconstructed_points,
        100 * r.objects_all_models.completeness, 100 * r.objects_all_models.mean_error_m,
        100 * r.background.completeness, r.background.gt_points, 100 * r.background.mean_error_m,
        r.background.reconstructed_points);
    if (std::getenv("VANTAGE_LOBBY_DIAG")) {
      std::vector<Vec3f> obj;
      for (std::size_t i = 0; i < scene_->size(); ++i) {
        if (scene_->instance[i] != mapping::kBackgroundInstance) obj.push_back(scene_->points[i]);
      }
      const metrics::PointGrid g_obj(obj, kRadius_m), g_scene(scene_->points, kRadius_m);
      std::map<int, std::array<int, 3>> by_z;
      for (const Vec3f& p : surfaces_->objects.points) {
        auto& a = by_z[static_cast<int>(std::floor(p.z() / 0.05))];
        a[0] += 1;
        a[1] += g_obj.anyWithin(p, kRadius_m);
        a[2] += g_scene.anyWithin(p, kRadius_m);
      }
      for (auto& [k, a] : by_z) {
        std::printf("  objects z %4.2f: %6d samples, %5.1f %% covered, %5.1f %% by the scene\n",
                    k * 0.05, a[0], 100.0 * a[1] / a[0], 100.0 * a[2] / a[0]);
      }
    }
    for (std::size_t j = 0; j < summaries_.size(); ++j) {
      const auto& s = summaries_[j];
      std::printf("model %d %s confirmed %d observations %d ground truth %d\n", s.id,
                  s.label.c_str(), s.confirmed, s.observations, match_.mapped_to_gt[j]);
    }
  }
  static void TearDownTestSuite() {
    delete drive_;
    delete surfaces_;
    delete scene_;
  }
  static Drive* drive_;
  static metrics::GtSurfaces* surfaces_;
  static mapping::LabelledCloud* scene_;
  static std::vector<mapping::ObjectSummary> summaries_;
  static metrics::ObjectMatching match_;
  static metrics::DenseMapAccuracy result_;
};
Drive* LobbyMapping::drive_ = nullptr;
metrics::GtSurfaces* LobbyMapping::surfaces_ = nullptr;
mapping::LabelledCloud* LobbyMapping::scene_ = nullptr;
std::vector<mapping::ObjectSummary> LobbyMapping::summaries_;
metrics::ObjectMatching LobbyMapping::match_;
metrics::DenseMapAccuracy LobbyMapping::result_;

TEST_F(LobbyMapping, DrivesWithoutCollision) { EXPECT_EQ(drive_->collisions, 0u); }

TEST_F(LobbyMapping, MapsNoFalsePositive) {
  EXPECT_EQ(match_.false_positive, 0u);
  EXPECT_EQ(result_.false_positive_points, 0u);
}

TEST_F(LobbyMapping, ObjectCloudErrorMeetsThePapersLobbyFigure) {
  EXPECT_LE(result_.objects.mean_error_m, 0.0175);  // §V-C: 1.75 cm
}

// Issue 5's acceptance: ≥ 97 % (§V-C: 97.28 %). This drive measures 97.5 % (90.1 % before each
// camera frame was fused with the earlier sweeps of its window, 96.8 % before a leg's foot below
// the ground cut was kept down to the floor). What the objects' clouds still miss
// (VANTAGE_LOBBY_DIAG=1 prints it by height): above the ground cut, what the whole scene's
// dense cloud misses too (95–99.5 % by height band); below it, the lowest centimetres of the
// legs' feet (79 % of the samples under the 5 cm cut covered).
TEST_F(LobbyMapping, ObjectCloudCompletenessMeetsThePapersLobbyFigure) {
  EXPECT_GE(result_.objects.completeness, 0.97);
}

TEST_F(LobbyMapping, BackgroundCloudIsComplete) {
  EXPECT_GE(result_.background.completeness, 0.99);
}

}  // namespace
}  // namespace vantage
