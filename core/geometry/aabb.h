// Axis-aligned boxes and the overlap ratios the object models use (IoU, IoMin, IoMax, §IV-B).
#pragma once

#include <algorithm>
#include <limits>

#include "core/geometry/types.h"

namespace vantage {

struct Aabb3 {
  Vec3 min = Vec3::Constant(std::numeric_limits<double>::max());
  Vec3 max = Vec3::Constant(-std::numeric_limits<double>::max());

  static Aabb3 fromMinMax(const Vec3& lo, const Vec3& hi) { return Aabb3{lo, hi}; }
  bool empty() const { return (max.array() < min.array()).any(); }
  void extend(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void extend(const Aabb3& b) {
    if (b.empty()) return;
    min = min.cwiseMin(b.min);
    max = max.cwiseMax(b.max);
  }
  Vec3 center() const { return 0.5 * (min + max); }
  Vec3 size() const { return empty() ? Vec3::Zero() : Vec3(max - min); }
  double volume() const {
    const Vec3 s = size();
    return s.x() * s.y() * s.z();
  }
  bool contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  Aabb3 inflated(double margin) const {
    return Aabb3{min - Vec3::Constant(margin), max + Vec3::Constant(margin)};
  }
};

inline Aabb3 intersection(const Aabb3& a, const Aabb3& b) {
  return Aabb3{a.min.cwiseMax(b.min), a.max.cwiseMin(b.max)};
}

inline double intersectionVolume(const Aabb3& a, const Aabb3& b) {
  const Aabb3 i = intersection(a, b);
  return i.empty() ? 0.0 : i.volume();
}

// Intersection over union.
inline double iou(const Aabb3& a, const Aabb3& b) {
  const double inter = intersectionVolume(a, b);
  const double uni = a.volume() + b.volume() - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

// Intersection over the smaller box (IoMin: model merging).
inline double ioMin(const Aabb3& a, const Aabb3& b) {
  const double m = std::min(a.volume(), b.volume());
  return m > 0.0 ? intersectionVolume(a, b) / m : 0.0;
}

// Intersection over the larger box (IOMax: mask score).
inline double ioMax(const Aabb3& a, const Aabb3& b) {
  const double m = std::max(a.volume(), b.volume());
  return m > 0.0 ? intersectionVolume(a, b) / m : 0.0;
}

}  // namespace vantage
