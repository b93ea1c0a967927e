#include "firmware/output/cloud_render.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/geometry/aabb.h"

namespace vantage::out {

cv::Vec3b colormap(double t) {
  t = std::clamp(t, 0.0, 1.0);
  // Piecewise-linear blue → cyan → green → yellow → red.
  static const double stops[5][3] = {
      {48, 18, 59}, {40, 160, 230}, {80, 220, 80}, {250, 200, 40}, {200, 30, 20}};  // RGB
  const double x = t * 4.0;
  const int i = std::min(3, static_cast<int>(x));
  const double f = x - i;
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c) {
    const double v = stops[i][c] + f * (stops[i + 1][c] - stops[i][c]);
    out[2 - c] = static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0));
  }
  return out;
}

cv::Mat renderCloud(const std::vector<Vec3f>& points, const CloudView& view) {
  cv::Mat img(view.height_px, view.width_px, CV_8UC3, cv::Scalar(250, 250, 250));
  if (points.empty()) return img;
  Aabb3 box;
  for (const auto& p : points) box.extend(p.cast<double>());
  const Vec3 c = box.center();
  const double radius = std::max(0.05, 0.5 * box.size().norm());
  const double az = view.azimuth_deg * kPi / 180.0, el = view.elevation_deg * kPi / 180.0;
  const Vec3 dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  const double fov = 40.0 * kPi / 180.0;
  const double dist = radius / std::sin(0.5 * fov) * 1.05;
  const Vec3 eye = c + dir * dist;
  const Vec3 fwd = (c - eye).normalized();
  Vec3 right = fwd.cross(Vec3::UnitZ());
  if (right.norm() < 1e-6) right = Vec3::UnitX();
  right.normalize();
  const Vec3 up = right.cross(fwd);
  const double f = 0.5 * std::min(view.width_px, view.height_px) / std::tan(0.5 * fov);
  cv::Mat depth(view.height_px, view.width_px, CV_32F,
                cv::Scalar(std::numeric_limits<float>::max()));
  const double zmin = box.min.z(), zspan = std::max(1e-3, box.max.z() - box.min.z());
  const int r = std::max(0, static_cast<int>(std::ceil(view.point_radius_px - 0.5)));
  for (const auto& pf : points) {
    const Vec3 d = pf.cast<double>() - eye;
    const double z = d.dot(fwd);
    if (z <= 1e-3) continue;
    const double u = 0.5 * view.width_px + f * d.dot(right) / z;
    const double v = 0.5 * view.height_px - f * d.dot(up) / z;
    const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
    const double shade = std::clamp(1.25 - 0.5 * (z - (dist - radius)) / (2 * radius), 0.5, 1.0);
    const cv::Vec3b col = colormap((pf.z() - zmin) / zspan);
    const cv::Vec3b shaded(static_cast<std::uint8_t>(col[0] * shade),
                           static_cast<std::uint8_t>(col[1] * shade),
                           static_cast<std::uint8_t>(col[2] * shade));
    for (int dv = -r; dv <= r; ++dv) {
      for (int du = -r; du <= r; ++du) {
        if (du * du + dv * dv > view.point_radius_px * view.point_radius_px + 0.25) continue;
        const int x = iu + du, y = iv + dv;
        if (x < 0 || y < 0 || x >= view.width_px || y >= view.height_px) continue;
        float& zb = depth.at<float>(y, x);
        if (z < zb) {
          zb = static_cast<float>(z);
          img.at<cv::Vec3b>(y, x) = shaded;
        }
      }
    }
  }
  return img;
}

}  // namespace vantage::out
