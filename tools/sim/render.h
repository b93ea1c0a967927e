// Images of a world for people: the equirectangular panorama of the simulated Spot CAM (label
// colours, Lambert shading, distance falloff, plus the instance-id image), and a top-down
// plan view with the target objects boxed and named.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "core/geometry/types.h"
#include "core/sensors/panorama.h"
#include "tools/sim/world.h"

namespace vantage::sim {

struct Panorama {
  cv::Mat bgr;        // CV_8UC3
  cv::Mat instances;  // CV_32S, kNoInstance where nothing was hit
  cv::Mat depth;      // CV_32F, metres along the ray (0 = nothing)
};

// Renders the panorama seen from camera pose T_W_C (x forward, y left, z up).
Panorama renderPanorama(const World& world, const PanoramaModel& model, const Pose3& T_W_C,
                        double max_range_m = 60.0);

// Colour-codes an instance image (for looking at it).
cv::Mat colorizeInstances(const cv::Mat& instances);

struct TopdownOptions {
  double px_per_m = 20.0;
  double cut_z_m = 2.05;               // plan-view cut: geometry above is not drawn (lintels)
  bool labels = true;                  // box and name the targets
  const cv::Mat* reachable = nullptr;  // optional CV_8U mask over the same area to tint
  double reachable_origin_x = 0, reachable_origin_y = 0, reachable_res_m = 0.05;
  std::vector<Vec2> path;  // optional polyline to draw (world frame)
};

// Plan view looking down, ceiling removed; (0, 0) of the image is the top-left of the bounds.
cv::Mat renderTopdown(const World& world, const TopdownOptions& opt = {});

}  // namespace vantage::sim
