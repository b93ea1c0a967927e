// Panoramic camera frames in: one interface for every producer — the simulator, OpenCV
// (a video file, an image sequence or a stream URL) and DDS sensor_msgs/CompressedImage.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "core/common/config_fields.h"
#include "core/common/time.h"
#include "core/robot/profile.h"
#include "core/sensors/camera_frame.h"

namespace vantage::camera {

// What every source knows about the camera it delivers: the Eq. 1–2 model of its images and
// the two rigid transforms that place it (camera on the body, LiDAR sensor frame → camera).
struct CameraConfig {
  PanoramaModel model;
  Mount mount;            // T_B_C: camera frame C on the body B
  Mount lidar_to_camera;  // T_C_S: the LiDAR sensor frame S expressed in C

  template <class V>
  void visit(V& v) {
    v.section("model", model);
    v.section("mount", mount);
    v.section("lidar_to_camera", lidar_to_camera);
  }
  Pose3 T_B_C() const { return mount.pose(); }
  Pose3 T_C_S() const { return lidar_to_camera.pose(); }
};

struct FrameSourceCounters {
  std::uint64_t frames = 0;         // delivered
  std::uint64_t read_failures = 0;  // the backend returned no image (stream hiccup, bad file)
  std::uint64_t size_mismatch = 0;  // image not model.width × model.height (and not resized)
  std::uint64_t resized = 0;        // resized to the model size
  std::uint64_t converted = 0;      // grey/BGRA converted to BGR
};

enum class FrameStatus { Frame, NotReady, End };

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Frame: `out` holds a BGR image of model.width × model.height, its stamp, model and T_B_C.
  // NotReady: nothing new yet (live sources). End: the source is exhausted or closed.
  virtual FrameStatus read(CameraFrame& out) = 0;
  virtual std::string describe() const = 0;
  virtual const CameraConfig& config() const = 0;
  virtual const FrameSourceCounters& counters() const = 0;
};

// Makes a decoded image into a frame of `cfg`: checks or fixes its size and pixel format and
// fills model and extrinsic. Returns false (counted) when the image cannot be used. Shared by
// every source, so the simulator and DDS behave exactly as OpenCV does.
bool makeFrame(const cv::Mat& image, TimeNs stamp, const CameraConfig& cfg, bool resize_to_model,
               CameraFrame& out, FrameSourceCounters& counters);

}  // namespace vantage::camera
