// pcap reading and writing for Ouster recordings. Parsing is defensive: every length is checked
// against what was captured, and malformed frames are counted and skipped, never trusted.
#include "drivers/ouster/pcap_source.h"

#include <pcap/pcap.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace vantage::ouster {

namespace {

constexpr std::size_t kMaxPendingReassemblies = 64;
constexpr std::uint64_t kReassemblyExpiryFrames = 2000;

std::uint16_t be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
std::uint32_t be32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | p[3];
}
void putBe16(std::uint8_t* p, std::uint16_t v) {
  p[0] = v >> 8;
  p[1] = v & 0xFF;
}

}  // namespace

PacketKind classifyPacket(std::uint16_t dst_port, std::size_t size, int lidar_port, int imu_port,
                          std::size_t lidar_size) {
  if (dst_port != 0 && dst_port == lidar_port) return PacketKind::Lidar;
  if (dst_port != 0 && dst_port == imu_port) return PacketKind::Imu;
  if (size == 48) return PacketKind::Imu;
  if (size == lidar_size) return PacketKind::Lidar;
  return dst_port == 0 ? PacketKind::Lidar : PacketKind::Unknown;
}

PcapSource::PcapSource(const std::string& path, int lidar_port, int imu_port,
                       std::size_t lidar_size)
    : path_(path), lidar_port_(lidar_port), imu_port_(imu_port), lidar_size_(lidar_size) {
  char err[PCAP_ERRBUF_SIZE] = {0};
  pcap_ = pcap_open_offline_with_tstamp_precision(path.c_str(), PCAP_TSTAMP_PRECISION_NANO, err);
  if (!pcap_) throw std::runtime_error("pcap " + path + ": " + err);
  link_type_ = pcap_datalink(pcap_);
}

PcapSource::~PcapSource() {
  if (pcap_) pcap_close(pcap_);
}

ReadResult PcapSource::read(RawPacket& out, int /*timeout_ms*/) {
  while (pcap_) {
    pcap_pkthdr* hdr = nullptr;
    const u_char* data = nullptr;
    const int rc = pcap_next_ex(pcap_, &hdr, &data);
    if (rc != 1) {
      // -2: end of file; -1: read error (a truncated last record) — either way the end.
      return ReadResult::End;
    }
    ++counters_.frames;
    const TimeNs t = static_cast<TimeNs>(hdr->ts.tv_sec) * kNsPerSec + hdr->ts.tv_usec;
    const std::uint8_t* p = data;
    std::size_t len = hdr->caplen;
    std::uint16_t ethertype = 0;
    switch (link_type_) {
      case DLT_EN10MB: {
        if (len < 14) {
          ++counters_.truncated;
          continue;
        }
        ethertype = be16(p + 12);
        p += 14;
        len -= 14;
        while ((ethertype == 0x8100 || ethertype == 0x88A8) && len >= 4) {
          ethertype = be16(p + 2);
          p += 4;
          len -= 4;
        }
        break;
      }
      case DLT_LINUX_SLL:
        if (len < 16) {
          ++counters_.truncated;
          continue;
        }
        ethertype = be16(p + 14);
        p += 16;
        len -= 16;
        break;
      case DLT_LINUX_SLL2:
        if (len < 20) {
          ++counters_.truncated;
          continue;
        }
        ethertype = be16(p);
        p += 20;
        len -= 20;
        break;
      case DLT_NULL:
      case DLT_LOOP: {
        if (len < 4) {
          ++counters_.truncated;
          continue;
        }
        std::uint32_t family;
        std::memcpy(&family, p, 4);
        const bool inet = family == 2 || be32(p) == 2;  // AF_INET in either byte order
        ethertype = inet ? 0x0800 : 0;
        p += 4;
        len -= 4;
        break;
      }
      case DLT_RAW:
      case DLT_IPV4:
        ethertype = (len > 0 && (p[0] >> 4) == 4) ? 0x0800 : 0;
        break;
      default:
        ethertype = 0;
    }
    if (ethertype != 0x0800) {
      ++counters_.not_ipv4;
      continue;
    }
    if (handleIp(p, len, t, out)) return ReadResult::Packet;
  }
  return ReadResult::End;
}

