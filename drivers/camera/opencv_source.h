// Camera frames through OpenCV VideoCapture: a video file, a printf-style image sequence
// ("frames/img_%04d.jpg") or a stream URL (rtsp://, http://…).
#pragma once

#include <memory>
#include <opencv2/videoio.hpp>

#include "drivers/camera/frame_source.h"

namespace vantage::camera {

struct OpenCvSourceConfig {
  std::string uri;              // file, image-sequence pattern or URL
  double rate_hz = 0;           // recorded frame rate for stamps; 0 = the container's, else 1 Hz
  TimeNs start_time_ns = 0;     // stamp of the first frame of a recording
  bool resize_to_model = true;  // resize images whose size differs from the model
  bool loop = false;            // restart a recording at its end (stamps keep increasing)

  template <class V>
  void visit(V& v) {
    v.field("uri", uri, "video file, image sequence pattern (%0Nd) or stream URL");
    v.field("rate_hz", rate_hz, "frame rate of a recording (0 = from the file)", cfg::Range{0, 120},
            "Hz");
    v.field("resize_to_model", resize_to_model, "resize images to the camera model size");
    v.field("loop", loop, "restart a recording when it ends");
  }
};

// Recordings are stamped start_time_ns + index / rate (reproducible, whatever the decode speed).
// Live URLs are stamped by `clock` at the moment the frame is grabbed.
class OpenCvFrameSource final : public FrameSource {
 public:
  // Throws std::runtime_error naming the uri when OpenCV cannot open it.
  OpenCvFrameSource(const OpenCvSourceConfig& src, const CameraConfig& cam,
                    std::function<TimeNs()> clock = {});

  FrameStatus read(CameraFrame& out) override;
  std::string describe() const override { return "opencv:" + src_.uri; }
  const CameraConfig& config() const override { return cam_; }
  const FrameSourceCounters& counters() const override { return counters_; }
  bool live() const { return live_; }

  static bool isStreamUrl(const std::string& uri);
  static bool isImageSequence(const std::string& uri);

 private:
  void open();

  OpenCvSourceConfig src_;
  CameraConfig cam_;
  std::function<TimeNs()> clock_;
  cv::VideoCapture cap_;
  bool live_ = false;
  double period_ns_ = 1e9;
  std::int64_t index_ = 0;
  FrameSourceCounters counters_;
};

}  // namespace vantage::camera
