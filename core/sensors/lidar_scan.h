// One LiDAR frame as the rest of vantage sees it, whatever produced it (the Ouster decoder on
// real or simulated packets, or a pcap). Pixels are stored in measurement-id order: pixel
// (row, col) was measured at column_time_ns[col]; an image view is obtained by destaggering.
#pragma once

#include <cstdint>
#include <vector>

#include "core/common/time.h"
#include "core/geometry/types.h"

namespace vantage {

struct LidarScan {
  std::uint32_t frame_id = 0;  // the sensor's frame counter (wraps)
  int rows = 0;                // pixels_per_column (beams)
  int columns = 0;             // columns_per_frame
  bool complete = false;       // every column arrived and was valid

  std::vector<std::uint8_t> column_valid;  // [columns] 1 = column received and valid
  std::vector<TimeNs> column_time_ns;      // [columns] firing time of each column
  // [rows * columns], row-major: index = row * columns + col.
  std::vector<float> range_m;              // first-return range; 0 = no return
  std::vector<Vec3f> S_points;             // first-return point in the sensor frame (m); 0 = none
  std::vector<std::uint16_t> signal;       // photons (may be empty for profiles without it)
  std::vector<std::uint8_t> reflectivity;  // calibrated reflectivity (may be empty)

  TimeNs stamp() const { return column_time_ns.empty() ? 0 : column_time_ns.front(); }
  std::size_t index(int row, int col) const {
    return static_cast<std::size_t>(row) * columns + col;
  }
  void resize(int r, int c) {
    rows = r;
    columns = c;
    column_valid.assign(c, 0);
    column_time_ns.assign(c, 0);
    range_m.assign(static_cast<std::size_t>(r) * c, 0.0f);
    S_points.assign(static_cast<std::size_t>(r) * c, Vec3f::Zero());
  }
  int validColumns() const {
    int n = 0;
    for (auto v : column_valid) n += v ? 1 : 0;
    return n;
  }
};

}  // namespace vantage
