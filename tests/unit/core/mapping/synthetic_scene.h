// Synthetic scenes for the mapping tests and benchmarks: axis-aligned boxes on a floor, an
// OS-1-like LiDAR sweep with per-column times and range noise, and occlusion-aware instance masks.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry/pose_history.h"
#include "core/geometry/types.h"
#include "core/sensors/camera_frame.h"
#include "core/sensors/lidar_scan.h"
#include "core/sensors/panorama.h"

namespace vantage::mapping::synth {

struct Box {
  Vec3 lo, hi;
  int id = -1;  // -1 = background, >= 0 = object
};

struct Hit {
  double t;
  int id;
};

struct Scene {
  std::vector<Box> boxes;
  bool floor = true;  // the plane z = 0, background

  // Nearest hit of o + t·d (d unit) for t in (1e-6, t_max].
  std::optional<Hit> cast(const Vec3& o, const Vec3& d, double t_max) const {
    std::optional<Hit> best;
    if (floor && d.z() < -1e-12) {
      const double t = -o.z() / d.z();
      if (t > 1e-6 && t <= t_max) best = Hit{t, -1};
    }
    for (const Box& b : boxes) {
      double t0 = 1e-6, t1 = best ? best->t : t_max;
      bool miss = false;
      for (int a = 0; a < 3 && !miss; ++a) {
        if (std::abs(d[a]) < 1e-12) {
          if (o[a] < b.lo[a] || o[a] > b.hi[a]) miss = true;
          continue;
        }
        double ta = (b.lo[a] - o[a]) / d[a], tb = (b.hi[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) miss = true;
      }
      if (!miss) best = Hit{t0, b.id};
    }
    return best;
  }
};

// Points of the surface of a box, sampled on a grid of `step` (all six faces).
inline std::vector<Vec3f> boxSurface(const Vec3& lo, const Vec3& hi, double step) {
  std::vector<Vec3f> out;
  const Vec3 size = hi - lo;
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    const int nb = std::max(1, static_cast<int>(std::round(size[b] / step)));
    const int nc = std::max(1, static_cast<int>(std::round(size[c] / step)));
    for (double face : {lo[a], hi[a]}) {
      for (int i = 0; i <= nb; ++i) {
        for (int j = 0; j <= nc; ++j) {
          Vec3 p;
          p[a] = face;
          p[b] = lo[b] + size[b] * i / nb;
          p[c] = lo[c] + size[c] * j / nc;
          out.push_back(p.cast<float>());
        }
      }
    }
  }
  return out;
}

struct LidarModel {
  int rows = 64;
  int columns = 512;
  double vfov_deg = 45.0;  // symmetric about the horizon
  double max_range_m = 30.0;
  DurationNs sweep_ns = 100 * kNsPerMs;
};

// One sweep: column c fires at t0 + c·sweep/columns with the pose pose_at(t); noise is added
// along the ray (range noise), Gaussian with sigma_m.
inline LidarScan scanScene(const Scene& scene, const std::function<Pose3(TimeNs)>& T_W_B_at,
                           const Pose3& T_B_S, const LidarModel& lidar, TimeNs t0, double sigma_m,
                           std::uint32_t seed, std::vector<int>* hit_ids = nullptr) {
  LidarScan scan;
  scan.resize(lidar.rows, lidar.columns);
  scan.complete = true;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_m);
  if (hit_ids) hit_ids->assign(static_cast<std::size_t>(lidar.rows) * lidar.columns, -2);
  const double half = 0.5 * lidar.vfov_deg * kPi / 180.0;
  for (int c = 0; c < lidar.columns; ++c) {
    const TimeNs t = t0 + lidar.sweep_ns * c / lidar.columns;
    scan.column_time_ns[c] = t;
    scan.column_valid[c] = 1;
    const Pose3 T_W_S = T_W_B_at(t) * T_B_S;
    const double az = 2.0 * kPi * c / lidar.columns;
    for (int r = 0; r < lidar.rows; ++r) {
      const double el = half - 2.0 * half * r / std::max(1, lidar.rows - 1);
      const Vec3 S_d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const Vec3 W_d = T_W_S.linear() * S_d;
      const auto hit = scene.cast(T_W_S.translation(), W_d, lidar.max_range_m);
      if (!hit) continue;
      const double range = hit->t + (sigma_m > 0 ? noise(rng) : 0.0);
      const std::size_t i = scan.index(r, c);
      scan.range_m[i] = static_cast<float>(range);
      scan.S_points[i] = (S_d * range).cast<float>();
      if (hit_ids) (*hit_ids)[i] = hit->id;
    }
  }
  return scan;
}