bool PcapSource::handleIp(const std::uint8_t* ip, std::size_t len, TimeNs t, RawPacket& out) {
  if (len < 20 || (ip[0] >> 4) != 4) {
    ++counters_.not_ipv4;
    return false;
  }
  const std::size_t ihl = static_cast<std::size_t>(ip[0] & 0x0F) * 4;
  const std::size_t total = be16(ip + 2);
  if (ihl < 20 || total < ihl || total > len) {
    ++counters_.truncated;
    return false;
  }
  if (ip[9] != 17) {
    ++counters_.not_udp;
    return false;
  }
  const std::uint16_t frag = be16(ip + 6);
  const bool more = (frag & 0x2000) != 0;
  const std::size_t offset = static_cast<std::size_t>(frag & 0x1FFF) * 8;
  const std::uint8_t* payload = ip + ihl;
  const std::size_t payload_len = total - ihl;
  if (!more && offset == 0) return emitUdp(payload, payload_len, t, out);

  ++counters_.fragments;
  // Expire abandoned sets so a lossy capture cannot grow memory without bound.
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (counters_.frames - it->second.first_seen > kReassemblyExpiryFrames) {
      ++counters_.reassembly_dropped;
      it = pending_.erase(it);
    } else {
      ++it;
    }
  }
  const FragKey key{be32(ip + 12), be32(ip + 16), be16(ip + 4), ip[9]};
  auto it = pending_.find(key);
  if (it == pending_.end()) {
    if (pending_.size() >= kMaxPendingReassemblies) {
      auto oldest = std::min_element(pending_.begin(), pending_.end(), [](auto& a, auto& b) {
        return a.second.first_seen < b.second.first_seen;
      });
      pending_.erase(oldest);
      ++counters_.reassembly_dropped;
    }
    it = pending_.emplace(key, Reassembly{}).first;
    it->second.first_seen = counters_.frames;
  }
  Reassembly& r = it->second;
  const std::size_t end = offset + payload_len;
  if (end > 65535) {
    ++counters_.reassembly_dropped;
    pending_.erase(it);
    return false;
  }
  for (const auto& [b, e] : r.pieces) {
    if (offset < e && b < end) {  // overlapping fragments: ambiguous, drop the set
      ++counters_.reassembly_dropped;
      pending_.erase(it);
      return false;
    }
  }
  if (r.data.size() < end) r.data.resize(end);
  std::memcpy(r.data.data() + offset, payload, payload_len);
  r.pieces.emplace_back(offset, end);
  if (!more) r.total = end;
  if (r.total == 0) return false;
  std::size_t covered = 0;
  for (const auto& [b, e] : r.pieces) covered += e - b;
  if (covered != r.total || r.data.size() != r.total) return false;
  const std::vector<std::uint8_t> whole = std::move(r.data);
  pending_.erase(it);
  return emitUdp(whole.data(), whole.size(), t, out);
}

bool PcapSource::emitUdp(const std::uint8_t* udp, std::size_t len, TimeNs t, RawPacket& out) {
  if (len < 8) {
    ++counters_.truncated;
    return false;
  }
  const std::size_t udp_len = be16(udp + 4);
  if (udp_len < 8 || udp_len > len) {
    ++counters_.truncated;
    return false;
  }
  out.dst_port = be16(udp + 2);
  out.bytes.assign(udp + 8, udp + udp_len);
  out.receive_time_ns = t;
  out.kind = classifyPacket(out.dst_port, out.bytes.size(), lidar_port_, imu_port_, lidar_size_);
  ++counters_.udp;
  return true;
}

// ---------------------------------------------------------------- writer

