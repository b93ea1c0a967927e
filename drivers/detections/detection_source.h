// Instance detections in: per camera frame, masks, boxes, labels and scores — from the simulator
// or, over DDS, from an external instance-segmentation process (e.g. YOLOv8-seg).
#pragma once

#include <cstdint>
#include <string>

#include "core/sensors/camera_frame.h"

namespace vantage::detections {

struct DetectionCounters {
  std::uint64_t frames = 0;    // delivered
  std::uint64_t rejected = 0;  // messages that failed to decode (see DecodeError)
  std::uint64_t detections = 0;
};

enum class DetectionStatus { Frame, NotReady, End };

class DetectionSource {
 public:
  virtual ~DetectionSource() = default;
  // Frame: `out` holds the detections made on the camera frame stamped out.stamp.
  virtual DetectionStatus read(DetectionFrame& out) = 0;
  virtual std::string describe() const = 0;
  virtual const DetectionCounters& counters() const = 0;
};

}  // namespace vantage::detections
