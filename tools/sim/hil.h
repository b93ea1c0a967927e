// Hardware-in-the-loop: the simulator in real time. LiDAR packets go out over UDP (as the real
// sensor sends them, 127.0.0.1:7502 by default); camera frames, odometry and velocity commands
// pass through a HilBridge — the seam where the DDS bridge plugs in.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "tools/sim/simulator.h"

namespace vantage::sim {

// What the robot side exchanges besides LiDAR packets. DdsBridge (tools/sim/dds_bridge.h) is
// the DDS implementation: rt/odom, rt/spot_cam/image/compressed and rt/detections out,
// rt/cmd_vel in.
class HilBridge {
 public:
  virtual ~HilBridge() = default;
  virtual VelocityCommand command(TimeNs now) = 0;  // latest velocity command
  virtual void publishOdometry(const Odometry& odom) = 0;
  virtual void publishCamera(const Simulator::CameraOutput& out) = 0;
  virtual bool wantsCamera() const { return true; }  // false: frames are not rendered at all
};

// A bridge for a robot side that only listens to the LiDAR: the base holds still (zero command)
// and camera frames and odometry are not sent anywhere.
class LidarOnlyBridge : public HilBridge {
 public:
  VelocityCommand command(TimeNs now) override { return VelocityCommand{now, 0.0, 0.0}; }
  void publishOdometry(const Odometry&) override {}
  void publishCamera(const Simulator::CameraOutput&) override {}
  bool wantsCamera() const override { return false; }
};

struct HilOptions {
  std::string dest_host = "127.0.0.1";
  int lidar_port = 7502;
  double tick_hz = 200.0;  // real-time loop rate (physics is integrated inside)
  double odometry_hz = 50.0;
  double duration_s = 0.0;  // 0 = until stop is set
};

struct HilStats {
  std::uint64_t packets_sent = 0;
  std::uint64_t send_errors = 0;
  std::uint64_t camera_frames = 0;          // rendered and handed to the bridge
  std::uint64_t camera_frames_skipped = 0;  // due while the previous one was still rendering
  std::uint64_t late_ticks = 0;             // ticks that started after their deadline
  double sim_seconds = 0;
};

// Runs until duration_s elapses or `stop` becomes true. Throws std::runtime_error when the
// socket cannot be set up.
HilStats runHil(Simulator& sim, const HilOptions& options, HilBridge& bridge,
                const std::atomic<bool>& stop);

}  // namespace vantage::sim
