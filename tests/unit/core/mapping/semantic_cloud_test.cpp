#include "core/mapping/semantic_cloud.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/unit/core/mapping/synthetic_scene.h"

namespace vantage::mapping {
namespace {

Measurement chairMeasurement(const std::vector<Vec3f>& pts, int sector, TimeNs t) {
  Measurement z;
  z.stamp = t;
  z.label = "chair";
  z.W_points = pts;
  const Vec2 d = sectorDirection(sector, 8);
  z.T_W_C.translation() = Vec3(0.3 + 2 * d.x(), 0.3 + 2 * d.y(), 0.5);
  z.ground_z_m = 0.05;
  z.mask_area_px = 1000;
  return z;
}

TEST(SemanticCloud, SplitsTheDenseCloudIntoBackgroundAndObjectsByVoxelOwner) {
  const auto chair = synth::boxSurface(Vec3(0.05, 0.05, 0.06), Vec3(0.55, 0.55, 0.85), 0.02);
  std::vector<Vec3f> floor;
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < 100; ++j) floor.emplace_back(-1.0f + 0.03f * i, -1.0f + 0.03f * j, 0.01f);
  }
  DenseCloud dense(DenseCloudConfig{.max_points_per_voxel = 4096, .min_points_per_voxel = 1});
  dense.insert(chair);
  dense.insert(floor);

  ObjectMapper objects;
  std::vector<Measurement> zs;
  for (int m = 0; m < 3; ++m) {
    const Measurement z = chairMeasurement(chair, m, m);
    objects.integrate(std::span<const Measurement>(&z, 1));
  }
  ASSERT_EQ(objects.models().size(), 1u);
  ASSERT_TRUE(objects.models()[0].confirmed());
  EXPECT_DOUBLE_EQ(objects.models()[0].groundZ(), 0.05);

  const LabelledCloud cloud = extractSceneCloud(dense, objects);
  ASSERT_EQ(cloud.labels, (std::vector<std::string>{"background", "chair"}));
  ASSERT_EQ(cloud.size(), chair.size() + floor.size());
  const LabelledCloud obj = cloud.subset(0);
  EXPECT_EQ(obj.size(), chair.size());
  for (std::size_t i = 0; i < obj.size(); ++i) {
    EXPECT_EQ(obj.label[i], 1);
    EXPECT_GE(obj.points[i].z(), 0.05f);
  }
  // The floor under the chair shares the chair's bottom voxels but lies below the ground cut.
  const LabelledCloud bg = cloud.subset(kBackgroundInstance);
  EXPECT_EQ(bg.size(), floor.size());
  for (std::size_t i = 0; i < bg.size(); ++i) EXPECT_EQ(bg.label[i], 0);

  // Without the ground cut those floor points go to the chair.
  const LabelledCloud raw = extractSceneCloud(dense, objects, {.drop_object_ground = false});
  EXPECT_GT(raw.subset(0).size(), chair.size());
}

// A leg standing on the floor: its foot below the ground cut stays with the chair, all the way
// down (it hangs from the leg above the cut in small steps); of the floor, only the ring the foot
// stands on, under the leg's reach, goes with it. The floor under a chair's base, a gap below
// it, stays in the background (SplitsTheDenseCloudIntoBackgroundAndObjectsByVoxelOwner).
TEST(SemanticCloud, KeepsALegsFootBelowTheGroundCutAndLeavesTheFloor) {
  std::vector<Vec3f> leg, floor;
  for (int k = 0; k <= 60; ++k) {  // a 2 cm thick post from z = 0.012 m to 0.492 m, 8 mm rings
    for (int s = 0; s < 8; ++s) {
      const float a = static_cast<float>(s) * 0.25f * static_cast<float>(kPi);
      leg.emplace_back(0.25f + 0.01f * std::cos(a), 0.25f + 0.01f * std::sin(a),
                       0.012f + 0.008f * k);
    }
  }
  for (int i = 0; i < 30; ++i) {
    for (int j = 0; j < 30; ++j) floor.emplace_back(0.105f + 0.01f * i, 0.105f + 0.01f * j, 0.0f);
  }
  DenseCloud dense(DenseCloudConfig{.max_points_per_voxel = 4096, .min_points_per_voxel = 1});
  dense.insert(leg);
  dense.insert(floor);
  std::vector<Vec3f> seen;  // what fusion gathers: the leg above the cut
  for (const Vec3f& p : leg) {
    if (p.z() >= 0.05f) seen.push_back(p);
  }
  ObjectMapper objects;
  for (int m = 0; m < 3; ++m) {
    const Measurement z = chairMeasurement(seen, m, m);
    objects.integrate(std::span<const Measurement>(&z, 1));
  }
  ASSERT_EQ(objects.models().size(), 1u);
  ASSERT_TRUE(objects.models()[0].confirmed());

  const auto count = [](const LabelledCloud& c, float z_lo, float z_hi) {
    int n = 0;
    for (const Vec3f& p : c.points) n += p.z() >= z_lo && p.z() < z_hi;
    return n;
  };
  const LabelledCloud cloud = extractSceneCloud(dense, objects, {.planarity = 0.0});
  const LabelledCloud obj = cloud.subset(0);
  // The whole foot (rings at z = 0.044 … 0.012), and the floor within 3 cm of it across (1.2 cm
  // below its lowest ring); the rest of the floor is background.
  const auto under_foot = [&](const Vec3f& f) {
    return std::any_of(leg.begin(), leg.end(), [&](const Vec3f& p) {
      return p.z() < 0.02f && (p - f).head<2>().norm() <= 0.03f;
    });
  };
  const auto ring = static_cast<std::size_t>(std::count_if(floor.begin(), floor.end(), under_foot));
  EXPECT_GT(ring, 0u);
  EXPECT_LT(ring, floor.size() / 10);
  EXPECT_EQ(count(obj, 0.005f, 0.05f), 5 * 8);
  EXPECT_EQ(obj.size(), leg.size() + ring);
  EXPECT_EQ(cloud.subset(kBackgroundInstance).size(), floor.size() - ring);
  for (const Vec3f& p : obj.points) EXPECT_LE((p - Vec3f(0.25f, 0.25f, p.z())).norm(), 0.045f);
  // The flat cut leaves the foot in the background.
  const LabelledCloud flat =
      extractSceneCloud(dense, objects, {.planarity = 0.0, .ground_reach_m = 0.0});
  EXPECT_EQ(count(flat.subset(0), -1.0f, 0.05f), 0);
  EXPECT_EQ(flat.subset(kBackgroundInstance).size(), floor.size() + 5 * 8);
}

TEST(SemanticCloud, LeavesUnconfirmedModelsInTheBackground) {
  const auto chair = synth::boxSurface(Vec3(0.05, 0.05, 0.06), Vec3(0.55, 0.55, 0.85), 0.02);
  DenseCloud dense(DenseCloudConfig{.min_points_per_voxel = 1});
  dense.insert(chair);
  ObjectMapper objects;
  const Measurement z = chairMeasurement(chair, 0, 0);
  objects.integrate(std::span<const Measurement>(&z, 1));
  ASSERT_FALSE(objects.models()[0].confirmed());
  const LabelledCloud confirmed_only = extractSceneCloud(dense, objects);
  EXPECT_EQ(confirmed_only.subset(kBackgroundInstance).size(), confirmed_only.size());
  const LabelledCloud all = extractSceneCloud(dense, objects, {.confirmed_only = false});
  EXPECT_EQ(all.subset(0).size(), all.size());
}

}  // namespace
}  // namespace vantage::mapping
