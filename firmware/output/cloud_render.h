// Renders a point cloud into an image a person can look at: a perspective view from above and
// aside, points splatted with a depth buffer, coloured by height and shaded by distance.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "core/geometry/types.h"

namespace vantage::out {

struct CloudView {
  int width_px = 480;
  int height_px = 360;
  double azimuth_deg = 35;    // camera direction around the cloud, from +x
  double elevation_deg = 30;  // above the horizontal
  double point_radius_px = 1.5;
};

cv::Mat renderCloud(const std::vector<Vec3f>& points, const CloudView& view = {});

// Turbo-like colour for t in [0, 1] (BGR).
cv::Vec3b colormap(double t);

}  // namespace vantage::out
