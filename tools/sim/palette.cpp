#include "tools/sim/palette.h"

#include <functional>
#include <map>

namespace vantage::sim {

cv::Vec3b labelColor(const std::string& label) {
  // RGB, converted to BGR below.
  static const std::map<std::string, cv::Vec3b> rgb = {
      {"floor", {118, 124, 134}},
      {"ceiling", {240, 240, 236}},
      {"wall", {228, 218, 196}},
      {"door", {128, 92, 60}},
      {"chair", {215, 50, 40}},
      {"forklift", {245, 195, 20}},
      {"robot_arm", {255, 130, 10}},
      {"window_frame", {30, 180, 210}},
      {"work_platform", {60, 175, 70}},
      {"traffic_cone", {255, 80, 0}},
      {"desk", {165, 125, 85}},
      {"table", {175, 135, 95}},
      {"shelf", {125, 95, 65}},
      {"cabinet", {150, 152, 162}},
      {"sofa", {95, 70, 130}},
      {"plant", {50, 140, 55}},
      {"counter", {180, 160, 140}},
      {"pillar", {200, 200, 200}},
      {"rack", {40, 80, 175}},
      {"pallet", {180, 140, 90}},
      {"conveyor", {95, 95, 100}},
      {"machine", {80, 135, 155}},
      {"fence", {210, 205, 60}},
      {"barrel", {30, 70, 160}},
      {"boxes", {195, 155, 105}},
      {"lumber", {205, 165, 105}},
      {"stud_wall", {215, 185, 125}},
      {"sawhorse", {160, 110, 60}},
      {"bucket", {70, 110, 200}},
      {"drywall", {230, 230, 225}},
      {"background", {160, 160, 160}},
      {"whiteboard", {235, 238, 242}},
      {"bin", {60, 65, 75}},
  };
  auto it = rgb.find(label);
  cv::Vec3b c;
  if (it != rgb.end()) {
    c = it->second;
  } else {
    const std::size_t h = std::hash<std::string>{}(label);
    c = cv::Vec3b(static_cast<uchar>(60 + h % 180), static_cast<uchar>(60 + (h >> 8) % 180),
                  static_cast<uchar>(60 + (h >> 16) % 180));
  }
  return cv::Vec3b(c[2], c[1], c[0]);
}

cv::Vec3f instanceTint(int instance) {
  // Mostly brightness, a little hue, so that a label keeps its colour.
  const unsigned h = static_cast<unsigned>(instance) * 2654435761u;
  const float b = 0.86f + 0.28f * static_cast<float>(h % 1000) / 1000.0f;
  auto hue = [](unsigned v) { return 0.96f + 0.08f * static_cast<float>(v % 1000) / 1000.0f; };
  return cv::Vec3f(b * hue(h >> 10), b * hue(h >> 20), b * hue(h >> 5));
}

}  // namespace vantage::sim
