// Tests of how near a path came to an object's observation spaces, with answers worked out by
// hand: a unit box at the origin, M = 8 sectors out to 2 m, closer than 0.5 m not counted.
#include <gtest/gtest.h>

#include <cmath>

#include "core/metrics/sector_approach.h"

namespace vantage::metrics {
namespace {

const Aabb3 kBox(Vec3(0, 0, 0), Vec3(1, 1, 1));

SectorConfig sectors() {
  SectorConfig s;
  s.count = 8;
  s.radius_m = 2.0;
  s.min_radius_m = 0.5;
  return s;
}

// East of the box along its centre line, x from 2.0 to 3.0 over 10 s: inside sector 0 from
// x = 2.0 (1.0 m from the footprint) to 3.0 (2.0 m).
std::vector<PathSample> eastLine() {
  std::vector<PathSample> path;
  for (int i = 0; i <= 10; ++i) path.push_back({double(i), Vec2(2.0 + 0.1 * i, 0.5)});
  return path;
}

TEST(SectorApproach, TimeInsideIsTheSamplesIntervalsInTheSector) {
  const auto a = sectorApproaches(kBox, sectors(), eastLine());
  ASSERT_EQ(a.size(), 8u);
  EXPECT_EQ(a[0].sector, 0);
  EXPECT_EQ(a[0].entries, 1);
  EXPECT_DOUBLE_EQ(a[0].time_inside_s, 10.0);  // the last sample has no interval
  EXPECT_EQ(a[0].closest_m, 0.0);
  EXPECT_EQ(a[0].closest_t_s, 0.0);
  for (int m = 1; m < 8; ++m) {
    EXPECT_EQ(a[m].entries, 0) << m;
    EXPECT_EQ(a[m].time_inside_s, 0.0) << m;
  }
}

TEST(SectorApproach, AnUnvisitedSectorGetsItsDistanceFromThePath) {
  const auto a = sectorApproaches(kBox, sectors(), eastLine(), 0.05);
  // Sector 4 (azimuth 180°–225° about the box centre) is nearest the path at (-0.5, 0.5), the
  // west side 0.5 m off the footprint, 2.5 m from the path's first sample (2.0, 0.5).
  EXPECT_NEAR(a[4].closest_m, 2.5, 0.05 / std::sqrt(2.0) + 1e-9);
  EXPECT_EQ(a[4].closest_t_s, 0.0);
  EXPECT_TRUE(a[4].closest_at.isApprox(Vec2(2.0, 0.5)));
  // Sector 1 (45°–90°) is nearest where its 45° boundary leaves the ring of 0.5 m round the
  // box's corner (1, 1), at (1.354, 1.354): 1.071 m from the path's start.
  EXPECT_NEAR(a[1].closest_m, 1.0707, 0.05 / std::sqrt(2.0));
  EXPECT_EQ(a[1].closest_t_s, 0.0);
  // Sector 7 (315°–360°) touches the path's line at its boundary (azimuth 0 belongs to sector 0):
  // a grid step below it at most.
  EXPECT_LT(a[7].closest_m, 0.05 + 1e-9);
}

TEST(SectorApproach, EachEntryCounts) {
  // In and out of sector 0 twice, through the too-close ring.
  std::vector<PathSample> path = {{0, Vec2(2.0, 0.5)},
                                  {1, Vec2(1.2, 0.5)},
                                  {2, Vec2(2.0, 0.5)},
                                  {3, Vec2(1.2, 0.5)},
                                  {4, Vec2(2.0, 0.5)}};
  const auto a = sectorApproaches(kBox, sectors(), path);
  EXPECT_EQ(a[0].entries, 3);
  EXPECT_DOUBLE_EQ(a[0].time_inside_s, 2.0);  // the intervals from t = 0 and t = 2
}

TEST(SectorApproach, WithoutAPathNothingIsNear) {
  const auto a = sectorApproaches(kBox, sectors(), {});
  ASSERT_EQ(a.size(), 8u);
  for (const auto& s : a) {
    EXPECT_EQ(s.entries, 0);
    EXPECT_TRUE(std::isinf(s.closest_m));
  }
}

TEST(SectorApproach, ClosestApproachToAPlaceIsTheNearestSample) {
  const std::vector<PathSample> path = {
      {0, Vec2(0.0, 0.0)}, {1, Vec2(1.0, 0.0)}, {2, Vec2(2.0, 0.0)}, {3, Vec2(3.0, 0.0)}};
  const PointApproach a = closestApproach(Vec2(2.2, 1.0), path);
  EXPECT_NEAR(a.distance_m, std::hypot(0.2, 1.0), 1e-12);
  EXPECT_EQ(a.t_s, 2.0);
  EXPECT_TRUE(std::isinf(closestApproach(Vec2(0, 0), {}).distance_m));
}

}  // namespace
}  // namespace vantage::metrics
