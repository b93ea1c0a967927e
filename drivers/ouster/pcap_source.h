// Ouster packets from a pcap recording (libpcap): Ethernet / Linux cooked / raw IP links, VLAN
// tags, IPv4 with fragment reassembly, UDP. And the writer the tests and simulator record with.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "drivers/ouster/packet_source.h"

typedef struct pcap pcap_t;
typedef struct pcap_dumper pcap_dumper_t;

namespace vantage::ouster {

struct PcapCounters {
  std::uint64_t frames = 0;    // link-layer records read
  std::uint64_t udp = 0;       // UDP datagrams handed out
  std::uint64_t not_ipv4 = 0;  // other link or network protocols, skipped
  std::uint64_t not_udp = 0;
  std::uint64_t truncated = 0;           // capture shorter than the headers say
  std::uint64_t fragments = 0;           // IPv4 fragments seen
  std::uint64_t reassembly_dropped = 0;  // fragment sets abandoned (incomplete or overlapping)
};

class PcapSource final : public PacketSource {
 public:
  // Throws std::runtime_error naming the file when it cannot be opened.
  PcapSource(const std::string& path, int lidar_port, int imu_port, std::size_t lidar_size);
  ~PcapSource() override;
  PcapSource(const PcapSource&) = delete;
  PcapSource& operator=(const PcapSource&) = delete;

  ReadResult read(RawPacket& out, int timeout_ms = 0) override;
  std::string describe() const override { return "pcap:" + path_; }
  const PcapCounters& counters() const { return counters_; }

 private:
  struct Reassembly {
    std::vector<std::uint8_t> data;
    std::vector<std::pair<std::size_t, std::size_t>> pieces;  // [begin, end) of IP payload
    std::size_t total = 0;                                    // known once the last arrives
    std::uint64_t first_seen = 0;                             // frame counter, for expiry
  };
  using FragKey = std::tuple<std::uint32_t, std::uint32_t, std::uint16_t, std::uint8_t>;

  bool handleIp(const std::uint8_t* ip, std::size_t len, TimeNs t, RawPacket& out);
  bool emitUdp(const std::uint8_t* udp, std::size_t len, TimeNs t, RawPacket& out);

  std::string path_;
  int lidar_port_, imu_port_;
  std::size_t lidar_size_;
  pcap_t* pcap_ = nullptr;
  int link_type_ = 0;
  std::map<FragKey, Reassembly> pending_;
  PcapCounters counters_;
};

// Writes UDP datagrams into a pcap (Ethernet/IPv4/UDP, nanosecond timestamps). Datagrams larger
// than `mtu` are split into IPv4 fragments as a real network would carry them.
class PcapWriter {
 public:
  explicit PcapWriter(const std::string& path, int mtu = 65535);
  ~PcapWriter();
  PcapWriter(const PcapWriter&) = delete;
  PcapWriter& operator=(const PcapWriter&) = delete;

  void write(const std::vector<std::uint8_t>& payload, std::uint16_t dst_port, TimeNs t,
             std::uint16_t src_port = 7502);
  void close();

 private:
  void writeFrame(const std::vector<std::uint8_t>& frame, TimeNs t);
  std::string path_;
  int mtu_;
  pcap_t* pcap_ = nullptr;
  pcap_dumper_t* dumper_ = nullptr;
  std::uint16_t ip_id_ = 1;
};

}  // namespace vantage::ouster
