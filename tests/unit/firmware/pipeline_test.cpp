// The mapping pipeline's parallel insert: the low-obstacle layer and the dense cloud take each
// scan on a helper thread while the occupancy map takes it on the mapping thread. The maps that
// come out must be exactly those of the three in turn.
#include "firmware/mission/pipeline.h"

#include <gtest/gtest.h>

#include "tests/unit/core/mapping/synthetic_scene.h"

namespace vantage {
namespace {

RobotProfile bot() {
  RobotProfile r;
  r.length_m = 1.0;
  r.width_m = 0.6;
  r.height_m = 0.7;
  r.ground_clearance_m = 0.03;  // the low-obstacle band: 4–10 cm
  r.lidar.z_m = 0.6;
  return r;
}

TEST(MappingPipeline, TheParallelInsertMakesTheSameMapsAsOneThread) {
  // A 10 m room with a few crates and some clutter low on the floor (the low-obstacle layer).
  mapping::synth::Scene scene;
  scene.boxes.push_back({Vec3(-5.1, -5.1, 0), Vec3(5.1, -5.0, 3), -1});
  scene.boxes.push_back({Vec3(-5.1, 5.0, 0), Vec3(5.1, 5.1, 3), -1});
  scene.boxes.push_back({Vec3(-5.1, -5.1, 0), Vec3(-5.0, 5.1, 3), -1});
  scene.boxes.push_back({Vec3(5.0, -5.1, 0), Vec3(5.1, 5.1, 3), -1});
  for (int i = 0; i < 4; ++i) {
    const Vec3 c(-3.0 + 1.6 * i, 1.5 * ((i % 3) - 1), 0.0);
    scene.boxes.push_back({c, c + Vec3(0.6, 0.6, 0.9), -1});
    scene.boxes.push_back({c + Vec3(0.0, -1.5, 0.0), c + Vec3(0.3, -1.2, 0.07), -1});
  }
  const mapping::synth::LidarModel lidar{64, 512, 45.0, 30.0, 100 * kNsPerMs};
  const RobotProfile robot = bot();
  const Pose3 T_B_S = robot.lidar.pose();
  MappingSettings one, two;
  one.parallel_insert = false;
  two.parallel_insert = true;
  MappingPipeline serial(one, robot, SectorConfig{}), parallel(two, robot, SectorConfig{});
  for (int k = 0; k < 6; ++k) {
    const TimeNs t0 = (k + 1) * kNsPerSec;
    const Pose3 T_W_B = poseFromXyzRpy(-3.5 + 0.9 * k, -2.5 + 0.6 * k, 0, 0, 0, 0.4 * k);
    for (TimeNs t = t0 - 200 * kNsPerMs; t <= t0 + 200 * kNsPerMs; t += 10 * kNsPerMs) {
      Odometry o;
      o.stamp = t;
      o.T_W_B = T_W_B;
      serial.addOdometry(o);
      parallel.addOdometry(o);
    }
    const LidarScan scan = mapping::synth::scanScene(
        scene, [&](TimeNs) { return T_W_B; }, T_B_S, lidar, t0, 0.01,
        static_cast<std::uint32_t>(k));
    serial.addScan(scan);
    parallel.addScan(scan);
  }
  ASSERT_GT(serial.occupancy().numOccupied(), 1000u);
  ASSERT_GT(serial.dense().numVoxels(), 1000u);
  ASSERT_GT(serial.lowObstacles().snapshot()->size(), 10u);
  EXPECT_EQ(parallel.occupancy().version(), serial.occupancy().version());
  EXPECT_EQ(parallel.occupancy().numFree(), serial.occupancy().numFree());
  EXPECT_EQ(parallel.occupancy().numOccupied(), serial.occupancy().numOccupied());
  EXPECT_EQ(parallel.lowObstacles().snapshot()->packed(),
            serial.lowObstacles().snapshot()->packed());
  EXPECT_EQ(parallel.dense().numVoxels(), serial.dense().numVoxels());
  EXPECT_EQ(parallel.dense().numInserted(), serial.dense().numInserted());
  EXPECT_EQ(parallel.dense().extract(), serial.dense().extract());
}

}  // namespace
}  // namespace vantage
