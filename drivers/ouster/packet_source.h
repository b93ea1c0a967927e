// Where Ouster UDP payloads come from: a socket, a pcap recording, or the simulator. Each source
// hands out one datagram at a time with its receive time and destination port.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/time.h"

namespace vantage::ouster {

enum class PacketKind { Lidar, Imu, Unknown };

struct RawPacket {
  PacketKind kind = PacketKind::Unknown;  // by port where the source knows it, else by size
  std::vector<std::uint8_t> bytes;        // UDP payload
  TimeNs receive_time_ns = 0;             // when it arrived (pcap: capture time; UDP: kernel)
  std::uint16_t dst_port = 0;             // 0 = unknown
};

enum class ReadResult { Packet, Timeout, End };

class PacketSource {
 public:
  virtual ~PacketSource() = default;
  // Next datagram; Timeout when none arrived within timeout_ms (live sources), End when the
  // source is exhausted (recordings) or closed.
  virtual ReadResult read(RawPacket& out, int timeout_ms) = 0;
  virtual std::string describe() const = 0;
};

// Port first, size second: the ports of the metadata decide; an unknown port (e.g. a recording
// made with other ports) falls back to the 48-byte legacy IMU size.
PacketKind classifyPacket(std::uint16_t dst_port, std::size_t size, int lidar_port, int imu_port,
                          std::size_t lidar_size);

}  // namespace vantage::ouster
