#include "core/mapping/registered_scan.h"

#include <cmath>

namespace vantage::mapping {

RegisteredScan registerScan(const LidarScan& scan, const PoseHistory& poses, const Pose3& T_B_S,
                            double min_range_m, DurationNs max_extrapolation_ns) {
  RegisteredScan out;
  const std::size_t n = static_cast<std::size_t>(scan.rows) * scan.columns;
  if (scan.rows <= 0 || scan.columns <= 0 || scan.S_points.size() < n ||
      scan.column_time_ns.size() < static_cast<std::size_t>(scan.columns) ||
      scan.column_valid.size() < static_cast<std::size_t>(scan.columns)) {
    return out;  // malformed scan: nothing can be placed
  }
  out.rows = scan.rows;
  out.columns = scan.columns;
  const bool have_range = scan.range_m.size() >= n;
  out.W_points.reserve(n);
  out.W_origins.reserve(n);
  out.range_m.reserve(n);
  out.pixel.reserve(n);

  // One pose per column: a column's pixels share a firing time. Pixels are row-major, so the
  // per-column transforms are computed first and the pixels are then walked in memory order.
  std::vector<Eigen::Matrix<float, 3, 4>> T_W_S_col(scan.columns);
  std::vector<std::uint8_t> usable(scan.columns, 0);
  bool first = true;
  for (int c = 0; c < scan.columns; ++c) {
    if (!scan.column_valid[c]) continue;
    const TimeNs t = scan.column_time_ns[c];
    const auto T_W_B = poses.at(t, max_extrapolation_ns);
    if (!T_W_B) {
      ++out.columns_without_pose;
      continue;
    }
    const Pose3 T_W_S = *T_W_B * T_B_S;
    T_W_S_col[c] = T_W_S.matrix().topRows<3>().cast<float>();
    usable[c] = 1;
    if (first || t < out.t_begin_ns) out.t_begin_ns = t;
    if (first || t > out.t_end_ns) out.t_end_ns = t;
    first = false;
  }
  const float min_r = static_cast<float>(min_range_m);
  for (int r = 0; r < scan.rows; ++r) {
    for (int c = 0; c < scan.columns; ++c) {
      if (!usable[c]) continue;
      const std::size_t i = scan.index(r, c);
      const Vec3f& S_p = scan.S_points[i];
      const float range = have_range ? scan.range_m[i] : S_p.norm();
      if (!(range >= min_r) || !std::isfinite(range) || !S_p.allFinite()) continue;
      if (S_p.isZero()) continue;  // no return
      const auto& T = T_W_S_col[c];
      out.W_points.push_back(T.leftCols<3>() * S_p + T.col(3));
      out.W_origins.push_back(T.col(3));
      out.range_m.push_back(range);
      out.pixel.push_back(static_cast<std::uint32_t>(i));
    }
  }
  return out;
}

void ScanBuffer::push(RegisteredScan scan) {
  scans_.push_back(std::move(scan));
  while (scans_.size() > capacity_) scans_.pop_front();
}

const RegisteredScan* ScanBuffer::match(TimeNs t, DurationNs tolerance_ns) const {
  const RegisteredScan* best = nullptr;
  DurationNs best_offset = 0;
  for (const RegisteredScan& s : scans_) {
    if (s.empty()) continue;
    const DurationNs d = s.timeOffset(t);
    if (d <= tolerance_ns && (!best || d <= best_offset)) {
      best = &s;
      best_offset = d;
    }
  }
  return best;
}

}  // namespace vantage::mapping
