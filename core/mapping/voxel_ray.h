// Amanatides–Woo traversal of the grid cells a segment crosses, for queries on the occupancy map
// (visibility, information gain, edge checks). Header-only so that a caller's loop inlines.
//
//   for (VoxelRay ray(W_a, W_b, map.resolution()); !ray.done(); ray.next()) use(ray.key());
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>

#include "core/geometry/types.h"

namespace vantage::mapping {

// Visits every cell from the one holding W_a to the one holding W_b, both included, each once,
// in order along the segment. Cell k covers [k·res, (k+1)·res) on each axis (OccupancyMap's
// grid). The walk always ends exactly in b's cell: an axis stops stepping once it has reached
// b's index, so rounding near cell corners cannot carry the walk past the end.
//
// Steps are branch-free in fixed point (segment parameter × 2^40, exact integer sums): a
// double-precision walk mispredicts its axis choice about every other step. ~1–2 ns per cell.
class VoxelRay {
 public:
  VoxelRay(const Vec3& W_a, const Vec3& W_b, double resolution) {
    const double inv_res = 1.0 / resolution;
    const Vec3 d = W_b - W_a;
    for (int i = 0; i < 3; ++i) {
      key_[i] = floorToInt(W_a[i] * inv_res);
      const int end = floorToInt(W_b[i] * inv_res);
      const int remaining = end > key_[i] ? end - key_[i] : key_[i] - end;
      step_[i] = end > key_[i] ? 1 : -1;
      left_ += remaining;
      if (remaining == 0) {
        t_[i] = stop_[i] = kNever;
        dt_[i] = 0;
        continue;
      }
      // d[i] cannot be 0 here: the end cell differs on this axis.
      const double border = (key_[i] + (step_[i] > 0 ? 1 : 0)) * resolution;
      t_[i] = fixed((border - W_a[i]) / d[i]);
      dt_[i] = fixed(resolution / std::abs(d[i]));
      // After `remaining` steps the axis is at b's index and must not step again.
      stop_[i] = t_[i] + static_cast<std::uint64_t>(remaining) * dt_[i];
    }
  }

  bool done() const { return done_; }
  const Eigen::Vector3i& key() const { return key_; }
  // Cells still to come after the current one.
  int left() const { return left_; }
  // Segment parameter (0 at a, 1 at b) where the walk leaves the current cell.
  double exitT() const {
    return std::min(static_cast<double>(std::min({t_[0], t_[1], t_[2]})) / kScale, 1.0);
  }

  void next() {
    if (left_ == 0) {
      done_ = true;
      return;
    }
    // All-ones mask of the axis with the smallest t (x before y before z on ties of the
    // smaller index, as OctoMap): values stay below 2^63, so a difference's sign is the test.
    const std::uint64_t lt01 = signMask(t_[0] - t_[1]);
    const std::uint64_t lt02 = signMask(t_[0] - t_[2]);
    const std::uint64_t lt12 = signMask(t_[1] - t_[2]);
    const std::uint64_t m[3] = {lt01 & lt02, ~lt01 & lt12, ~((lt01 & lt02) | (~lt01 & lt12))};
    for (int i = 0; i < 3; ++i) {
      t_[i] += dt_[i] & m[i];
      key_[i] += step_[i] & static_cast<int>(m[i]);
      t_[i] = t_[i] >= stop_[i] ? kNever : t_[i];
    }
    --left_;
  }

 private:
  static constexpr double kScale = 1099511627776.0;              // 2^40
  static constexpr std::uint64_t kCap = std::uint64_t{1} << 52;  // t and dt
  static constexpr std::uint64_t kNever = std::uint64_t{1} << 62;

  static int floorToInt(double v) {
    const double c = std::clamp(v, -2147483520.0, 2147483520.0);
    const int i = static_cast<int>(c);
    return i - (c < i ? 1 : 0);
  }
  static std::uint64_t fixed(double v) {
    if (!(v > 0.0)) return 0;
    return v >= kCap / kScale ? kCap : static_cast<std::uint64_t>(v * kScale);
  }
  static std::uint64_t signMask(std::uint64_t v) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(v) >> 63);
  }

  Eigen::Vector3i key_;
  int step_[3];
  std::uint64_t t_[3];
  std::uint64_t dt_[3];
  std::uint64_t stop_[3];
  int left_ = 0;
  bool done_ = false;
};

}  // namespace vantage::mapping
