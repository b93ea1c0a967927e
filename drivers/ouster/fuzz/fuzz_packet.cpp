// libFuzzer harness: arbitrary bytes through the lidar and IMU packet parsers and the scan
// assembler, for every profile. Half the inputs are forced to the exact packet size (and, where
// the profile has one, a valid CRC) so the fuzzer reaches the column and pixel decoding.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "drivers/ouster/packet.h"
#include "drivers/ouster/scan_assembler.h"

using namespace vantage::ouster;

namespace {

Metadata smallMeta(Profile p, bool window) {
  Metadata m = makeOs1_128(512, 10, p);
  m.pixels_per_column = 8;
  m.beam_altitude_angles.resize(8);
  m.beam_azimuth_angles.resize(8);
  m.pixel_shift_by_row.resize(8);
  if (window) {
    m.column_window[0] = 500;  // wrapping window
    m.column_window[1] = 20;
  }
  return m;
}

// Built once: the XYZ table is costly under the sanitizers; reset() gives each input a fresh
// assembler state so runs stay reproducible.
struct Fixture {
  std::vector<Metadata> metas;
  std::vector<PacketFormat> formats;
  std::vector<std::unique_ptr<ScanAssembler>> assemblers;
  Fixture() {
    for (Profile p : allProfiles()) {
      for (bool w : {false, true}) {
        metas.push_back(smallMeta(p, w));
        formats.emplace_back(metas.back());
        assemblers.push_back(std::make_unique<ScanAssembler>(metas.back()));
      }
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture fx;
  if (size < 2) return 0;
  const std::size_t which = data[0] % fx.formats.size();
  const bool exact = (data[1] & 1) != 0;
  const Metadata& m = fx.metas[which];
  const PacketFormat& f = fx.formats[which];
  const std::uint8_t* body = data + 2;
  const std::size_t n = size - 2;

  ImuSample imu;
  (void)parseImuPacket(std::span(body, n), imu);

  ScanAssembler& assembler = *fx.assemblers[which];
  assembler.reset();
  if (!exact) {
    (void)assembler.addPacket(std::span(body, n), 1);
  } else {
    // Cut the body into packets of the exact size, padding the last one with zeros.
    std::vector<std::uint8_t> packet(f.packetSize());
    for (std::size_t off = 0; off < n || off == 0; off += f.packetSize()) {
      const std::size_t take = std::min(f.packetSize(), n - std::min(n, off));
      std::fill(packet.begin(), packet.end(), 0);
      std::copy(body + off, body + off + take, packet.begin());
      if (f.hasCrc() && (data[1] & 2)) {
        const std::uint64_t crc = crc64(packet.data(), packet.size() - 8);
        std::memcpy(packet.data() + packet.size() - 8, &crc, 8);
      }
      LidarPacketView view;
      if (parseLidarPacket(f, packet, view) == PacketStatus::Ok) {
        LidarPacketColumns cols;
        decodeLidarPacket(view, cols);
        // Anything decoded must encode back to a packet that parses.
        for (auto& c : cols.columns) c.measurement_id %= f.columnsPerFrame();
        std::vector<std::uint8_t> again;
        encodeLidarPacket(f, cols, again);
        LidarPacketView v2;
        if (parseLidarPacket(f, again, v2) != PacketStatus::Ok) __builtin_trap();
      }
      (void)assembler.addPacket(packet, static_cast<vantage::TimeNs>(off));
      if (off + f.packetSize() >= n) break;
    }
  }
  assembler.flush();
  while (auto s = assembler.popScan()) {
    if (s->rows != m.pixels_per_column || s->columns != m.columns_per_frame) __builtin_trap();
  }
  return 0;
}
