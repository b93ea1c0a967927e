#include "tools/sim/hil.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <thread>

#include "drivers/ouster/metadata.h"
#include "drivers/ouster/scan_assembler.h"
#include "tests/unit/sim/sim_test_util.h"

namespace vantage::sim {
namespace {

// A bridge that drives the base forward and counts what it is given.
class CountingBridge : public HilBridge {
 public:
  VelocityCommand command(TimeNs now) override { return VelocityCommand{now, 0.4, 0.0}; }
  void publishOdometry(const Odometry&) override { ++odometry; }
  void publishCamera(const Simulator::CameraOutput& out) override {
    ++frames;
    width = out.frame.bgr.cols;
  }
  int odometry = 0, frames = 0, width = 0;
};

TEST(SimHil, SendsRealTimeOusterPacketsOverUdpThatTheDecoderAssembles) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;  // any free port
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  socklen_t len = sizeof(addr);
  ASSERT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  timeval tv{0, 200000};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  const int rcvbuf = 8 << 20;  // capped by net.core.rmem_max; loopback can still drop a few
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof(rcvbuf));

  World w = test::boxRoom(8, 6, 3);
  w.setStart(Pose2{3, 3, 0});
  SimConfig cfg;
  cfg.camera.model.width = 320;
  cfg.camera.model.height = 150;
  Simulator sim(cfg, std::move(w), 1);
  ouster::ScanAssembler assembler(ouster::parseMetadata(sim.lidarMetadataJson()));
  std::atomic<bool> stop{false};
  std::vector<std::vector<std::uint8_t>> datagrams;
  std::thread rx([&] {
    std::vector<std::uint8_t> buf(65536);
    while (!stop) {
      const ssize_t n = ::recv(fd, buf.data(), buf.size(), 0);
      if (n > 0) datagrams.emplace_back(buf.begin(), buf.begin() + n);
    }
  });
  HilOptions opt;
  opt.lidar_port = ntohs(addr.sin_port);
  opt.duration_s = 0.35;
  CountingBridge bridge;
  const std::atomic<bool> never{false};
  const HilStats st = runHil(sim, opt, bridge, never);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  stop = true;
  rx.join();
  ::close(fd);
  EXPECT_NEAR(st.sim_seconds, 0.35, 0.01);
  EXPECT_EQ(st.send_errors, 0u);
  EXPECT_GE(st.packets_sent, 3u * 64u);  // three frames of 64 packets in 0.35 s
  // A loaded machine may drop some datagrams on loopback; most must arrive, all must parse.
  EXPECT_GE(datagrams.size(), st.packets_sent / 2);
  for (const auto& d : datagrams) EXPECT_EQ(assembler.addPacket(d), ouster::PacketStatus::Ok);
  assembler.flush();
  EXPECT_EQ(assembler.counters().rejectedPackets(), 0u);
  int complete = 0;
  while (auto scan = assembler.popScan()) complete += scan->complete ? 1 : 0;
  EXPECT_GE(complete, 1);
  EXPECT_GE(bridge.frames, 1);  // 2 Hz camera
  EXPECT_EQ(bridge.width, 320);
  EXPECT_GE(bridge.odometry, 15);                           // 50 Hz
  EXPECT_GT(sim.groundTruthPose().translation().x(), 3.0);  // the bridge's command drove it
}

}  // namespace
}  // namespace vantage::sim
