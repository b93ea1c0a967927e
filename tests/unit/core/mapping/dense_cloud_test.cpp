#include "core/mapping/dense_cloud.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/unit/core/mapping/synthetic_scene.h"

namespace vantage::mapping {
namespace {

std::vector<Vec3f> inVoxel(const CellKey& key, int n, std::uint32_t seed, double x_lo = 0.0,
                           double x_hi = 1.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3f> out;
  for (int i = 0; i < n; ++i) {
    const Vec3 f(x_lo + (x_hi - x_lo) * u(rng), u(rng), u(rng));
    out.push_back(((key.cast<double>() + f) * 0.1).cast<float>());
  }
  return out;
}

TEST(DenseCloud, StoresEveryReturnBelowCapacityQuantisedToATenthOfAMillimetre) {
  DenseCloud cloud;
  const CellKey key(3, -2, -1);  // negative keys: floor, not truncation
  const auto pts = inVoxel(key, 50, 1);
  cloud.insert(pts);
  EXPECT_EQ(cloud.numVoxels(), 1u);
  EXPECT_EQ(cloud.seen(key), 50u);
  EXPECT_EQ(cloud.keyOf(pts[0].cast<double>()), key);
  const auto back = cloud.points(key);
  ASSERT_EQ(back.size(), 50u);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    // 10 bits per axis over 0.1 m: at most half a step (49 µm) off per axis.
    EXPECT_LE((back[i] - pts[i]).cwiseAbs().maxCoeff(), 0.1f / 2048 + 1e-6f) << i;
  }
}

TEST(DenseCloud, KeepsAUniformSampleOfAllReturnsBeyondCapacity) {
  DenseCloudConfig cfg;
  ASSERT_EQ(cfg.max_points_per_voxel, 96);
  DenseCloud cloud(cfg);
  const CellKey key(0, 0, 0);
  // 4,800 early returns in the voxel's lower half in x, then 4,800 late ones in the upper half.
  cloud.insert(inVoxel(key, 4800, 2, 0.0, 0.5));
  cloud.insert(inVoxel(key, 4800, 3, 0.5, 1.0));
  EXPECT_EQ(cloud.seen(key), 9600u);
  EXPECT_EQ(cloud.numInserted(), 9600u);
  const auto kept = cloud.points(key);
  ASSERT_EQ(kept.size(), 96u);
  EXPECT_EQ(cloud.numStored(), 96u);
  int late = 0;
  for (const Vec3f& p : kept) late += p.x() >= 0.05f ? 1 : 0;
  // Hypergeometric: mean 48, standard deviation 4.9; a first-come store would keep 0.
  EXPECT_GE(late, 33);
  EXPECT_LE(late, 63);
}

TEST(DenseCloud, FiltersVoxelsWithTooFewReturnsOnExtraction) {
  DenseCloudConfig cfg;
  cfg.min_points_per_voxel = 3;
  DenseCloud cloud(cfg);
  cloud.insert(inVoxel(CellKey(0, 0, 0), 2, 4));
  cloud.insert(inVoxel(CellKey(5, 0, 0), 5, 5));
  EXPECT_EQ(cloud.numVoxels(), 2u);
  EXPECT_EQ(cloud.extract().size(), 5u);
  EXPECT_EQ(cloud.extract({.min_points_per_voxel = 1}).size(), 7u);
  EXPECT_EQ(cloud.extract({}, [](const CellKey& k) { return k.x() == 0; }).size(), 0u);
  EXPECT_EQ(cloud.extract({.min_points_per_voxel = 1}, [](const CellKey& k) { return k.x() == 0; })
                .size(),
            2u);
}

TEST(DenseCloud, CapsThePointsPerVoxelOnExtraction) {
  DenseCloud cloud;
  cloud.insert(inVoxel(CellKey(1, 1, 1), 500, 6));
  EXPECT_EQ(cloud.extract().size(), 96u);
  EXPECT_EQ(cloud.extract({.max_points_per_voxel = 10}).size(), 10u);
}

TEST(DenseCloud, StoresOnlyReturnsWithinTheEffectiveRange) {
  DenseCloudConfig cfg;
  cfg.min_range_m = 0.3;
  cfg.max_range_m = 8.0;
  DenseCloud cloud(cfg);
  RegisteredScan scan;
  for (float r : {0.1f, 5.0f, 9.0f}) {
    scan.W_points.emplace_back(r, 0.0f, 0.0f);
    scan.W_origins.emplace_back(0.0f, 0.0f, 0.0f);
    scan.range_m.push_back(r);
    scan.pixel.push_back(0);
  }
  cloud.insert(scan);
  EXPECT_EQ(cloud.numInserted(), 1u);
  EXPECT_EQ(cloud.seen(cloud.keyOf(Vec3(5.0, 0.0, 0.0))), 1u);
}

TEST(DenseCloud, SameSeedAndInputGiveTheSameCloud) {
  const auto pts = inVoxel(CellKey(0, 0, 0), 1000, 7);
  DenseCloud a, b, c(DenseCloudConfig{.seed = 99});
  a.insert(pts);
  b.insert(pts);
  c.insert(pts);
  EXPECT_EQ(a.extract(), b.extract());
  EXPECT_NE(a.extract(), c.extract());
}

TEST(DenseCloud, IgnoresNonFinitePoints) {
  DenseCloud cloud;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Vec3f> pts = {{nan, 0, 0},
                                  {0, std::numeric_limits<float>::infinity(), 0},
                                  {1e30f, 0, 0},
                                  {0.05f, 0.05f, 0.05f}};
  cloud.insert(pts);
  EXPECT_EQ(cloud.numVoxels(), 1u);
  EXPECT_EQ(cloud.numInserted(), 1u);
}

TEST(DenseCloud, ProjectsPlanarVoxelsOntoTheirPlaneAndLeavesCornersAlone) {
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, 0.015f);
  std::uniform_real_distribution<float> u(0.0f, 0.1f);
  // A tilted plane through the voxel, 1.5 cm noise along its normal.
  const Vec3f n = Vec3f(0.3f, 0.1f, 1.0f).normalized();
  const Vec3f a = n.unitOrthogonal(), b = n.cross(a);
  std::vector<Vec3f> plane;
  double before = 0, after = 0;
  for (int i = 0; i < 96; ++i) {
    plane.push_back(Vec3f(0.05f, 0.05f, 0.05f) + (u(rng) - 0.05f) * a + (u(rng) - 0.05f) * b +
                    noise(rng) * n);
    before += std::abs(n.dot(plane.back() - Vec3f(0.05f, 0.05f, 0.05f)));
  }
  const auto original = plane;
  ASSERT_TRUE(projectOntoPlane(plane, 0.35));
  for (std::size_t i = 0; i < plane.size(); ++i) {
    after += std::abs(n.dot(plane[i] - Vec3f(0.05f, 0.05f, 0.05f)));
    // Points move along the (fitted) normal only.
    const Vec3f d = plane[i] - original[i];
    EXPECT_LT((d - n * n.dot(d)).norm(), 5e-3f);
  }
  EXPECT_LT(after, 0.25 * before);
  // Two perpendicular faces meeting in the voxel: not planar, untouched.
  std::vector<Vec3f> corner;
  for (int i = 0; i < 48; ++i) corner.emplace_back(0.0f + noise(rng) * 0.1f, u(rng), u(rng));
  for (int i = 0; i < 48; ++i) corner.emplace_back(u(rng), u(rng), 0.0f + noise(rng) * 0.1f);
  const auto corner_before = corner;
  EXPECT_FALSE(projectOntoPlane(corner, 0.35));
  EXPECT_EQ(corner, corner_before);
  EXPECT_FALSE(projectOntoPlane(std::span<Vec3f>(plane.data(), 5), 0.35));  // too few
}

