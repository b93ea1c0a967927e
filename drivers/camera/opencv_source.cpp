// OpenCV-backed camera frames, and the frame normalisation every source shares.
#include "drivers/camera/opencv_source.h"

#include <cctype>
#include <chrono>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace vantage::camera {

bool makeFrame(const cv::Mat& image, TimeNs stamp, const CameraConfig& cfg, bool resize_to_model,
               CameraFrame& out, FrameSourceCounters& counters) {
  if (image.empty() || image.depth() != CV_8U) {
    ++counters.read_failures;
    return false;
  }
  cv::Mat bgr;
  switch (image.channels()) {
    case 3:
      bgr = image;
      break;
    case 1:
      cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
      ++counters.converted;
      break;
    case 4:
      cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
      ++counters.converted;
      break;
    default:
      ++counters.read_failures;
      return false;
  }
  const int w = cfg.model.width, h = cfg.model.height;
  if (bgr.cols != w || bgr.rows != h) {
    if (!resize_to_model) {
      ++counters.size_mismatch;
      return false;
    }
    cv::Mat r;
    cv::resize(bgr, r, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    bgr = r;
    ++counters.resized;
  }
  out.stamp = stamp;
  out.bgr = bgr.isContinuous() && bgr.data != image.data ? bgr : bgr.clone();
  out.model = cfg.model;
  out.T_B_C = cfg.T_B_C();
  ++counters.frames;
  return true;
}

bool OpenCvFrameSource::isStreamUrl(const std::string& uri) {
  // "<scheme>://", scheme = letter followed by letters, digits, '+', '-', '.'.
  const auto sep = uri.find("://");
  if (sep == std::string::npos || sep == 0 || !std::isalpha(static_cast<unsigned char>(uri[0])))
    return false;
  for (std::size_t i = 1; i < sep; ++i) {
    const unsigned char c = static_cast<unsigned char>(uri[i]);
    if (!std::isalnum(c) && c != '+' && c != '-' && c != '.') return false;
  }
  return uri.compare(0, sep, "file") != 0;
}

bool OpenCvFrameSource::isImageSequence(const std::string& uri) {
  // A printf integer conversion: '%', optional '0', optional width digits, 'd'.
  for (std::size_t i = uri.find('%'); i != std::string::npos; i = uri.find('%', i + 1)) {
    std::size_t j = i + 1;
    while (j < uri.size() && std::isdigit(static_cast<unsigned char>(uri[j]))) ++j;
    if (j < uri.size() && uri[j] == 'd') return true;
  }
  return false;
}

OpenCvFrameSource::OpenCvFrameSource(const OpenCvSourceConfig& src, const CameraConfig& cam,
                                     std::function<TimeNs()> clock)
    : src_(src), cam_(cam), clock_(std::move(clock)) {
  if (!clock_) {
    clock_ = [] {
      return static_cast<TimeNs>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::steady_clock::now().time_since_epoch())
                                     .count());
    };
  }
  live_ = isStreamUrl(src_.uri);
  open();
  double rate = src_.rate_hz;
  if (rate <= 0 && !isImageSequence(src_.uri)) rate = cap_.get(cv::CAP_PROP_FPS);
  if (!(rate > 0 && rate < 1000)) rate = 1.0;
  period_ns_ = 1e9 / rate;
}

void OpenCvFrameSource::open() {
  const int api = isImageSequence(src_.uri) ? cv::CAP_IMAGES : cv::CAP_ANY;
  if (!cap_.open(src_.uri, api))
    throw std::runtime_error("camera: OpenCV cannot open '" + src_.uri + "'");
}

FrameStatus OpenCvFrameSource::read(CameraFrame& out) {
  bool reopened = false;
  for (;;) {
    cv::Mat image;
    if (!cap_.read(image) || image.empty()) {
      if (live_) {
        ++counters_.read_failures;
        return FrameStatus::NotReady;
      }
      if (src_.loop && index_ > 0 && !reopened) {
        cap_.release();
        open();
        reopened = true;
        continue;
      }
      return FrameStatus::End;
    }
    reopened = false;
    const TimeNs stamp =
        live_ ? clock_()
              : src_.start_time_ns + static_cast<TimeNs>(static_cast<double>(index_) * period_ns_);
    ++index_;
    if (makeFrame(image, stamp, cam_, src_.resize_to_model, out, counters_))
      return FrameStatus::Frame;
    if (live_) return FrameStatus::NotReady;
    // An unusable recorded frame is skipped (counted); the next one is tried.
  }
}

}  // namespace vantage::camera
