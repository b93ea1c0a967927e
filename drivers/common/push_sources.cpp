// Push-fed driver sources.
#include "drivers/common/push_sources.h"

namespace vantage::drivers {

ouster::ReadResult PushPacketSource::read(ouster::RawPacket& out, int timeout_ms) {
  if (auto p = q_.pop(timeout_ms)) {
    out = std::move(*p);
    return ouster::ReadResult::Packet;
  }
  return q_.closedAndEmpty() ? ouster::ReadResult::End : ouster::ReadResult::Timeout;
}

PushFrameSource::PushFrameSource(const camera::CameraConfig& cfg, bool resize_to_model,
                                 std::size_t capacity, std::string name)
    : cfg_(cfg), resize_(resize_to_model), q_(capacity), name_(std::move(name)) {}

void PushFrameSource::push(cv::Mat image, TimeNs stamp) { q_.push(Item{std::move(image), stamp}); }

camera::FrameStatus PushFrameSource::read(CameraFrame& out) {
  while (auto item = q_.pop()) {
    if (camera::makeFrame(item->image, item->stamp, cfg_, resize_, out, counters_))
      return camera::FrameStatus::Frame;
  }
  return q_.closedAndEmpty() ? camera::FrameStatus::End : camera::FrameStatus::NotReady;
}

detections::DecodeError PushDetectionSource::pushEncoded(std::span<const std::uint8_t> bytes) {
  detections::DecodedDetections d = detections::decodeDetections(bytes);
  if (d.error != detections::DecodeError::None) {
    ++rejected_;
    return d.error;
  }
  q_.push(std::move(d.frame));
  return detections::DecodeError::None;
}

detections::DetectionStatus PushDetectionSource::read(DetectionFrame& out) {
  counters_.rejected = rejected_.load();
  if (auto f = q_.pop()) {
    out = std::move(*f);
    ++counters_.frames;
    counters_.detections += out.detections.size();
    return detections::DetectionStatus::Frame;
  }
  return q_.closedAndEmpty() ? detections::DetectionStatus::End
                             : detections::DetectionStatus::NotReady;
}

odom::SourceStatus PushOdometrySource::read(Odometry& out) {
  if (auto o = q_.pop()) {
    out = *o;
    return odom::SourceStatus::Message;
  }
  return q_.closedAndEmpty() ? odom::SourceStatus::End : odom::SourceStatus::NotReady;
}

}  // namespace vantage::drivers
