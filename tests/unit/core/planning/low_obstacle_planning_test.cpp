// Obstacles below the body band in planning: the body's footprint against blocked low columns
// (the safety task's stop check) and the planner's mirror, where a low column counts as an
// occupied body-band column until the layer frees it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/mapping/low_obstacles.h"
#include "core/planning/footprint.h"
#include "core/planning/planning_grid.h"

namespace vantage::planning {
namespace {

using mapping::ColumnKey;
using mapping::LowObstacleSet;

LowObstacleSet setOf(std::vector<ColumnKey> cols, std::uint64_t version = 1) {
  std::vector<std::int64_t> packed;
  for (const auto& c : cols) packed.push_back(c.packed());
  std::sort(packed.begin(), packed.end());
  return LowObstacleSet(0.1, 0.0, version, packed);
}

const BodyBox kBody{1.0, 0.6, 0.1, 0.8};

TEST(FootprintHitsLow, TheBodysRectangleAgainstABlockedColumn) {
  const LowObstacleSet low = setOf({{20, 0}});  // x 2.0–2.1, y 0.0–0.1
  // Facing +x: the front at 1.9 m, plus a margin.
  EXPECT_FALSE(footprintHitsLow(low, Pose2{1.4, 0.05, 0.0}, kBody, 0.05));
  const auto hit = footprintHitsLow(low, Pose2{1.4, 0.05, 0.0}, kBody, 0.15);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->x(), 2.05, 1e-9);
  EXPECT_NEAR(hit->y(), 0.05, 1e-9);
  EXPECT_NEAR(hit->z(), 0.0, 1e-9);
  // Facing +y beside it: the body's long axis runs along y.
  EXPECT_FALSE(footprintHitsLow(low, Pose2{2.05, -0.65, M_PI / 2}, kBody, 0.0));
  EXPECT_TRUE(footprintHitsLow(low, Pose2{2.05, -0.45, M_PI / 2}, kBody, 0.0));
  // Turned by 45° with the column off its corner: the axis-aligned bounds overlap it but the
  // rectangle does not.
  const Pose2 diag{1.5, -0.5, M_PI / 4};
  EXPECT_FALSE(footprintHitsLow(low, diag, kBody, 0.0));
  EXPECT_FALSE(footprintHitsLow(LowObstacleSet(), diag, kBody, 1.0));
}

GridConfig grid() {
  GridConfig g;
  g.bounds = BoundsConfig{-10, -10, -0.5, 10, 10, 3.0};
  return g;
}

TEST(PlanningGrid, ALowObstacleColumnBlocksLikeAnOccupiedOneUntilItIsCleared) {
  PlanningGrid g(grid(), GridFootprint{0.7, 0.4, 0.68, 0.25}, 0.1);
  EXPECT_FALSE(g.blockedAt(Vec2(2.05, 0.05), Clearance::Contact));
  g.setLowObstacle(20, 0, true);
  g.setLowObstacle(20, 0, true);  // idempotent
  EXPECT_TRUE(g.blockedAt(Vec2(2.05, 0.05), Clearance::Contact));
  EXPECT_TRUE(g.blockedAt(Vec2(2.45, 0.05), Clearance::Body));
  EXPECT_FALSE(g.blockedAt(Vec2(2.65, 0.05), Clearance::Body));
  EXPECT_FALSE(g.knownFreeAt(Vec2(2.05, 0.05)));
  const auto k = g.columnOf(Vec2(2.05, 0.05));
  EXPECT_TRUE(g.lowObstacle(k[0], k[1]));
  // An occupied band cell in the same column keeps it blocked when the low flag goes.
  const CellKey post(20, 0, 3);
  g.apply(CellChange{post, Occupancy::Unknown, Occupancy::Occupied});
  g.setLowObstacle(20, 0, false);
  g.setLowObstacle(20, 0, false);
  EXPECT_TRUE(g.blockedAt(Vec2(2.05, 0.05), Clearance::Contact));
  g.apply(CellChange{post, Occupancy::Occupied, Occupancy::Free});
  EXPECT_FALSE(g.blockedAt(Vec2(2.05, 0.05), Clearance::Contact));
  EXPECT_FALSE(g.lowObstacle(k[0], k[1]));
  // A clear() forgets the flags with the rest.
  g.setLowObstacle(-5, -5, true);
  g.clear();
  EXPECT_FALSE(g.blockedAt(Vec2(-0.45, -0.45), Clearance::Contact));
}

}  // namespace
}  // namespace vantage::planning
