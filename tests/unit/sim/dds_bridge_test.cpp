#include "tools/sim/dds_bridge.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "tests/unit/dds_test_util.h"

namespace vantage::sim {
namespace {

using test::realtimeNs;
using test::waitFor;

dds::DdsConfig loopback(int domain) {
  dds::DdsConfig c;
  c.domain_id = domain;
  c.config_file = std::string(VANTAGE_SOURCE_DIR) + "/config/dds/loopback.xml";
  return c;
}

// cmd_vel from the robot side drives the simulated base; when it stops coming the base stops
// (a Spot driver's timeout), and odometry leaves stamped in ROS time.
TEST(SimDdsBridge, FollowsCmdVelStopsWhenItStopsComingAndStampsInRosTime) {
  DdsBridgeOptions opt;
  opt.dds = loopback(91);
  opt.command_timeout_s = 0.3;
  const TimeNs sim_now = 5 * kNsPerSec;
  DdsBridge bridge(opt, sim_now);
  dds::Node robot(loopback(91));  // vantage's side, wire stamps untouched
  std::atomic<TimeNs> odom_stamp{0};
  robot.onOdometry([&](const Odometry& o) { odom_stamp.store(o.stamp); });

  EXPECT_DOUBLE_EQ(bridge.command(sim_now).v_mps, 0.0);  // nothing received yet
  ASSERT_TRUE(waitFor([&] {
    robot.publishCmdVel(VelocityCommand{0, 0.5, -0.25});
    return bridge.command(sim_now).v_mps == 0.5;
  }));
  const VelocityCommand c = bridge.command(sim_now + kNsPerSec);
  EXPECT_DOUBLE_EQ(c.w_radps, -0.25);
  EXPECT_EQ(c.stamp, sim_now + kNsPerSec);  // in sim time
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_DOUBLE_EQ(bridge.command(sim_now).v_mps, 0.0);  // timed out: the base stops

  Odometry o;
  o.stamp = sim_now + 2 * kNsPerSec;
  const TimeNs before = realtimeNs();
  ASSERT_TRUE(waitFor([&] {
    bridge.publishOdometry(o);
    return odom_stamp.load() != 0;
  }));
  // Sim time sim_now left as about the realtime clock when the bridge was made: 2 s later.
  EXPECT_NEAR(static_cast<double>(odom_stamp.load() - before) / kNsPerSec, 2.0, 1.0);
}

}  // namespace
}  // namespace vantage::sim
