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
class VoxelRay {
 public:
  VoxelRay(const Vec3& W_a, const Vec3& W_b, double resolution) {
    const double inv_res = 1.0 / resolution;
    const Vec3 d = W_b - W_a;
    for (int i = 0; i < 3; ++i) {
      key_[i] = static_cast<int>(std::floor(W_a[i] * inv_res));
      const int end = static_cast<int>(std::floor(W_b[i] * inv_res));
      remaining_[i] = std::abs(end - key_[i]);
      step_[i] = end > key_[i] ? 1 : -1;
      if (remaining_[i] == 0) {
        t_max_[i] = t_delta_[i] = std::numeric_limits<double>::infinity();
        continue;
      }
      // d[i] cannot be 0 here: the end cell differs on this axis.
      const double border = (key_[i] + (step_[i] > 0 ? 1 : 0)) * resolution;
      t_max_[i] = (border - W_a[i]) / d[i];
      t_delta_[i] = resolution / std::abs(d[i]);
    }
    left_ = remaining_[0] + remaining_[1] + remaining_[2];
  }

  bool done() const { return done_; }
  const Eigen::Vector3i& key() const { return key_; }
  // Cells still to come after the current one.
  int left() const { return left_; }
  // Segment parameter (0 at a, 1 at b) where the walk leaves the current cell.
  double exitT() const { return std::min({t_max_[0], t_max_[1], t_max_[2], 1.0}); }

  void next() {
    if (left_ == 0) {
      done_ = true;
      return;
    }
    int dim = t_max_[0] < t_max_[1] ? 0 : 1;
    if (!(t_max_[dim] < t_max_[2])) dim = 2;
    key_[dim] += step_[dim];
    t_max_[dim] += t_delta_[dim];
    if (--remaining_[dim] == 0) t_max_[dim] = std::numeric_limits<double>::infinity();
    --left_;
  }

 private:
  Eigen::Vector3i key_;
  int step_[3];
  int remaining_[3];
  double t_max_[3];
  double t_delta_[3];
  int left_ = 0;
  bool done_ = false;
};

}  // namespace vantage::mapping
