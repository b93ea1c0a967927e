// The low-obstacle layer on the simulator's OS-1-128 (its beam table and range noise) at a
// Husky's LiDAR height, in a box room with the office's mobile whiteboard: the whiteboard's
// feet (5–8 cm bars with castors, below the occupancy map's first body-band cell) block their
// columns, and the open floor blocks none.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/mapping/low_obstacles.h"
#include "tests/unit/sim/sim_test_util.h"
#include "tools/sim/lidar.h"

namespace vantage::sim {
namespace {

// The whiteboard stands at (5, 4), its board along y; width 1.5 m: feet along x at
// y ∈ [−0.78, −0.75] and [0.75, 0.78] about its centre, x ∈ [−0.3, 0.3].
constexpr double kCx = 5.0, kCy = 4.0, kHalf = 0.75;

// Distance in xy from p to the nearest foot.
double toFeet(const Vec2& p) {
  double best = 1e9;
  for (double y0 : {-kHalf - 0.03, kHalf}) {
    const double dx = std::max({kCx - 0.3 - p.x(), 0.0, p.x() - (kCx + 0.3)});
    const double dy = std::max({kCy + y0 - p.y(), 0.0, p.y() - (kCy + y0 + 0.03)});
    best = std::min(best, std::hypot(dx, dy));
  }
  return best;
}

TEST(SimLowObstacles, TheWhiteboardsFeetBlockTheirColumnsAndTheOpenFloorNone) {
  World world = test::boxRoom(10.0, 8.0, 3.0);
  addWhiteboard(world, Pose2{kCx, kCy, 0.0}, 2 * kHalf);
  world.finalize();
  LidarSimConfig cfg;  // OS-1-128, σ = 0.015 m
  LidarSim sim(world, cfg, Pose3::Identity(), 9);
  mapping::LowObstacleConfig lc;
  lc.max_range_m = 6.0;

  mapping::LowObstacleMap low(lc, 0.1, /*Husky ground clearance*/ 0.03);
  std::vector<Vec3f> origins, points;
  int frame = 0;
  // A robot driving past the whiteboard on both sides, LiDAR 0.75 m above the floor.
  for (double y : {2.0, 6.0}) {
    for (double x = 2.0; x <= 8.0; x += 0.5) {
      const Pose3 T_W_S = poseFromXyzRpy(x, y, 0.75, 0, 0, 0.3 * x);
      test::sweepRays(sim, frame++, T_W_S, origins, points);
      low.integrate(origins, points);
    }
  }
  const auto set = low.snapshot();
  ASSERT_FALSE(set->empty());
  int on_feet = 0;
  for (const std::int64_t k : set->packed()) {
    const Vec2 c = set->centerOf(mapping::ColumnKey::unpack(k));
    // The walls' feet (inner faces 0.075 m from the room's edges) are obstacles too.
    const double to_wall = std::min({c.x() - 0.075, 9.925 - c.x(), c.y() - 0.075, 7.925 - c.y()});
    const double to_feet = toFeet(c);
    EXPECT_TRUE(to_feet <= 0.1 || to_wall <= 0.1)
        << "column at (" << c.x() << ", " << c.y() << ") is " << to_feet << " m from the feet, "
        << to_wall << " m from a wall";
    on_feet += to_feet <= 0.1;
  }
  // Each 0.6 m foot blocks at least the 0.1 m columns along its length.
  for (double y0 : {-kHalf - 0.015, kHalf + 0.015}) {
    int along = 0;
    for (double x = kCx - 0.25; x < kCx + 0.3; x += 0.1) {
      const auto k = set->columnOf(Vec2(x, kCy + y0));
      along += set->blocked(k.x, k.y);
    }
    EXPECT_GE(along, 5) << "foot at y = " << kCy + y0;
  }
  EXPECT_GE(on_feet, 12);
}

}  // namespace
}  // namespace vantage::sim
