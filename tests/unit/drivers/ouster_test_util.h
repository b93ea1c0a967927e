// Shared test helpers: the packets of one synthetic frame, built with the real encoder.
#pragma once

#include <functional>
#include <vector>

#include "drivers/ouster/packet.h"

namespace vantage::ouster::testing {

// range_mm(row, measurement_id) for every pixel; columns timed 1 s + mid · frame period / W.
inline std::vector<std::vector<std::uint8_t>> framePackets(
    const Metadata& m, std::uint32_t frame_id,
    const std::function<std::uint32_t(int, int)>& range_mm, std::uint64_t t0_ns = 1'000'000'000) {
  const PacketFormat f(m);
  const int per = f.columnsPerPacket();
  const double dt = 1e9 / m.frame_rate_hz / m.columns_per_frame;
  std::vector<std::vector<std::uint8_t>> out;
  LidarPacketColumns in;
  in.resize(f);
  in.frame_id = frame_id;
  for (int first = 0; first < m.columns_per_frame; first += per) {
    for (int c = 0; c < per; ++c) {
      const int mid = first + c;
      ColumnData& col = in.columns[c];
      col.measurement_id = static_cast<std::uint16_t>(mid);
      col.timestamp_ns = t0_ns + static_cast<std::uint64_t>(mid * dt);
      col.valid = m.columnInWindow(mid);
      for (int r = 0; r < f.pixelsPerColumn(); ++r) {
        col.pixels[r] = PixelData{};
        col.pixels[r].range_mm = col.valid ? range_mm(r, mid) : 0;
        col.pixels[r].reflectivity = static_cast<std::uint8_t>(r);
        col.pixels[r].signal = static_cast<std::uint16_t>(mid);
      }
    }
    out.emplace_back();
    encodeLidarPacket(f, in, out.back());
  }
  return out;
}

}  // namespace vantage::ouster::testing
