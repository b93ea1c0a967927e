#include "tools/sim/simulator.h"

#include <gtest/gtest.h>

#include "drivers/ouster/metadata.h"
#include "drivers/ouster/scan_assembler.h"
#include "firmware/config/config.h"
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
  // What a sector's detection needs: the mounts, the camera, the detector and the LiDAR's beams.
  EXPECT_EQ(s.camera_xy_m, Vec2(config().robot.camera.x_m, config().robot.camera.y_m));
  EXPECT_EQ(s.lidar_xy_m, Vec2(config().robot.lidar.x_m, config().robot.lidar.y_m));
  EXPECT_EQ(s.panorama.width, config().camera.model.width);
  EXPECT_EQ(s.min_pixels, config().camera.detector.min_pixels);
  EXPECT_EQ(s.lidar_columns, config().lidar.columns);
  EXPECT_EQ(s.beam_altitudes_deg.size(), 128u);
}

}  // namespace
}  // namespace vantage::sim

namespace vantage::sim {
namespace {

TEST(SimConfigYaml, LoadsFromYamlWithOverridesAndNamesABadKey) {
  const cfg::Source src = cfg::Source::fromString(R"(scene: lobby
robot: {name: spot, length_m: 1.1, width_m: 0.5, height_m: 0.9, lidar: {z_m: 0.85}}
lidar: {columns: 2048, rate_hz: 10, profile: LEGACY, noise_sigma_m: 0.02}
camera: {rate_hz: 1.5, model: {width_px: 960, height_px: 440}, detector: {false_negative_rate: 0.1}}
ground_truth: {effective_range_m: 5.0, sectors: {count: 8}}
)",
                                                  "sim.yaml");
  SimConfig c;
  cfg::load(src, c);
  EXPECT_EQ(c.scene, "lobby");
  EXPECT_EQ(c.robot.name, "spot");
  EXPECT_EQ(c.lidar.columns, 2048);
  EXPECT_EQ(c.lidar.profile, "LEGACY");
  EXPECT_EQ(c.camera.model.width, 960);
  EXPECT_DOUBLE_EQ(c.camera.detector.false_negative_rate, 0.1);
  EXPECT_DOUBLE_EQ(c.ground_truth.effective_range_m, 5.0);
  EXPECT_NE(cfg::dump(c).find("noise_sigma_m: 0.02"), std::string::npos);
  cfg::Source bad = cfg::Source::fromString("lidar: {columns: 4096}\n", "bad.yaml");
  try {
    SimConfig b;
    cfg::load(bad, b);
    FAIL();
  } catch (const cfg::Error& e) {
    EXPECT_NE(std::string(e.what()).find("columns"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vantage::sim
