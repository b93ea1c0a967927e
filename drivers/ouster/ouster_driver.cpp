// Driver plumbing: source → classify → assembler / IMU decoder; pcap replay onto UDP.
#include "drivers/ouster/ouster_driver.h"

#include <chrono>
#include <thread>

#include "drivers/ouster/pcap_source.h"
#include "drivers/ouster/udp_source.h"

namespace vantage::ouster {

OusterDriver::OusterDriver(const Metadata& m, std::unique_ptr<PacketSource> source,
                           ScanAssemblerConfig cfg)
    : source_(std::move(source)), assembler_(m, cfg) {}

void OusterDriver::handle(const RawPacket& p) {
  const Metadata& m = assembler_.metadata();
  PacketKind kind = p.kind;
  if (kind == PacketKind::Unknown && p.dst_port == 0)
    kind = classifyPacket(0, p.bytes.size(), m.udp_port_lidar, m.udp_port_imu,
                          assembler_.format().packetSize());
  switch (kind) {
    case PacketKind::Lidar:
      assembler_.addPacket(p.bytes, p.receive_time_ns);
      break;
    case PacketKind::Imu: {
      OusterCounters& c = assembler_.counters();
      ++c.imu_packets;
      ImuSample s;
      const ImuStatus st = parseImuPacket(p.bytes, s);
      c.count(st);
      if (st == ImuStatus::Ok) {
        s.receive_time_ns = p.receive_time_ns;
        imu_.push_back(s);
        if (imu_.size() > 1024) imu_.pop_front();  // nobody reading: keep the newest only
      }
      break;
    }
    case PacketKind::Unknown:
      ++unknown_packets_;
      break;
  }
}

ReadResult OusterDriver::poll(int max_packets, int timeout_ms) {
  if (ended_) return ReadResult::End;
  RawPacket p;
  int handled = 0;
  while (handled < max_packets) {
    const ReadResult r = source_->read(p, handled == 0 ? timeout_ms : 0);
    if (r == ReadResult::End) {
      ended_ = true;
      assembler_.flush();
      return handled > 0 ? ReadResult::Packet : ReadResult::End;
    }
    if (r == ReadResult::Timeout) break;
    handle(p);
    ++handled;
  }
  return handled > 0 ? ReadResult::Packet : ReadResult::Timeout;
}

std::optional<ImuSample> OusterDriver::popImu() {
  if (imu_.empty()) return std::nullopt;
  ImuSample s = imu_.front();
  imu_.pop_front();
  return s;
}

ReplayStats replayPcap(const std::string& pcap_path, const Metadata& m, const std::string& host,
                       const ReplayOptions& opt, const std::function<bool()>& stop) {
  const PacketFormat format(m);
  PcapSource pcap(pcap_path, m.udp_port_lidar, m.udp_port_imu, format.packetSize());
  UdpSender sender(host, opt.lidar_port);
  ReplayStats st;
  RawPacket p;
  bool first = true;
  TimeNs t0 = 0, t_last = 0;
  const auto start = std::chrono::steady_clock::now();
  while (pcap.read(p, 0) == ReadResult::Packet) {
    if (stop && stop()) break;
    if (p.kind == PacketKind::Unknown) {
      ++st.skipped;
      continue;
    }
    if (first) {
      t0 = p.receive_time_ns;
      first = false;
    }
    t_last = p.receive_time_ns;
    if (opt.rate > 0) {
      const double dt_s = toSec(p.receive_time_ns - t0) / opt.rate;
      if (dt_s > 0)
        std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                  std::chrono::duration<double>(dt_s)));
    }
    const bool lidar = p.kind == PacketKind::Lidar;
    const bool ok =
        sender.send(p.bytes.data(), p.bytes.size(), lidar ? opt.lidar_port : opt.imu_port);
    if (!ok)
      ++st.send_failed;
    else if (lidar)
      ++st.lidar_sent;
    else
      ++st.imu_sent;
  }
  st.duration_s = toSec(t_last - t0);
  return st;
}

}  // namespace vantage::ouster
