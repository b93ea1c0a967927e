// The low-obstacle layer on synthetic sweeps of a Husky-height LiDAR over a flat floor with the
// OS-1's range noise: the floor alone blocks nothing, a whiteboard-foot bar 5–8 cm high (inside
// the occupancy map's floor layer, where the 3D map cannot tell it from the floor) blocks its
// columns and only those, a bar taken away is forgotten, and a robot that steps over it has the
// layer off.
#include "core/mapping/low_obstacles.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <vector>

namespace vantage::mapping {
namespace {

struct Box {
  Vec3 lo, hi;
};

// First hit parameter of the ray o + t d (t in (0, 1]) with an axis-aligned box.
std::optional<double> hitBox(const Vec3& o, const Vec3& d, const Box& b) {
  double t0 = 0.0, t1 = 1.0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < b.lo[a] || o[a] > b.hi[a]) return std::nullopt;
      continue;
    }
    double ta = (b.lo[a] - o[a]) / d[a], tb = (b.hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::nullopt;
  }
  return t0;
}

// One 360° sweep from a sensor at `origin` (1024 azimuths, the 44 beams of an OS-1-128 between
// −22.5° and −7° that reach the floor within 6 m), each return with Gaussian range noise.
void sweep(const Vec3& origin, const std::vector<Box>& boxes, std::mt19937& rng,
           std::vector<Vec3f>& origins, std::vector<Vec3f>& points) {
  std::normal_distribution<double> noise(0.0, 0.015);
  origins.clear();
  points.clear();
  for (int a = 0; a < 1024; ++a) {
    const double az = 2.0 * M_PI * a / 1024.0;
    for (int e = 0; e < 44; ++e) {
      const double el = (-22.5 + e * 45.0 / 127.0) * M_PI / 180.0;
      const Vec3 u(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      // The floor at z = 0, or the nearest box before it.
      double r = -origin.z() / u.z();
      for (const Box& b : boxes) {
        if (auto t = hitBox(origin, r * u, b)) r = std::min(r, *t * r);
      }
      r += noise(rng);
      origins.push_back(origin.cast<float>());
      points.push_back((origin + r * u).cast<float>());
    }
  }
}

LowObstacleConfig huskyLayer() {
  LowObstacleConfig c;  // min height from the robot: 0.03 + 0.01 m
  c.max_height_m = 0.1;
  c.max_range_m = 6.0;
  return c;
}

// A whiteboard foot: a bar 3 cm wide, 0.6 m long, from 5 to 8 cm above the floor.
const Box kFoot{Vec3(2.02, -0.3, 0.05), Vec3(2.05, 0.3, 0.08)};

TEST(LowObstacleMap, TheNoisyFloorAloneBlocksNothing) {
  LowObstacleMap low(huskyLayer(), 0.1, 0.03);
  ASSERT_TRUE(low.enabled());
  EXPECT_NEAR(low.minHeight(), 0.04, 1e-12);
  std::mt19937 rng(7);
  std::vector<Vec3f> o, p;
  for (int k = 0; k < 30; ++k) {
    sweep(Vec3(0.1 * k, 0.05 * k, 0.75), {}, rng, o, p);
    low.integrate(o, p);
  }
  EXPECT_TRUE(low.snapshot()->empty()) << low.snapshot()->size() << " columns blocked";
  EXPECT_EQ(low.version(), 0u);
}

TEST(LowObstacleMap, AFootFiveToEightCentimetresHighBlocksItsColumnsAndNoOthers) {
  LowObstacleMap low(huskyLayer(), 0.1, 0.03);
  std::mt19937 rng(11);
  std::vector<Vec3f> o, p;
  for (int k = 0; k < 10; ++k) {
    sweep(Vec3(-0.05 * k, 0.0, 0.75), {kFoot}, rng, o, p);
    low.integrate(o, p);
  }
  const auto set = low.snapshot();
  ASSERT_FALSE(set->empty());
  // Every blocked column comes within 5 cm (three sigmas of the range noise along the rays
  // that hit the bar) of the foot.
  const double tol = 0.05 + 0.05;  // half a column + the noise
  for (const std::int64_t k : set->packed()) {
    const ColumnKey c = ColumnKey::unpack(k);
    const Vec2 q = set->centerOf(c);
    EXPECT_TRUE(q.x() >= kFoot.lo.x() - tol && q.x() <= kFoot.hi.x() + tol &&
                q.y() >= kFoot.lo.y() - tol && q.y() <= kFoot.hi.y() + tol)
        << "column (" << c.x << ", " << c.y << ") at (" << q.x() << ", " << q.y()
        << ") is not on the foot";
  }
  // The face the sensor sees (column x = 20) is blocked along the whole bar.
  for (int y = -3; y <= 2; ++y) {
    EXPECT_TRUE(set->blocked(20, y)) << "column (20, " << y << ")";
  }
  EXPECT_GT(set->version(), 0u);
}

TEST(LowObstacleMap, AFootTakenAwayIsForgotten) {
  LowObstacleMap low(huskyLayer(), 0.1, 0.03);
  std::mt19937 rng(3);
  std::vector<Vec3f> o, p;
  for (int k = 0; k < 5; ++k) {
    sweep(Vec3(0, 0, 0.75), {kFoot}, rng, o, p);
    low.integrate(o, p);
  }
  ASSERT_TRUE(low.snapshot()->blocked(20, 0));
  const auto before = low.snapshot();
  // Rays now reach the floor through where the bar was: a hit share below a quarter frees it.
  for (int k = 0; k < 20; ++k) {
    sweep(Vec3(0, 0, 0.75), {}, rng, o, p);
    low.integrate(o, p);
  }
  EXPECT_TRUE(low.snapshot()->empty()) << low.snapshot()->size() << " columns still blocked";
  // The old snapshot is unchanged: readers keep a consistent set.
  EXPECT_TRUE(before->blocked(20, 0));
}

TEST(LowObstacleMap, ARobotThatStepsOverItHasTheLayerOff) {
  LowObstacleMap low(huskyLayer(), 0.1, /*ground_clearance_m=*/0.10);
  EXPECT_FALSE(low.enabled());
  std::mt19937 rng(5);
  std::vector<Vec3f> o, p;
  sweep(Vec3(0, 0, 0.75), {kFoot}, rng, o, p);
  EXPECT_EQ(low.integrate(o, p), 0u);
  EXPECT_TRUE(low.snapshot()->empty());
}

TEST(LowObstacleMap, AnExplicitMinimumHeightOverridesTheRobot) {
  LowObstacleConfig c = huskyLayer();
  c.min_height_m = 0.09;  // above the bar's top: it is not an obstacle for this robot
  LowObstacleMap low(c, 0.1, 0.03);
  std::mt19937 rng(5);
  std::vector<Vec3f> o, p;
  for (int k = 0; k < 5; ++k) {
    sweep(Vec3(0, 0, 0.75), {kFoot}, rng, o, p);
    low.integrate(o, p);
  }
  EXPECT_TRUE(low.snapshot()->empty());
}

}  // namespace
}  // namespace vantage::mapping
