#include "core/geometry/pose_history.h"

#include <algorithm>

namespace vantage {

Pose3 interpolate(const Pose3& a, const Pose3& b, double s) {
  Pose3 out = Pose3::Identity();
  out.translation() = a.translation() + s * (b.translation() - a.translation());
  const Quat qa(a.linear());
  const Quat qb(b.linear());
  out.linear() = qa.slerp(s, qb).normalized().toRotationMatrix();
  return out;
}

bool PoseHistory::push(TimeNs stamp, const Pose3& T_W_B) {
  if (!poses_.empty() && stamp <= poses_.back().stamp) return false;
  poses_.push_back({stamp, T_W_B});
  while (poses_.size() > 2 && poses_.front().stamp < stamp - horizon_ns_) poses_.pop_front();
  return true;
}

std::optional<Pose3> PoseHistory::at(TimeNs t, DurationNs max_extrapolation_ns) const {
  if (poses_.empty()) return std::nullopt;
  if (poses_.size() == 1) {
    if (std::abs(t - poses_.front().stamp) > max_extrapolation_ns) return std::nullopt;
    return poses_.front().T_W_B;
  }
  if (t < poses_.front().stamp - max_extrapolation_ns) return std::nullopt;
  if (t > poses_.back().stamp + max_extrapolation_ns) return std::nullopt;
  auto it = std::lower_bound(poses_.begin(), poses_.end(), t,
                             [](const StampedPose& p, TimeNs v) { return p.stamp < v; });
  if (it == poses_.begin()) it = poses_.begin() + 1;
  if (it == poses_.end()) it = poses_.end() - 1;
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  const double s = static_cast<double>(t - a.stamp) / static_cast<double>(b.stamp - a.stamp);
  return interpolate(a.T_W_B, b.T_W_B, s);
}

}  // namespace vantage
