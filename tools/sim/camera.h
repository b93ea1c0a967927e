// The simulated Spot CAM: an equirectangular panorama rendered with Embree at the body pose,
// and a simulated instance detector on its instance-id image — ground truth by default (as in
// the paper's benchmark), with optional false negatives, false-positive blobs, mask erosion or
// dilation and label confusion for robustness tests.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/config_fields.h"
#include "core/sensors/camera_frame.h"
#include "core/sensors/panorama.h"
#include "tools/sim/render.h"
#include "tools/sim/world.h"

namespace vantage::sim {

struct DetectorConfig {
  int min_pixels = 40;                     // smaller visible instances are not detected
  double false_negative_rate = 0.0;        // probability to miss a visible target
  double false_positives_per_frame = 0.0;  // mean number of spurious blobs per frame
  int mask_dilate_px = 0;                  // > 0 dilates, < 0 erodes every mask
  double label_confusion_rate = 0.0;       // probability to report another target label
  double score_min = 0.9;                  // true detections score in [score_min, 1]

  template <class V>
  void visit(V& v) {
    v.field("min_pixels", min_pixels, "smallest detectable instance", cfg::Range{1, 1e6}, "px");
    v.field("false_negative_rate", false_negative_rate, "chance to miss a visible target",
            cfg::Range{0, 1}, "");
    v.field("false_positives_per_frame", false_positives_per_frame,
            "mean number of spurious detections per frame", cfg::Range{0, 100}, "");
    v.field("mask_dilate_px", mask_dilate_px, "mask dilation (> 0) or erosion (< 0)",
            cfg::Range{-50, 50}, "px");
    v.field("label_confusion_rate", label_confusion_rate, "chance to report another target label",
            cfg::Range{0, 1}, "");
    v.field("score_min", score_min, "lowest score of a true detection", cfg::Range{0, 1}, "");
  }
};

struct CameraSimConfig {
  PanoramaModel model;
  double rate_hz = 2.0;
  double max_range_m = 60.0;
  DetectorConfig detector;

  template <class V>
  void visit(V& v) {
    v.section("model", model);
    v.field("rate_hz", rate_hz, "frame rate", cfg::Range{0.1, 30}, "Hz");
    v.field("max_range_m", max_range_m, "rendering range", cfg::Range{1, 1000}, "m");
    v.section("detector", detector);
  }
};

// Detections of the target instances visible in an instance image (ground truth), then the
// configured degradations. `frame_index` keys the random choices (deterministic per frame).
DetectionFrame detectInstances(const World& world, const cv::Mat& instances,
                               const DetectorConfig& config, std::uint64_t seed,
                               std::uint64_t frame_index, TimeNs stamp);

}  // namespace vantage::sim