PcapWriter::PcapWriter(const std::string& path, int mtu) : path_(path), mtu_(mtu) {
  pcap_ = pcap_open_dead_with_tstamp_precision(DLT_EN10MB, 262144, PCAP_TSTAMP_PRECISION_NANO);
  if (!pcap_) throw std::runtime_error("pcap writer: cannot create handle");
  dumper_ = pcap_dump_open(pcap_, path.c_str());
  if (!dumper_) {
    const std::string err = pcap_geterr(pcap_);
    pcap_close(pcap_);
    pcap_ = nullptr;
    throw std::runtime_error("pcap " + path + ": " + err);
  }
}

PcapWriter::~PcapWriter() { close(); }

void PcapWriter::close() {
  if (dumper_) pcap_dump_close(dumper_);
  dumper_ = nullptr;
  if (pcap_) pcap_close(pcap_);
  pcap_ = nullptr;
}

void PcapWriter::writeFrame(const std::vector<std::uint8_t>& frame, TimeNs t) {
  pcap_pkthdr hdr{};
  hdr.ts.tv_sec = static_cast<time_t>(t / kNsPerSec);
  hdr.ts.tv_usec = static_cast<suseconds_t>(t % kNsPerSec);  // ns: nanosecond-precision file
  hdr.caplen = hdr.len = static_cast<bpf_u_int32>(frame.size());
  pcap_dump(reinterpret_cast<u_char*>(dumper_), &hdr, frame.data());
}

void PcapWriter::write(const std::vector<std::uint8_t>& payload, std::uint16_t dst_port, TimeNs t,
                       std::uint16_t src_port) {
  if (!dumper_) throw std::runtime_error("pcap " + path_ + ": writer is closed");
  if (payload.size() > 65507) throw std::invalid_argument("pcap writer: datagram too large");
  std::vector<std::uint8_t> udp(8 + payload.size());
  putBe16(udp.data(), src_port);
  putBe16(udp.data() + 2, dst_port);
  putBe16(udp.data() + 4, static_cast<std::uint16_t>(udp.size()));
  std::memcpy(udp.data() + 8, payload.data(), payload.size());

  const std::size_t max_chunk = static_cast<std::size_t>(std::max(68, mtu_) - 20) / 8 * 8;
  const std::uint16_t id = ip_id_++;
  for (std::size_t off = 0; off < udp.size(); off += max_chunk) {
    const std::size_t n = std::min(max_chunk, udp.size() - off);
    const bool more = off + n < udp.size();
    std::vector<std::uint8_t> f(14 + 20 + n, 0);
    const std::uint8_t dst_mac[6] = {0x02, 0, 0, 0, 0, 0x01},
                       src_mac[6] = {0xBC, 0x0F, 0xA7, 0, 0, 0x02};
    std::memcpy(f.data(), dst_mac, 6);
    std::memcpy(f.data() + 6, src_mac, 6);
    putBe16(f.data() + 12, 0x0800);
    std::uint8_t* ip = f.data() + 14;
    ip[0] = 0x45;
    putBe16(ip + 2, static_cast<std::uint16_t>(20 + n));
    putBe16(ip + 4, id);
    putBe16(ip + 6, static_cast<std::uint16_t>((more ? 0x2000 : 0) | (off / 8)));
    ip[8] = 64;
    ip[9] = 17;
    const std::uint8_t src_ip[4] = {169, 254, 0, 2}, dst_ip[4] = {169, 254, 0, 1};
    std::memcpy(ip + 12, src_ip, 4);
    std::memcpy(ip + 16, dst_ip, 4);
    std::uint32_t sum = 0;
    for (int i = 0; i < 20; i += 2) sum += be16(ip + i);
    while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
    putBe16(ip + 10, static_cast<std::uint16_t>(~sum));
    std::memcpy(ip + 20, udp.data() + off, n);
    writeFrame(f, t);
  }
}

}  // namespace vantage::ouster
