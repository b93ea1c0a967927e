#include "tools/sim/simulator.h"

#include <gtest/gtest.h>

#include "drivers/ouster/metadata.h"
#include "drivers/ouster/scan_assembler.h"
#include "tests/unit/sim/sim_test_util.h"

namespace vantage::sim {
namespace {

World roomWithChair() {
  World w = test::boxRoom(8, 6, 3);
  Rng rng(2);
  addChair(w, "chair_01", Pose2{6.0, 3.0, 0.0}, ChairDesign::Dining, rng);
  w.setStart(Pose2{2.0, 3.0, 0.0});
  return w;
}

SimConfig config() {
  SimConfig c;
  c.camera.model.width = 480;
  c.camera.model.height = 220;
  return c;
}

TEST(SimSimulator, LockstepStepsGiveScansTheDecoderAssemblesAtTheBodyPose) {
  Simulator sim(config(), roomWithChair(), 9);
  ouster::ScanAssembler assembler(ouster::parseMetadata(sim.lidarMetadataJson()));
  TimeNs t = 0;
  std::vector<std::vector<std::uint8_t>> packets;
  for (int k = 1; k <= 25; ++k) {  // 0.25 s at 100 Hz, driving forward at 0.5 m/s
    const TimeNs next = k * 10 * kNsPerMs;
    sim.step(next, VelocityCommand{next, 0.5, 0.0});
    packets.clear();
    sim.lidarPackets(t, next, packets);
    for (const auto& p : packets) ASSERT_EQ(assembler.addPacket(p), ouster::PacketStatus::Ok);
    t = next;
  }
  std::vector<LidarScan> scans;
  while (auto s = assembler.popScan()) scans.push_back(std::move(*s));
  ASSERT_GE(scans.size(), 1u);
  EXPECT_TRUE(scans[0].complete);
  EXPECT_EQ(scans[0].column_time_ns.front(), 0);
  EXPECT_EQ(sim.odometry().stamp, t);
  EXPECT_GT(sim.groundTruthPose().translation().x(), 2.0);
  EXPECT_TRUE(sim.takeCollisions().empty());
}

TEST(SimSimulator, SameSeedSameOutputsAndAnotherSeedOtherNoise) {
  auto run = [](std::uint64_t seed) {
    Simulator sim(config(), roomWithChair(), seed);
    sim.step(100 * kNsPerMs, VelocityCommand{0, 0.3, 0.2});
    std::vector<std::vector<std::uint8_t>> p;
    sim.lidarPackets(0, 100 * kNsPerMs, p);
    return p;
  };
  EXPECT_EQ(run(4), run(4));
  EXPECT_NE(run(4), run(5));
}

TEST(SimSimulator, CameraRendersThePanoramaWithTheDetectedChair) {
  Simulator sim(config(), roomWithChair(), 1);
  sim.step(50 * kNsPerMs, VelocityCommand{});
  const Simulator::CameraOutput out = sim.camera(50 * kNsPerMs);
  EXPECT_EQ(out.frame.bgr.cols, 480);
  EXPECT_EQ(out.frame.bgr.rows, 220);
  EXPECT_EQ(out.frame.stamp, 50 * kNsPerMs);
  EXPECT_EQ(out.instance_ids.type(), CV_32S);
  ASSERT_EQ(out.detections.detections.size(), 1u);
  EXPECT_EQ(out.detections.detections[0].label, "chair");
  EXPECT_TRUE(out.frame.T_B_C.isApprox(config().robot.camera.pose()));
}

TEST(SimSimulator, GroundTruthSettingsFollowTheRobotAndTheSensor) {
  Simulator sim(config(), roomWithChair(), 1);
  const GroundTruthSettings s = sim.groundTruthSettings();
  EXPECT_EQ(s.body_length_m, config().robot.length_m);
  EXPECT_EQ(s.sensor_height_m, config().robot.lidar.z_m);
  EXPECT_NEAR(s.fov_up_deg + s.fov_down_deg, 42.9, 0.5);
}

}  // namespace
}  // namespace vantage::sim
