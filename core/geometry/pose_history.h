// A short history of stamped poses with interpolation, so that each LiDAR column (and each
// camera frame) is placed with the pose at its own time — the motion-distortion correction.
#pragma once

#include <deque>
#include <optional>

#include "core/common/time.h"
#include "core/geometry/types.h"

namespace vantage {

struct StampedPose {
  TimeNs stamp = 0;
  Pose3 T_W_B = Pose3::Identity();
};

class PoseHistory {
 public:
  explicit PoseHistory(DurationNs horizon_ns = 5 * kNsPerSec) : horizon_ns_(horizon_ns) {}

  // Appends a pose; out-of-order stamps (older than the newest) are rejected (returns false).
  bool push(TimeNs stamp, const Pose3& T_W_B);

  // Pose at time t, linearly interpolated (slerp for rotation). Times before the oldest or
  // after the newest entry are extrapolated by at most max_extrapolation_ns; beyond, nullopt.
  std::optional<Pose3> at(TimeNs t, DurationNs max_extrapolation_ns = 50 * kNsPerMs) const;

  bool empty() const { return poses_.empty(); }
  std::size_t size() const { return poses_.size(); }
  const StampedPose& newest() const { return poses_.back(); }
  const StampedPose& oldest() const { return poses_.front(); }
  void clear() { poses_.clear(); }

 private:
  DurationNs horizon_ns_;
  std::deque<StampedPose> poses_;
};

// Interpolates between two poses, s in [0, 1] (s outside extrapolates linearly).
Pose3 interpolate(const Pose3& a, const Pose3& b, double s);

}  // namespace vantage
