// Ouster packets from UDP sockets (lidar and IMU ports): a large SO_RCVBUF so a 640 packet/s
// stream survives scheduling hiccups, recvmmsg batches, and kernel receive timestamps.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "drivers/ouster/packet_source.h"

namespace vantage::ouster {

struct UdpSourceConfig {
  std::string bind_address = "0.0.0.0";
  int lidar_port = 7502;  // 0 = any free port (tests)
  int imu_port = 7503;    // 0 = any free port, -1 = do not listen
  int receive_buffer_bytes = 8 << 20;
  int batch = 32;  // datagrams per recvmmsg
};

struct UdpCounters {
  std::uint64_t datagrams = 0;
  std::uint64_t batches = 0;    // recvmmsg calls that returned data
  std::uint64_t truncated = 0;  // larger than 64 KiB (cannot be an Ouster packet)
  std::uint64_t errors = 0;     // recvmmsg failures other than EAGAIN
};

class UdpSource final : public PacketSource {
 public:
  // Throws std::runtime_error naming the address and port when a socket cannot be bound.
  UdpSource(const UdpSourceConfig& cfg, std::size_t lidar_size);
  ~UdpSource() override;
  UdpSource(const UdpSource&) = delete;
  UdpSource& operator=(const UdpSource&) = delete;

  // receive_time_ns is on CLOCK_MONOTONIC (the realtime scheduler's clock): the kernel's
  // SO_TIMESTAMPNS stamp moved over from CLOCK_REALTIME.
  ReadResult read(RawPacket& out, int timeout_ms) override;
  std::string describe() const override;

  int lidarPort() const { return lidar_port_; }               // as bound (resolves port 0)
  int imuPort() const { return imu_port_; }                   // -1 when not listening
  int receiveBufferBytes() const { return rcvbuf_granted_; }  // what the kernel granted
  const UdpCounters& counters() const { return counters_; }

 private:
  int openSocket(int port, int& bound_port);
  void receiveBatch(int fd, PacketKind kind, std::uint16_t port);

  UdpSourceConfig cfg_;
  std::size_t lidar_size_;
  int lidar_fd_ = -1, imu_fd_ = -1;
  int lidar_port_ = 0, imu_port_ = -1;
  int rcvbuf_granted_ = 0;
  std::vector<std::vector<std::uint8_t>> buffers_;
  std::deque<RawPacket> queue_;
  UdpCounters counters_;
};

// Sends datagrams to HOST:PORT (replay, the simulator's hil mode, tests).
class UdpSender {
 public:
  // Throws std::runtime_error when the host does not resolve to IPv4.
  UdpSender(const std::string& host, int port);
  ~UdpSender();
  UdpSender(const UdpSender&) = delete;
  UdpSender& operator=(const UdpSender&) = delete;
  // Returns false when the kernel refused the datagram (counted by the caller).
  bool send(const std::uint8_t* data, std::size_t size, int port = 0);

 private:
  int fd_ = -1;
  std::uint32_t addr_be_ = 0;
  int port_;
};

}  // namespace vantage::ouster
