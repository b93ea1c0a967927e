// A forklift's fork tine resting just above the floor: a plate 1.08 m long, 0.10 m wide and
// 0.05 m thick at z 0.12–0.17 (tools/sim/objects.cpp, the lift at 0.07 m). It lies in the
// occupancy map's first body-band cell, z [0.1, 0.2), and fills only half of it: the rays that
// pass over it inside that cell vote the cell free against the returns that mark it. Within
// 1.5 m of a Husky's LiDAR (0.75 m up, 22.5° down at most) no ray reaches that height, so close
// by only the map keeps it. Driven past at 1.5–6.5 m on both sides, the map keeps every cell
// along its middle line. (A low-obstacle layer reaching up to 0.2 m instead, its band crossed
// by every ray that passes over the tine, kept 1 of the 11.)
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/mapping/occupancy_map.h"
#include "tests/unit/sim/sim_test_util.h"
#include "tools/sim/lidar.h"
#include "tools/sim/mesh.h"

namespace vantage::sim {
namespace {

constexpr double kX0 = 4.0, kX1 = 5.08, kY0 = 3.95, kY1 = 4.05, kZ0 = 0.12, kZ1 = 0.17;

struct Kept {
  int columns = 0;    // 0.1 m columns the tine's middle line crosses
  int occupancy = 0;  // of those, with the occupancy map's cell z [0.1, 0.2) occupied
};

Kept driveBy() {
  World world = test::boxRoom(10.0, 8.0, 3.0);
  const int id = world.addInstance("tine", "forklift");
  world.addMesh(id, makeBox(Vec3(kX0, kY0, kZ0), Vec3(kX1, kY1, kZ1)));
  world.finalize();
  LidarSimConfig cfg;  // OS-1-128, σ = 0.015 m
  LidarSim sim(world, cfg, Pose3::Identity(), 9);
  mapping::OccupancyConfig oc;
  oc.resolution_m = 0.1;
  oc.max_range_m = 8.0;
  mapping::OccupancyMap map(oc);
  std::vector<Vec3f> origins, points;
  int frame = 0;
  // A robot driving by on one side at 1.5–2.5 m, then on the other, LiDAR 0.75 m up.
  for (double y : {2.0, 1.5, 6.0, 6.5}) {
    for (double x = 1.0; x <= 8.0; x += 0.5) {
      const Pose3 T_W_S = poseFromXyzRpy(x, y, 0.75, 0, 0, 0.3 * x);
      test::sweepRays(sim, frame++, T_W_S, origins, points);
      map.insertScan(origins, points);
    }
  }
  Kept k;
  for (double x = kX0 + 0.05; x < kX1; x += 0.1) {
    ++k.columns;
    k.occupancy += map.stateAt(Vec3(x, 0.5 * (kY0 + kY1), 0.15)) == mapping::Occupancy::Occupied;
  }
  return k;
}

TEST(SimForkTine, TheOccupancyMapKeepsAForkTineInItsFirstBodyBandCell) {
  const Kept k = driveBy();
  EXPECT_EQ(k.columns, 11);
  EXPECT_EQ(k.occupancy, k.columns);
}

}  // namespace
}  // namespace vantage::sim
