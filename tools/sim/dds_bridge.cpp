#include "tools/sim/dds_bridge.h"

#include <time.h>

#include <stdexcept>
#include <string>

#include "scheduler/clock.h"

namespace vantage::sim {

DdsBridge::DdsBridge(const DdsBridgeOptions& options, TimeNs sim_now)
    : options_(options), time_{sched::clockNs(CLOCK_REALTIME) - sim_now} {
  try {
    node_ = std::make_unique<dds::Node>(options.dds, time_);
  } catch (const std::exception& e) {
    throw std::runtime_error("hil: DDS domain " + std::to_string(options.dds.domain_id) + ": " +
                             e.what());
  }
  node_->onCmdVel([this](const VelocityCommand& c) {
    std::lock_guard<std::mutex> lk(mutex_);
    last_ = c;
    have_ = true;
    received_wall_ = sched::clockNs(CLOCK_MONOTONIC);
    ++commands_;
  });
}

DdsBridge::~DdsBridge() { node_.reset(); }  // no callback runs after the participant is gone

VelocityCommand DdsBridge::command(TimeNs now) {
  std::lock_guard<std::mutex> lk(mutex_);
  const double age_s = toSec(sched::clockNs(CLOCK_MONOTONIC) - received_wall_);
  if (!have_ || age_s > options_.command_timeout_s) return VelocityCommand{now, 0.0, 0.0};
  VelocityCommand c = last_;
  c.stamp = now;
  return c;
}

void DdsBridge::publishOdometry(const Odometry& odom) { node_->publishOdometry(odom); }

void DdsBridge::publishCamera(const Simulator::CameraOutput& out) {
  node_->publishImage(out.frame, options_.jpeg_quality);
  // The simulated detector's instance masks, as a segmentation node would send them.
  if (options_.detections) {
    DetectionFrame d = out.detections;
    d.stamp = out.frame.stamp;
    node_->publishDetections(d, out.frame.bgr.cols, out.frame.bgr.rows);
  }
}

}  // namespace vantage::sim
