// A LiDAR scan placed in the world once per sweep, each return with the pose at its own column
// time (motion compensation); fusion, the dense clouds and the occupancy map all read it.
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

#include "core/common/time.h"
#include "core/geometry/pose_history.h"
#include "core/geometry/types.h"
#include "core/sensors/lidar_scan.h"

namespace vantage::mapping {

struct RegisteredScan {
  TimeNs t_begin_ns = 0;             // firing time of the first registered column
  TimeNs t_end_ns = 0;               // firing time of the last registered column
  std::vector<Vec3f> W_points;       // every return, world frame (m)
  std::vector<Vec3f> W_origins;      // sensor origin at the return's own time (m)
  std::vector<float> range_m;        // range of the return (sensor frame)
  std::vector<std::uint32_t> pixel;  // index of the return in the LidarScan (row * cols + col)
  int rows = 0, columns = 0;         // the LidarScan's image size (beams, columns per frame)
  int columns_without_pose = 0;      // valid columns dropped: no pose at their time

  std::size_t size() const { return W_points.size(); }
  bool empty() const { return W_points.empty(); }
  // Distance in time from t to the sweep's span [t_begin_ns, t_end_ns] (0 inside it).
  DurationNs timeOffset(TimeNs t) const {
    if (t < t_begin_ns) return t_begin_ns - t;
    if (t > t_end_ns) return t - t_end_ns;
    return 0;
  }
};

// Registers every return of `scan` (range in [min_range_m, ∞), valid column, pose known at the
// column time) with T_W_S(t_col) = T_W_B(t_col) · T_B_S. Returns beyond any range are kept:
// each consumer applies its own effective range.
RegisteredScan registerScan(const LidarScan& scan, const PoseHistory& poses, const Pose3& T_B_S,
                            double min_range_m = 0.3,
                            DurationNs max_extrapolation_ns = 50 * kNsPerMs);

// The last few registered sweeps, so that a camera frame (which arrives after the sweep it
// overlaps, and at 1–5 Hz against the LiDAR's 10 Hz) can be fused with the sweep nearest in time.
class ScanBuffer {
 public:
  explicit ScanBuffer(std::size_t capacity = 3) : capacity_(capacity < 1 ? 1 : capacity) {}
  void push(RegisteredScan scan);
  // The sweep whose span is nearest to t (the later one on a tie), if within tolerance_ns.
  const RegisteredScan* match(TimeNs t, DurationNs tolerance_ns) const;
  std::size_t size() const { return scans_.size(); }
  void clear() { scans_.clear(); }

 private:
  std::size_t capacity_;
  std::deque<RegisteredScan> scans_;
};

}  // namespace vantage::mapping
