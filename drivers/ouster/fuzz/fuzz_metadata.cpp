// libFuzzer harness: arbitrary text through parseMetadata. A document either throws
// MetadataError or parses into metadata that validates, round-trips through toJson, and builds
// a packet format and (when small enough to be quick) an XYZ table.
#include <cstddef>
#include <cstdint>
#include <string>

#include "drivers/ouster/metadata.h"
#include "drivers/ouster/packet.h"
#include "drivers/ouster/xyz_lut.h"

using namespace vantage::ouster;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Metadata m;
  try {
    m = parseMetadata(text);
  } catch (const MetadataError&) {
    return 0;
  }
  if (!validate(m).empty()) __builtin_trap();
  const Metadata r = parseMetadata(toJson(m));  // must not throw
  if (r.columns_per_frame != m.columns_per_frame || r.pixels_per_column != m.pixels_per_column ||
      r.beam_altitude_angles != m.beam_altitude_angles ||
      r.udp_profile_lidar != m.udp_profile_lidar || r.pixel_shift_by_row != m.pixel_shift_by_row ||
      r.init_id != m.init_id)
    __builtin_trap();
  const PacketFormat f(m);
  if (f.packetSize() > 65535) __builtin_trap();
  if (static_cast<long>(m.pixels_per_column) * m.columns_per_frame <= 2048) {
    const XyzLut lut(m);
    (void)lut.pointAt(m.pixels_per_column - 1, m.columns_per_frame - 1, 1.0f);
  }
  return 0;
}
