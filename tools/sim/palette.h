// Colours of the semantic labels in rendered images (panorama, top-down), chosen so that a
// person tells the classes apart; unknown labels get a stable colour from their name.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace vantage::sim {

// BGR colour of a label.
cv::Vec3b labelColor(const std::string& label);
// A small per-instance variation (±12%) so that neighbouring objects of one label differ.
cv::Vec3f instanceTint(int instance);

}  // namespace vantage::sim
