// A panoramic camera frame and the instance detections made on it (§IV-A inputs).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/common/time.h"
#include "core/geometry/types.h"
#include "core/sensors/panorama.h"

namespace vantage {

struct CameraFrame {
  TimeNs stamp = 0;
  cv::Mat bgr;                      // CV_8UC3, model.height × model.width
  PanoramaModel model;              // Eq. 1-2 parameters of this image
  Pose3 T_B_C = Pose3::Identity();  // camera mount on the body
};

// One detected instance: pixel box, binary mask cropped to the box, label and score.
struct Detection {
  std::int32_t track_id = -1;  // the detector's instance id if it has one (sim: ground truth)
  std::string label;           // semantic label, e.g. "chair"
  float score = 0.0f;          // detector confidence in [0, 1]
  cv::Rect box;                // in image pixels; may wrap: x + width can exceed image width
  cv::Mat mask;                // CV_8U, box.height × box.width, nonzero = inside the instance

  bool contains(int x, int y) const {
    const int lx = x - box.x, ly = y - box.y;
    if (lx < 0 || ly < 0 || lx >= box.width || ly >= box.height) return false;
    return mask.at<std::uint8_t>(ly, lx) != 0;
  }
  int area() const { return mask.empty() ? 0 : cv::countNonZero(mask); }
};

struct DetectionFrame {
  TimeNs stamp = 0;  // stamp of the camera frame the detections were made on
  std::vector<Detection> detections;
};

}  // namespace vantage