TEST(DenseCloud, MemoryPerOccupiedVoxelStaysUnderTheBudget) {
  // Ten full 128 × 1024 sweeps of a furnished 10 m room from different places.
  synth::Scene scene;
  scene.boxes.push_back({Vec3(-5.1, -5.1, 0), Vec3(5.1, -5.0, 3), -1});
  scene.boxes.push_back({Vec3(-5.1, 5.0, 0), Vec3(5.1, 5.1, 3), -1});
  scene.boxes.push_back({Vec3(-5.1, -5.1, 0), Vec3(-5.0, 5.1, 3), -1});
  scene.boxes.push_back({Vec3(5.0, -5.1, 0), Vec3(5.1, 5.1, 3), -1});
  for (int i = 0; i < 6; ++i) {
    const Vec3 c(-3.0 + 1.2 * i, 1.5 * ((i % 3) - 1), 0.0);
    scene.boxes.push_back({c, c + Vec3(0.6, 0.6, 0.9), i});
  }
  const synth::LidarModel lidar{128, 1024, 45.0, 30.0, 100 * kNsPerMs};
  const Pose3 T_B_S = poseFromXyzRpy(0, 0, 0.6, 0, 0, 0);
  DenseCloud cloud;
  for (int k = 0; k < 10; ++k) {
    const Pose3 T_W_B = poseFromXyzRpy(-3.5 + 0.7 * k, -3.0 + 0.5 * k, 0, 0, 0, 0.3 * k);
    const TimeNs t0 = k * kNsPerSec;
    const LidarScan scan = synth::scanScene(
        scene, [&](TimeNs) { return T_W_B; }, T_B_S, lidar, t0, 0.015,
        static_cast<std::uint32_t>(k));
    cloud.insert(
        registerScan(scan, synth::staticPoses(T_W_B, t0 - kNsPerSec, t0 + kNsPerSec), T_B_S));
  }
  ASSERT_GT(cloud.numVoxels(), 20000u);
  const double per_voxel = static_cast<double>(cloud.memoryBytes()) / cloud.numVoxels();
  RecordProperty("bytes_per_occupied_voxel", std::to_string(per_voxel));
  std::printf("dense cloud: %zu voxels, %zu points kept of %llu, %.1f bytes per occupied voxel\n",
              cloud.numVoxels(), cloud.numStored(),
              static_cast<unsigned long long>(cloud.numInserted()), per_voxel);
  EXPECT_LE(per_voxel, 1000.0);
  EXPECT_GE(per_voxel, 4.0 * 97);  // the K points and the counter of each voxel are in it
}

}  // namespace
}  // namespace vantage::mapping
