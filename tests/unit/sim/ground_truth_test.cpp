#include "tools/sim/ground_truth.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/unit/sim/sim_test_util.h"

namespace vantage::sim {
namespace {
namespace fs = std::filesystem;

World roomWithChair() {
  World w = test::boxRoom(6, 5, 2.5);
  Rng rng(3);
  addChair(w, "chair_01", Pose2{3.0, 2.5, 0.3}, ChairDesign::Dining, rng);
  w.setStart(Pose2{1.0, 1.0, 0.0});
  w.finalize();
  return w;
}

GroundTruthSettings smallSettings() {
  GroundTruthSettings s;  // Husky-sized footprint
  s.config.effective_range_m = 4.0;
  s.config.pose_spacing_m = 0.5;
  s.config.rays_azimuth = 360;
  s.config.rays_elevation = 32;
  s.config.surface_spacing_m = 0.01;
  s.config.max_background_points = 200000;
  return s;
}

Vec3i keyAt(double x, double y, double z) {
  return Vec3i(static_cast<int>(std::floor(x / 0.1)), static_cast<int>(std::floor(y / 0.1)),
               static_cast<int>(std::floor(z / 0.1)));
}

TEST(SimGroundTruth, ComputesOnceThenLoadsTheSameContentFromTheCache) {
  const World w = roomWithChair();
  const std::string dir = test::tempDir("gt_cache");
  const GroundTruth a = loadOrComputeGroundTruth(w, smallSettings(), "room", dir);
  EXPECT_FALSE(a.from_cache);
  const GroundTruth b = loadOrComputeGroundTruth(w, smallSettings(), "room", dir);
  EXPECT_TRUE(b.from_cache);
  EXPECT_EQ(a.key, b.key);
  EXPECT_EQ(a.observable.words(), b.observable.words());
  EXPECT_EQ(a.observable_occupied.words(), b.observable_occupied.words());
  EXPECT_EQ(a.reachable, b.reachable);
  ASSERT_EQ(b.objects.size(), 1u);
  EXPECT_EQ(a.objects[0].sector_expected, b.objects[0].sector_expected);
  EXPECT_EQ(a.objects[0].sector_witness, b.objects[0].sector_witness);
  EXPECT_EQ(a.objects[0].sector_witness_seen, b.objects[0].sector_witness_seen);
  EXPECT_EQ(a.objects[0].sector_samples, b.objects[0].sector_samples);
  EXPECT_EQ(a.objects[0].points.size(), b.objects[0].points.size());
  EXPECT_EQ(a.background_points.size(), b.background_points.size());
  // Exactly one cache file, no temporaries left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().extension(), ".bin") << e.path();
  }
  EXPECT_EQ(files, 1);
  fs::remove_all(dir);
}

TEST(SimGroundTruth, ATruncatedCacheFileIsRecomputed) {
  const World w = roomWithChair();
  const std::string dir = test::tempDir("gt_trunc");
  loadOrComputeGroundTruth(w, smallSettings(), "room", dir);
  const fs::path file = fs::directory_iterator(dir)->path();
  fs::resize_file(file, fs::file_size(file) / 2);
  const GroundTruth again = loadOrComputeGroundTruth(w, smallSettings(), "room", dir);
  EXPECT_FALSE(again.from_cache);
  EXPECT_TRUE(loadOrComputeGroundTruth(w, smallSettings(), "room", dir).from_cache);
  fs::remove_all(dir);
}

TEST(SimGroundTruth, KeyDependsOnEveryMissionSetting) {
  const World w = roomWithChair();
  const GroundTruthSettings s = smallSettings();
  GroundTruthSettings r = s, f = s, m = s;
  r.config.effective_range_m = 5.0;
  f.body_width_m = 0.5;
  m.config.sectors.count = 6;
  EXPECT_NE(groundTruthKey(w, s), groundTruthKey(w, r));
  EXPECT_NE(groundTruthKey(w, s), groundTruthKey(w, f));
  EXPECT_NE(groundTruthKey(w, s), groundTruthKey(w, m));
  EXPECT_EQ(groundTruthKey(w, s), groundTruthKey(roomWithChair(), s));
}

TEST(SimGroundTruth, ObservableVoxelsAreInsideTheRoomAndSurfacesAreSampledFromMeshes) {
  const World w = roomWithChair();
  const GroundTruth gt = computeGroundTruth(w, smallSettings());
  EXPECT_TRUE(gt.observable.contains(keyAt(2.0, 2.0, 0.8)));           // free space in the room
  EXPECT_TRUE(gt.observable_occupied.contains(keyAt(2.0, 2.0, 0.0)));  // floor
  EXPECT_FALSE(gt.observable.contains(keyAt(6.5, 2.5, 1.0)));          // behind the east wall
  EXPECT_FALSE(gt.observable_occupied.contains(keyAt(2.0, 2.0, 1.0)));
  // Every voxel a ray hit is observable too.
  gt.observable_occupied.forEach([&](const Vec3i& k) { ASSERT_TRUE(gt.observable.contains(k)); });
  ASSERT_EQ(gt.objects.size(), 1u);
  const GroundTruthObject& chair = gt.objects[0];
  EXPECT_EQ(chair.label, "chair");
  EXPECT_EQ(chair.name, "chair_01");
  // The chair is in the open: seen from every sector.
  EXPECT_EQ(chair.sector_expected, std::vector<std::uint8_t>(8, 1));
  // Each with the reachable place in it that was found to see it, and how much it sees.
  const GroundTruthSettings settings = smallSettings();
  ASSERT_EQ(chair.sector_witness.size(), 8u);
  ASSERT_EQ(chair.sector_witness_seen.size(), 8u);
  EXPECT_EQ(chair.sector_samples, settings.config.visibility_samples);
  for (int m = 0; m < 8; ++m) {
    const Vec2& p = chair.sector_witness[static_cast<std::size_t>(m)];
    EXPECT_EQ(observationSector(chair.W_box, p, settings.config.sectors), m) << p.transpose();
    EXPECT_TRUE(gt.isReachable(p.x(), p.y())) << p.transpose();
    const int seen = chair.sector_witness_seen[static_cast<std::size_t>(m)];
    EXPECT_GE(seen, settings.config.min_visible_fraction * chair.sector_samples);
    EXPECT_LE(seen, chair.sector_samples);
  }
  // Dense samples on the chair (≈ 1 per cm²), all on its box, with unit normals.
  EXPECT_GT(chair.points.size(), 5000u);
  for (std::size_t i = 0; i < chair.points.size(); ++i) {
    ASSERT_TRUE(chair.W_box.inflated(1e-4).contains(chair.points[i].cast<double>()));
    ASSERT_NEAR(chair.normals[i].norm(), 1.0f, 1e-4f);
  }
  EXPECT_GT(gt.background_points.size(), 100000u);
  EXPECT_LE(gt.background_points.size(), 200000u);
  EXPECT_LT(gt.background_keep_fraction, 1.0);
  EXPECT_GT(gt.sensor_poses, 20u);
}

TEST(SimGroundTruth, ReachableFloorPassesAWideDoorAndNotANarrowOne) {
  for (double door : {0.8, 1.2}) {
    World w = test::boxRoom(10, 5, 2.5);
    const int wall = w.addInstance("partition", "wall");
    addWall(w, wall, Vec2(5, 0), Vec2(5, 5), 0.15, 2.5, {Door{2.5, door, 2.1}});
    w.setStart(Pose2{2.0, 2.5, 0.0});
    w.finalize();
    GroundTruthSettings s;  // Husky 0.99 × 0.67 m, 0.1 m safe distance
    const ReachableFloor f = computeReachableFloor(w, s);
    ASSERT_TRUE(f.start_free);
    auto reach = [&](double x, double y) {
      const int c = static_cast<int>((x - f.origin_x) / f.resolution_m);
      const int r = static_cast<int>((y - f.origin_y) / f.resolution_m);
      return f.reachable[static_cast<std::size_t>(r) * f.cols + c] != 0;
    };
    EXPECT_TRUE(reach(2.0, 2.5));
    EXPECT_FALSE(reach(0.3, 2.5));  // the body cannot reach the wall
    EXPECT_EQ(reach(8.0, 2.5), door > 1.0) << "door " << door;
  }
}

}  // namespace
}  // namespace vantage::sim