// The instance mask of object `id` seen by the panoramic camera at T_W_C: every pixel whose
// first hit is that object. Returns nullopt when the object is not visible.
inline std::optional<Detection> renderDetection(const Scene& scene, int id, const Pose3& T_W_C,
                                                const PanoramaModel& cam, const std::string& label,
                                                int dilate_px = 0) {
  cv::Mat full(cam.height, cam.width, CV_8U, cv::Scalar(0));
  int count = 0;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const Vec3 W_d = T_W_C.linear() * cam.ray(x + 0.5, y + 0.5);
      const auto hit = scene.cast(T_W_C.translation(), W_d, 100.0);
      if (hit && hit->id == id) {
        full.at<std::uint8_t>(y, x) = 255;
        ++count;
      }
    }
  }
  if (count == 0) return std::nullopt;
  if (dilate_px > 0) {
    cv::Mat grown = full.clone();
    for (int y = 0; y < cam.height; ++y) {
      for (int x = 0; x < cam.width; ++x) {
        if (!full.at<std::uint8_t>(y, x)) continue;
        for (int dy = -dilate_px; dy <= dilate_px; ++dy) {
          for (int dx = -dilate_px; dx <= dilate_px; ++dx) {
            const int yy = y + dy;
            if (yy < 0 || yy >= cam.height) continue;
            grown.at<std::uint8_t>(yy, ((x + dx) % cam.width + cam.width) % cam.width) = 255;
          }
        }
      }
    }
    full = grown;
  }
  // Columns in use, circularly: the box starts after the widest empty gap (it may wrap).
  std::vector<int> used(cam.width, 0);
  int y0 = cam.height, y1 = -1;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      if (!full.at<std::uint8_t>(y, x)) continue;
      used[x] = 1;
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  }
  int best_gap = 0, gap_end = 0;
  for (int start = 0; start < cam.width; ++start) {
    if (used[start] || used[(start + cam.width - 1) % cam.width] == 0) continue;
    int len = 0;
    while (len < cam.width && !used[(start + len) % cam.width]) ++len;
    if (len > best_gap) {
      best_gap = len;
      gap_end = (start + len) % cam.width;
    }
  }
  Detection d;
  d.track_id = id;
  d.label = label;
  d.score = 0.9f;
  d.box = cv::Rect(gap_end, y0, cam.width - best_gap, y1 - y0 + 1);
  d.mask = cv::Mat(d.box.height, d.box.width, CV_8U, cv::Scalar(0));
  for (int ly = 0; ly < d.box.height; ++ly) {
    for (int lx = 0; lx < d.box.width; ++lx) {
      d.mask.at<std::uint8_t>(ly, lx) =
          full.at<std::uint8_t>(d.box.y + ly, (d.box.x + lx) % cam.width);
    }
  }
  return d;
}

// A detection whose mask is the full pixel box of the given points seen from T_W_C (grown by
// pad px); the box wraps when the points straddle the panorama's seam.
inline Detection boxDetection(const std::vector<Vec3f>& W_pts, const Pose3& T_W_C,
                              const PanoramaModel& cam, const std::string& label, int pad = 1) {
  std::vector<double> xs, ys;
  for (const Vec3f& p : W_pts) {
    const auto px = cam.project(T_W_C.inverse() * p.cast<double>());
    if (!px) continue;
    xs.push_back(px->x());
    ys.push_back(px->y());
  }
  if (xs.empty()) return Detection{};
  const auto [xmin_it, xmax_it] = std::minmax_element(xs.begin(), xs.end());
  if (*xmax_it - *xmin_it > cam.width / 2) {
    for (double& x : xs) {
      if (x < cam.width / 2) x += cam.width;
    }
  }
  const double x0 = *std::min_element(xs.begin(), xs.end());
  const double x1 = *std::max_element(xs.begin(), xs.end());
  const double y0 = *std::min_element(ys.begin(), ys.end());
  const double y1 = *std::max_element(ys.begin(), ys.end());
  Detection d;
  d.label = label;
  d.score = 0.9f;
  d.box = cv::Rect(static_cast<int>(x0) - pad, static_cast<int>(y0) - pad,
                   static_cast<int>(x1) - static_cast<int>(x0) + 1 + 2 * pad,
                   static_cast<int>(y1) - static_cast<int>(y0) + 1 + 2 * pad);
  if (d.box.x < 0) d.box.x += cam.width;
  d.mask = cv::Mat(d.box.height, d.box.width, CV_8U, cv::Scalar(255));
  return d;
}

inline PoseHistory staticPoses(const Pose3& T_W_B, TimeNs t0, TimeNs t1) {
  PoseHistory h;
  h.push(t0, T_W_B);
  h.push(t1, T_W_B);
  return h;
}

}  // namespace vantage::mapping::synth
