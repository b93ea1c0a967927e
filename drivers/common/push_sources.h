// Push-fed implementations of the driver interfaces: what a DDS subscription callback or the
// simulator writes into, and what the rx tasks read from, through the same interface as the
// socket, pcap and OpenCV sources.
#pragma once

#include <atomic>
#include <span>

#include "drivers/camera/frame_source.h"
#include "drivers/common/push_queue.h"
#include "drivers/detections/detection_source.h"
#include "drivers/detections/rle.h"
#include "drivers/odom/odometry_source.h"
#include "drivers/ouster/packet_source.h"

namespace vantage::drivers {

class PushPacketSource final : public ouster::PacketSource {
 public:
  explicit PushPacketSource(std::size_t capacity = 4096, std::string name = "push")
      : q_(capacity), name_(std::move(name)) {}
  void push(ouster::RawPacket p) { q_.push(std::move(p)); }
  void close() { q_.close(); }
  ouster::ReadResult read(ouster::RawPacket& out, int timeout_ms) override;
  std::string describe() const override { return "packets:" + name_; }
  std::uint64_t dropped() const { return q_.dropped(); }

 private:
  PushQueue<ouster::RawPacket> q_;
  std::string name_;
};

// Images are normalised by camera::makeFrame exactly as OpenCV-sourced ones are.
class PushFrameSource final : public camera::FrameSource {
 public:
  PushFrameSource(const camera::CameraConfig& cfg, bool resize_to_model = true,
                  std::size_t capacity = 4, std::string name = "push");
  void push(cv::Mat image, TimeNs stamp);
  void close() { q_.close(); }
  camera::FrameStatus read(CameraFrame& out) override;
  std::string describe() const override { return "frames:" + name_; }
  const camera::CameraConfig& config() const override { return cfg_; }
  const camera::FrameSourceCounters& counters() const override { return counters_; }
  std::uint64_t dropped() const { return q_.dropped(); }

 private:
  struct Item {
    cv::Mat image;
    TimeNs stamp;
  };
  camera::CameraConfig cfg_;
  bool resize_;
  PushQueue<Item> q_;
  std::string name_;
  camera::FrameSourceCounters counters_;
};

class PushDetectionSource final : public detections::DetectionSource {
 public:
  explicit PushDetectionSource(std::size_t capacity = 8, std::string name = "push")
      : q_(capacity), name_(std::move(name)) {}
  void push(DetectionFrame f) { q_.push(std::move(f)); }
  // The wire form (detections::encodeDetections); a message that fails to decode is counted
  // as rejected and dropped. Returns the decode result.
  detections::DecodeError pushEncoded(std::span<const std::uint8_t> bytes);
  void close() { q_.close(); }
  detections::DetectionStatus read(DetectionFrame& out) override;
  std::string describe() const override { return "detections:" + name_; }
  // Updated by read(): read it from the reading thread.
  const detections::DetectionCounters& counters() const override { return counters_; }

 private:
  PushQueue<DetectionFrame> q_;
  std::string name_;
  std::atomic<std::uint64_t> rejected_{0};  // written by the pushing thread
  detections::DetectionCounters counters_;  // owned by the reading thread
};

class PushOdometrySource final : public odom::OdometrySource {
 public:
  explicit PushOdometrySource(std::size_t capacity = 64, std::string name = "push")
      : q_(capacity), name_(std::move(name)) {}
  void push(const Odometry& o) { q_.push(o); }
  void close() { q_.close(); }
  odom::SourceStatus read(Odometry& out) override;
  std::string describe() const override { return "odometry:" + name_; }
  std::uint64_t dropped() const { return q_.dropped(); }

 private:
  PushQueue<Odometry> q_;
  std::string name_;
};

}  // namespace vantage::drivers
