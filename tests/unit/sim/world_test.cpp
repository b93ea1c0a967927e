#include "tools/sim/world.h"

#include <gtest/gtest.h>

#include "tests/unit/sim/sim_test_util.h"
#include "tools/sim/collision.h"
#include "tools/sim/mesh.h"

namespace vantage::sim {
namespace {

TEST(SimWorld, RayHitsABoxAtItsFaceWithItsInstanceAndOutwardNormal) {
  World w;
  const int id = w.addInstance("crate", "boxes");
  w.addMesh(id, makeBox(Vec3(2, -1, 0), Vec3(3, 1, 1)));
  w.finalize();
  RayHit hit;
  ASSERT_TRUE(w.intersect(Vec3f(0, 0, 0.5f), Vec3f(1, 0, 0), 0, 100, &hit));
  EXPECT_NEAR(hit.t, 2.0f, 1e-5f);
  EXPECT_EQ(hit.instance, id);
  EXPECT_EQ(w.instance(hit.instance).label, "boxes");
  EXPECT_NEAR(hit.W_normal.x(), -1.0f, 1e-5f);
  EXPECT_FALSE(w.intersect(Vec3f(0, 0, 0.5f), Vec3f(-1, 0, 0), 0, 100, &hit));
  EXPECT_TRUE(w.occluded(Vec3f(0, 0, 0.5f), Vec3f(1, 0, 0), 0, 2.5f));
  EXPECT_FALSE(w.occluded(Vec3f(0, 0, 0.5f), Vec3f(1, 0, 0), 0, 1.5f));
  EXPECT_TRUE(w.instance(id).W_box.contains(Vec3(2.5, 0, 0.5)));
}

TEST(SimWorld, PacketIntersectionAgreesWithSingleRays) {
  const World w = test::finalized(test::boxRoom(6, 5, 3));
  Vec3f o[16], d[16], n[16];
  float t[16];
  int inst[16];
  for (int i = 0; i < 16; ++i) {
    o[i] = Vec3f(3, 2.5f, 1);
    const float a = 0.4f * i;
    d[i] = Vec3f(std::cos(a), std::sin(a), 0.3f * std::sin(3.0f * a)).normalized();
    t[i] = 0;
  }
  t[5] = -1;  // masked off
  w.intersect16(o, d, 0, 100, 16, t, inst, n, false);
  for (int i = 0; i < 16; ++i) {
    if (i == 5) {
      EXPECT_LT(t[i], 0);
      continue;
    }
    RayHit hit;
    ASSERT_TRUE(w.intersect(o[i], d[i], 0, 100, &hit));
    EXPECT_NEAR(t[i], hit.t, 1e-5f);
    EXPECT_EQ(inst[i], hit.instance);
  }
}

TEST(SimWorld, ContentHashChangesWithTheGeometry) {
  World a = test::boxRoom(6, 5, 3), b = test::boxRoom(6, 5, 3), c = test::boxRoom(6, 5.01, 3);
  EXPECT_EQ(a.contentHash(), b.contentHash());
  EXPECT_NE(a.contentHash(), c.contentHash());
}

TEST(SimCollision, BoxTouchingATriangleIsDetectedAndASeparatedOneIsNot) {
  OrientedBox box;
  box.W_center = Vec3(0, 0, 0.5);
  box.half = Vec3(0.5, 0.3, 0.4);
  box.R_W_box = Eigen::AngleAxisd(0.3, Vec3::UnitZ()).toRotationMatrix();
  // A vertical triangle crossing the box.
  EXPECT_TRUE(boxIntersectsTriangle(box, Vec3(0.2, -2, 0), Vec3(0.2, 2, 0), Vec3(0.2, 0, 2)));
  // The same triangle 1 m away.
  EXPECT_FALSE(boxIntersectsTriangle(box, Vec3(1.2, -2, 0), Vec3(1.2, 2, 0), Vec3(1.2, 0, 2)));
  // A triangle whose bounding box overlaps the box but whose plane passes by a corner.
  EXPECT_FALSE(
      boxIntersectsTriangle(box, Vec3(0.9, 0, 0.5), Vec3(0, 0.9, 0.5), Vec3(0.9, 0.9, 0.5)));
}

TEST(SimCollision, FindsTheWallABodyBoxOverlaps) {
  const World w = test::finalized(test::boxRoom(6, 5, 3));
  OrientedBox box;
  box.half = Vec3(0.5, 0.3, 0.35);
  box.W_center = Vec3(3, 2.5, 0.5);
  EXPECT_FALSE(findContact(w, box).has_value());
  box.W_center = Vec3(6 - 0.075 - 0.51, 2.5, 0.5);  // 1 cm short of the inner face
  EXPECT_FALSE(findContact(w, box).has_value());
  box.W_center = Vec3(6 - 0.075 - 0.49, 2.5, 0.5);  // 1 cm into the wall
  const auto c = findContact(w, box);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(w.instance(c->instance).label, "wall");
}

}  // namespace
}  // namespace vantage::sim
