// Synthetic LiDAR scans of a furnished room for the occupancy map's tests and benchmark: an
// OS-1-128-like fan (128 beams over ±22.5°, 1024 columns) ray-cast analytically against boxes
// and a sphere, optionally with range noise and sensor motion during the sweep.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "core/geometry/aabb.h"
#include "core/geometry/types.h"

namespace vantage::mapping::synthetic {

struct SyntheticScan {
  std::vector<Vec3f> origins;
  std::vector<Vec3f> points;
};

class RoomScene {
 public:
  // 16 × 10 × 3 m room: from the middle, the far walls are beyond an 8 m range.
  RoomScene() {
    room_ = Aabb3::fromMinMax(Vec3(-6, -5, 0), Vec3(10, 5, 3));
    boxes_ = {
        Aabb3::fromMinMax(Vec3(1.0, -0.6, 0.70), Vec3(2.2, 0.6, 0.76)),    // table top
        Aabb3::fromMinMax(Vec3(1.05, -0.55, 0.0), Vec3(1.1, -0.5, 0.70)),  // table legs
        Aabb3::fromMinMax(Vec3(2.1, -0.55, 0.0), Vec3(2.15, -0.5, 0.70)),
        Aabb3::fromMinMax(Vec3(1.05, 0.5, 0.0), Vec3(1.1, 0.55, 0.70)),
        Aabb3::fromMinMax(Vec3(2.1, 0.5, 0.0), Vec3(2.15, 0.55, 0.70)),
        Aabb3::fromMinMax(Vec3(-3.0, 2.0, 0.0), Vec3(-2.4, 4.5, 2.0)),  // cabinet
        Aabb3::fromMinMax(Vec3(4.0, -2.0, 0.0), Vec3(4.4, -1.6, 3.0)),  // pillar
        Aabb3::fromMinMax(Vec3(2.5, 2.0, 0.0), Vec3(3.1, 2.6, 0.5)),    // crate
        Aabb3::fromMinMax(Vec3(6.5, -4.0, 0.0), Vec3(7.5, 1.0, 1.1)),   // shelf
    };
  }

  // Distance along unit direction d from p (inside the room) to the first surface.
  double cast(const Vec3& p, const Vec3& d) const {
    double t = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {  // room walls, seen from inside
      if (d[a] > 0) t = std::min(t, (room_.max[a] - p[a]) / d[a]);
      if (d[a] < 0) t = std::min(t, (room_.min[a] - p[a]) / d[a]);
    }
    for (const Aabb3& b : boxes_) {
      double t0 = 0.0, t1 = t;
      bool hit = true;
      for (int a = 0; a < 3 && hit; ++a) {
        if (d[a] == 0.0) {
          hit = p[a] >= b.min[a] && p[a] <= b.max[a];
          continue;
        }
        double ta = (b.min[a] - p[a]) / d[a], tb = (b.max[a] - p[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        hit = t0 <= t1;
      }
      if (hit && t0 > 0.0) t = std::min(t, t0);
    }
    const Vec3 oc = p - sphere_center_;
    const double b = oc.dot(d), c = oc.squaredNorm() - sphere_radius_ * sphere_radius_;
    const double disc = b * b - c;
    if (disc >= 0) {
      const double ts = -b - std::sqrt(disc);
      if (ts > 0) t = std::min(t, ts);
    }
    return t;
  }

  // One sweep from `pose` (sensor frame: x forward, z up). The sensor moves by `motion`
  // (world frame) over the sweep, column by column. Range noise is Gaussian with sigma_m.
  SyntheticScan scan(const Pose3& pose, int rows = 128, int columns = 1024, double sigma_m = 0.0,
                     const Vec3& motion = Vec3::Zero(), unsigned seed = 7) const {
    SyntheticScan s;
    s.origins.reserve(static_cast<std::size_t>(rows) * columns);
    s.points.reserve(static_cast<std::size_t>(rows) * columns);
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, sigma_m > 0 ? sigma_m : 1.0);
    const double fov = 22.5 * kPi / 180.0;
    for (int c = 0; c < columns; ++c) {
      const Vec3 origin = pose.translation() + motion * (static_cast<double>(c) / columns);
      const double az = 2.0 * kPi * c / columns;
      for (int r = 0; r < rows; ++r) {
        const double el = rows > 1 ? -fov + 2.0 * fov * r / (rows - 1) : 0.0;
        const Vec3 d = pose.linear() *
                       Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        double range = cast(origin, d);
        if (sigma_m > 0) range += noise(rng);
        s.origins.push_back(origin.cast<float>());
        s.points.push_back((origin + range * d).cast<float>());
      }
    }
    return s;
  }

  // A few poses spread over the room, 0.8 m above the floor.
  static std::vector<Pose3> poses() {
    return {poseFromXyzRpy(0.0, 0.0, 0.8, 0, 0, 0.0), poseFromXyzRpy(3.0, 1.0, 0.8, 0, 0, 0.7),
            poseFromXyzRpy(-3.5, -2.0, 0.8, 0, 0, -1.2), poseFromXyzRpy(6.0, 2.5, 0.8, 0, 0, 2.5)};
  }

 private:
  Aabb3 room_;
  std::vector<Aabb3> boxes_;
  Vec3 sphere_center_{-1.5, -2.5, 0.6};
  double sphere_radius_ = 0.45;
};

}  // namespace vantage::mapping::synthetic
