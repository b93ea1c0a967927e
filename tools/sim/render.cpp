#include "tools/sim/render.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "tools/sim/palette.h"

namespace vantage::sim {
namespace {

// Base colour of every instance (label colour × instance tint), looked up once per image.
std::vector<cv::Vec3f> instanceColors(const World& world) {
  std::vector<cv::Vec3f> out(world.instances().size() + 1, cv::Vec3f(0, 0, 0));
  for (const Instance& inst : world.instances()) {
    const cv::Vec3b base = labelColor(inst.label);
    const cv::Vec3f tint = instanceTint(inst.id);
    out[inst.id] = cv::Vec3f(base[0] * tint[0], base[1] * tint[1], base[2] * tint[2]);
  }
  return out;
}

cv::Vec3b shade(const cv::Vec3f& base, const Vec3f& W_n, const Vec3f& W_d, float t) {
  Vec3f n = W_n;
  if (n.dot(W_d) > 0) n = -n;  // two-sided: the face towards the viewer
  static const Vec3f sun = Vec3f(0.35f, 0.45f, 0.82f).normalized();
  const float head = std::abs(n.dot(W_d));
  const float lambert = 0.28f + 0.47f * head + 0.25f * std::max(0.0f, n.dot(sun)) +
                        0.15f * std::max(0.0f, -n.z());               // bounce light on ceilings
  const float falloff = 0.55f + 0.45f / (1.0f + t * (1.0f / 18.0f));  // no exp: per pixel
  const float k = lambert * falloff;
  return cv::Vec3b(cv::saturate_cast<uchar>(base[0] * k), cv::saturate_cast<uchar>(base[1] * k),
                   cv::saturate_cast<uchar>(base[2] * k));
}

}  // namespace

Panorama renderPanorama(const World& world, const PanoramaModel& model, const Pose3& T_W_C,
                        double max_range_m) {
  const int W = model.width, H = model.height;
  Panorama out;
  out.bgr.create(H, W, CV_8UC3);
  out.instances.create(H, W, CV_32S);
  out.depth.create(H, W, CV_32F);
  // Ray directions factor into a column part (azimuth) and a row part (elevation).
  std::vector<float> cos_az(W), sin_az(W), tan_el(H);
  for (int x = 0; x < W; ++x) {
    const double az = kPi - 2.0 * kPi * (x + 0.5) / W;
    cos_az[x] = static_cast<float>(std::cos(az));
    sin_az[x] = static_cast<float>(std::sin(az));
  }
  for (int y = 0; y < H; ++y) {
    const Vec3 r = model.ray(0.0, y + 0.5);
    tan_el[y] = static_cast<float>(r.z() / std::hypot(r.x(), r.y()));
  }
  const Eigen::Matrix3f R = T_W_C.linear().cast<float>();
  const Vec3f o = T_W_C.translation().cast<float>();
  const cv::Vec3b sky(235, 206, 170);
  const std::vector<cv::Vec3f> colors = instanceColors(world);
  Vec3f orig[16], dir[16], nrm[16];
  float t[16];
  int inst[16];
  int px[16], py[16];
  for (int y0 = 0; y0 < H; y0 += 4) {
    for (int x0 = 0; x0 < W; x0 += 4) {
      int n = 0;
      for (int dy = 0; dy < 4 && y0 + dy < H; ++dy) {
        for (int dx = 0; dx < 4 && x0 + dx < W; ++dx) {
          const int x = x0 + dx, y = y0 + dy;
          const Vec3f C_d = Vec3f(cos_az[x], sin_az[x], tan_el[y]).normalized();
          orig[n] = o;
          dir[n] = R * C_d;
          t[n] = 0.0f;
          px[n] = x;
          py[n] = y;
          ++n;
        }
      }
      world.intersect16(orig, dir, 0.0f, static_cast<float>(max_range_m), n, t, inst, nrm, true);
      for (int i = 0; i < n; ++i) {
        if (t[i] < 0) {
          out.bgr.at<cv::Vec3b>(py[i], px[i]) = sky;
          out.instances.at<std::int32_t>(py[i], px[i]) = kNoInstance;
          out.depth.at<float>(py[i], px[i]) = 0.0f;
          continue;
        }
        out.bgr.at<cv::Vec3b>(py[i], px[i]) = shade(colors[inst[i]], nrm[i], dir[i], t[i]);
        out.instances.at<std::int32_t>(py[i], px[i]) = inst[i];
        out.depth.at<float>(py[i], px[i]) = t[i];
      }
    }
  }
  return out;
}

cv::Mat colorizeInstances(const cv::Mat& instances) {
  cv::Mat out(instances.size(), CV_8UC3);
  for (int y = 0; y < instances.rows; ++y) {
    for (int x = 0; x < instances.cols; ++x) {
      const int id = instances.at<std::int32_t>(y, x);
      if (id == kNoInstance) {
        out.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 0, 0);
        continue;
      }
      const unsigned h = static_cast<unsigned>(id) * 2654435761u;
      out.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>(40 + h % 215), static_cast<uchar>(40 + (h >> 8) % 215),
                    static_cast<uchar>(40 + (h >> 16) % 215));
    }
  }
  return out;
}

