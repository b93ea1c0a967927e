#include "tools/sim/ground_truth.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/unit/sim/sim_test_util.h"
#include "tools/sim/mesh.h"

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
  EXPECT_EQ(a.objects[0].sector_witness_pixels, b.objects[0].sector_witness_pixels);
  EXPECT_EQ(a.objects[0].sector_witness_returns, b.objects[0].sector_witness_returns);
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
  // What a detection needs: the detector's, the LiDAR's and fusion's limits and the mounts.
  std::vector<GroundTruthSettings> d(8, s);
  d[0].min_pixels = 41;
  d[1].config.min_lidar_points = 11;
  d[2].config.ground_height_m = 0.1;
  d[3].camera_xy_m = Vec2(0.1, 0.0);
  d[4].lidar_xy_m = Vec2(0.0, 0.05);
  d[5].panorama.width = 960;
  d[6].beam_altitudes_deg = {-10.0, 0.0, 10.0};
  d[7].config.view_headings = 4;
  for (const auto& x : d) EXPECT_NE(groundTruthKey(w, s), groundTruthKey(w, x));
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
    // From there the detector gets its pixels and fusion its returns.
    EXPECT_GE(chair.sector_witness_pixels[static_cast<std::size_t>(m)], settings.min_pixels);
    EXPECT_GE(chair.sector_witness_returns[static_cast<std::size_t>(m)],
              settings.config.min_lidar_points);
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

// A sector is expected only where a valid detection can be taken: the detector's fewest pixels,
// and fusion's fewest LiDAR returns on the object above the ground band.
TEST(SimGroundTruth, ASectorNeedsTheDetectorsPixelsAndFusionsReturns) {
  const World w = roomWithChair();
  const std::vector<std::uint8_t> none(8, 0);
  // Few candidate places and headings: every one of them is tried and fails.
  auto fewPlaces = [] {
    GroundTruthSettings s = smallSettings();
    s.config.sector_pose_spacing_m = 1.0;
    s.config.view_headings = 1;
    s.config.rays_azimuth = 90;
    s.config.rays_elevation = 8;
    return s;
  };
  EXPECT_EQ(computeGroundTruth(w, fewPlaces()).objects.at(0).sector_expected,
            std::vector<std::uint8_t>(8, 1));
  GroundTruthSettings px = fewPlaces();
  px.min_pixels = 1'000'000;  // more than the chair ever covers
  EXPECT_EQ(computeGroundTruth(w, px).objects.at(0).sector_expected, none);
  GroundTruthSettings pts = fewPlaces();
  pts.config.min_lidar_points = 1'000'000;
  EXPECT_EQ(computeGroundTruth(w, pts).objects.at(0).sector_expected, none);
  // The chair's top is below 1.2 m: with the ground band above it, nothing of it counts.
  GroundTruthSettings band = fewPlaces();
  band.config.ground_height_m = 1.2;
  EXPECT_EQ(computeGroundTruth(w, band).objects.at(0).sector_expected, none);
}

// Fusion needs LiDAR returns under the object's mask: returns the camera does not see do not
// count, however many the LiDAR has. A beam across the view hides the post's top from the
// camera (0.4 m up) and its foot from the LiDAR (1.2 m up), so each sees a part of it, and
// nothing is seen by both.
TEST(SimGroundTruth, FusableReturnsAreTheOnesTheCameraSeesToo) {
  for (bool beam : {false, true}) {
    World w = test::boxRoom(8, 5, 2.5);
    const int post = w.addInstance("post_01", "post", true);
    w.addMesh(post, makeBox(Vec3(5.0, 2.3, 0.0), Vec3(5.4, 2.7, 1.8)));
    if (beam) {
      const int b = w.addInstance("beam", "wall");
      w.addMesh(b, makeBox(Vec3(3.0, 0.5, 0.6), Vec3(3.05, 4.5, 1.1)));
    }
    w.setStart(Pose2{1.0, 2.5, 0.0});
    w.finalize();
    const Vec3 C(1.0, 2.5, 0.4), S(1.0, 2.5, 1.2);
    std::vector<double> beams;
    for (int k = 0; k < 128; ++k) beams.push_back((-22.0 + 44.0 * k / 127.0) * kPi / 180.0);
    const int all = 1'000'000;
    const int px = panoramaPixels(w, PanoramaModel{}, C, 0.0, post, 60.0, all);
    const int both = fusableReturns(w, S, C, beams, 1024, post, 0.05, 0.3, 8.0, all);
    // The LiDAR alone: a camera in the LiDAR's own place sees every return it gets.
    const int lidar = fusableReturns(w, S, S, beams, 1024, post, 0.05, 0.3, 8.0, all);
    EXPECT_GT(px, 500) << "beam " << beam;
    EXPECT_GT(lidar, 100) << "beam " << beam;
    if (beam) {
      EXPECT_EQ(both, 0);
    } else {
      EXPECT_GT(both, lidar / 2);
    }
    // The ground band: nothing of the post is above 1.8 m.
    EXPECT_EQ(fusableReturns(w, S, S, beams, 1024, post, 1.8, 0.3, 8.0, all), 0);
    // Counting stops at the need.
    const int some = panoramaPixels(w, PanoramaModel{}, C, 0.0, post, 60.0, 40);
    EXPECT_GE(some, 40);
    EXPECT_LT(some, 40 + 16);  // rays go in packets of 16
  }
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
