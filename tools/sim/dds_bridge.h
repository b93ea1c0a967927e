// The HIL bridge over DDS: what vantage's realtime platform I/O expects from a robot, with the
// same ROS 2 names and types — odometry on rt/odom (nav_msgs/Odometry), the panorama on
// rt/spot_cam/image/compressed (JPEG) and the simulated detector's masks made on it on
// rt/detections (vantage_msgs/Detections, same stamp), velocity commands from rt/cmd_vel
// (geometry_msgs/Twist).
// Stamps leave as ROS time (CLOCK_REALTIME), as a robot's drivers stamp them. A command older
// than `command_timeout_s` is dropped and the base stops, as a Spot driver does on a lost link.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>

#include "firmware/dds/dds_node.h"
#include "tools/sim/hil.h"

namespace vantage::sim {

struct DdsBridgeOptions {
  dds::DdsConfig dds;
  double command_timeout_s = 0.5;
  int jpeg_quality = 85;
  bool camera = true;      // false: no frames rendered or sent
  bool detections = true;  // the simulated detector's masks on rt/detections
};

class DdsBridge final : public HilBridge {
 public:
  // `sim_now`: the simulator's time now, so that sim time t leaves as CLOCK_REALTIME now + (t -
  // sim_now). Throws std::runtime_error naming the DDS error.
  DdsBridge(const DdsBridgeOptions& options, TimeNs sim_now);
  ~DdsBridge() override;

  VelocityCommand command(TimeNs now) override;
  void publishOdometry(const Odometry& odom) override;
  void publishCamera(const Simulator::CameraOutput& out) override;
  bool wantsCamera() const override { return options_.camera; }

  std::uint64_t commandsReceived() const { return commands_.load(); }

 private:
  DdsBridgeOptions options_;
  dds::TimeMapping time_;
  std::unique_ptr<dds::Node> node_;
  std::mutex mutex_;
  VelocityCommand last_;  // in sim time (stamped on arrival)
  bool have_ = false;
  TimeNs received_wall_ = 0;  // CLOCK_MONOTONIC of the last command
  std::atomic<std::uint64_t> commands_{0};
};

}  // namespace vantage::sim