cv::Mat renderTopdown(const World& world, const TopdownOptions& opt) {
  const Aabb3& b = world.bounds();
  const double s = opt.px_per_m;
  const int W = std::max(1, static_cast<int>(std::ceil((b.max.x() - b.min.x()) * s)));
  const int H = std::max(1, static_cast<int>(std::ceil((b.max.y() - b.min.y()) * s)));
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(40, 40, 40));
  const float top = static_cast<float>(std::min(b.max.z() + 1.0, opt.cut_z_m));
  const float zspan = top;
  const Vec3f down(0, 0, -1);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const double x = b.min.x() + (u + 0.5) / s, y = b.max.y() - (v + 0.5) / s;
      Vec3f o(static_cast<float>(x), static_cast<float>(y), top);
      RayHit hit;
      bool ok = false;
      for (int k = 0; k < 6; ++k) {  // look through ceilings
        if (!world.intersect(o, down, 0.0f, 1e4f, &hit)) break;
        if (world.instance(hit.instance).label != "ceiling") {
          ok = true;
          break;
        }
        o.z() -= hit.t + 0.01f;
      }
      if (!ok) continue;
      // A ray starting inside a solid (a wall cut by the plan) must show that solid: probe
      // sideways — from inside, the first face met faces away from the probe's origin.
      RayHit side;
      const Vec3f o_cut(static_cast<float>(x), static_cast<float>(y), top);
      const bool inside =
          world.intersect(o_cut, Vec3f(1, 0, 0), 0.0f, 50.0f, &side) && side.W_normal.x() > 0.5f;
      const int shown = inside ? side.instance : hit.instance;
      const float z = inside ? zspan : o.z() - hit.t;
      const Instance& inst = world.instance(shown);
      const cv::Vec3b base = labelColor(inst.label);
      const cv::Vec3f tint = instanceTint(shown);
      const float k = (0.45f + 0.55f * std::clamp(z / zspan, 0.0f, 1.0f) * 1.4f) *
                      (inside ? 1.0f : 0.75f + 0.25f * std::abs(hit.W_normal.z()));
      cv::Vec3b c;
      for (int i = 0; i < 3; ++i)
        c[i] = cv::saturate_cast<uchar>(base[i] * tint[i] * std::min(k, 1.15f));
      img.at<cv::Vec3b>(v, u) = c;
    }
  }
  auto toPx = [&](double x, double y) {
    return cv::Point(static_cast<int>((x - b.min.x()) * s), static_cast<int>((b.max.y() - y) * s));
  };
  if (opt.reachable && !opt.reachable->empty()) {
    for (int v = 0; v < H; ++v) {
      for (int u = 0; u < W; ++u) {
        const double x = b.min.x() + (u + 0.5) / s, y = b.max.y() - (v + 0.5) / s;
        const int c =
            static_cast<int>(std::floor((x - opt.reachable_origin_x) / opt.reachable_res_m));
        const int r =
            static_cast<int>(std::floor((y - opt.reachable_origin_y) / opt.reachable_res_m));
        if (r < 0 || c < 0 || r >= opt.reachable->rows || c >= opt.reachable->cols) continue;
        if (!opt.reachable->at<uchar>(r, c)) continue;
        cv::Vec3b& px = img.at<cv::Vec3b>(v, u);
        px = cv::Vec3b(static_cast<uchar>(px[0] * 0.6 + 10), static_cast<uchar>(px[1] * 0.6 + 70),
                       static_cast<uchar>(px[2] * 0.6 + 10));
      }
    }
  }
  if (opt.path.size() > 1) {
    for (std::size_t i = 1; i < opt.path.size(); ++i) {
      cv::line(img, toPx(opt.path[i - 1].x(), opt.path[i - 1].y()),
               toPx(opt.path[i].x(), opt.path[i].y()), cv::Scalar(255, 0, 255), 2, cv::LINE_AA);
    }
  }
  // Start pose.
  const Pose2& st = world.start();
  const cv::Point sp = toPx(st.x, st.y);
  cv::circle(img, sp, std::max(3, static_cast<int>(0.35 * s)), cv::Scalar(0, 220, 0), 2,
             cv::LINE_AA);
  cv::arrowedLine(img, sp, toPx(st.x + 0.9 * std::cos(st.yaw), st.y + 0.9 * std::sin(st.yaw)),
                  cv::Scalar(0, 220, 0), 2, cv::LINE_AA, 0, 0.3);
  if (opt.labels) {
    const double fs = std::clamp(s / 40.0, 0.3, 0.6);
    for (int id : world.targets()) {
      const Instance& inst = world.instance(id);
      const cv::Point p0 = toPx(inst.W_box.min.x(), inst.W_box.max.y());
      const cv::Point p1 = toPx(inst.W_box.max.x(), inst.W_box.min.y());
      cv::rectangle(img, p0, p1, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      std::string text = inst.name;
      int base = 0;
      const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, fs, 1, &base);
      cv::Point tp(p0.x, p0.y - 3);
      if (tp.y - ts.height < 0) tp.y = p1.y + ts.height + 3;
      tp.x = std::clamp(tp.x, 0, std::max(0, W - ts.width));
      cv::putText(img, text, tp, cv::FONT_HERSHEY_SIMPLEX, fs, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
      cv::putText(img, text, tp, cv::FONT_HERSHEY_SIMPLEX, fs, cv::Scalar(255, 255, 255), 1,
                  cv::LINE_AA);
    }
  }
  return img;
}

}  // namespace vantage::sim
