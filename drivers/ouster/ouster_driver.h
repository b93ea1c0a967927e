// The Ouster driver the ouster_rx task runs: a packet source (UDP, pcap or simulator) feeding the
// scan assembler and the IMU decoder. The parsing is pure; this class only moves datagrams.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "drivers/ouster/packet_source.h"
#include "drivers/ouster/scan_assembler.h"

namespace vantage::ouster {

class OusterDriver {
 public:
  OusterDriver(const Metadata& m, std::unique_ptr<PacketSource> source,
               ScanAssemblerConfig cfg = {});

  // Handles up to max_packets datagrams, waiting at most timeout_ms for the first one. Returns
  // End once the source is exhausted (the frame in progress is then flushed), else Packet when
  // something was handled, Timeout when nothing arrived.
  ReadResult poll(int max_packets, int timeout_ms);
  // Hands one datagram to the right decoder (used by poll, and by sources that push packets).
  void handle(const RawPacket& p);
  void flush() { assembler_.flush(); }

  std::optional<LidarScan> popScan() { return assembler_.popScan(); }
  // Return a consumed scan's buffers (see ScanAssembler::recycle).
  void recycle(LidarScan&& s) { assembler_.recycle(std::move(s)); }
  std::optional<ImuSample> popImu();

  const OusterCounters& counters() const { return assembler_.counters(); }
  std::uint64_t unknownPackets() const { return unknown_packets_; }
  const ScanAssembler& assembler() const { return assembler_; }
  PacketSource& source() { return *source_; }

 private:
  std::unique_ptr<PacketSource> source_;
  ScanAssembler assembler_;
  std::deque<ImuSample> imu_;
  std::uint64_t unknown_packets_ = 0;
  bool ended_ = false;
};

struct ReplayOptions {
  double rate = 1.0;  // × recorded speed; 0 = as fast as possible
  int lidar_port = 7502;
  int imu_port = 7503;  // IMU datagrams go here
};

struct ReplayStats {
  std::uint64_t lidar_sent = 0;
  std::uint64_t imu_sent = 0;
  std::uint64_t skipped = 0;  // neither lidar nor IMU
  std::uint64_t send_failed = 0;
  double duration_s = 0.0;  // recorded span replayed
};

// Sends every lidar and IMU datagram of a pcap to host with the recorded spacing scaled by
// 1/rate. `stop` is polled between packets. Throws std::runtime_error on an unreadable pcap.
ReplayStats replayPcap(const std::string& pcap_path, const Metadata& m, const std::string& host,
                       const ReplayOptions& opt, const std::function<bool()>& stop = {});

}  // namespace vantage::ouster
