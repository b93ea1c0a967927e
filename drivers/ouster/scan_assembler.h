// Lidar packets → LidarScan, by frame id, with a valid-column mask and error counters. A frame
// that lost packets is delivered marked incomplete; it is never glued to the next frame.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/common/time.h"
#include "core/sensors/lidar_scan.h"
#include "drivers/ouster/metadata.h"
#include "drivers/ouster/packet.h"
#include "drivers/ouster/xyz_lut.h"

namespace vantage::ouster {

// Every way a packet or column can go wrong, counted (PX4 style: counters, never exceptions).
struct OusterCounters {
  std::uint64_t lidar_packets = 0;  // packets offered to the assembler
  std::uint64_t ok = 0;             // parsed and used
  std::uint64_t bad_size = 0;
  std::uint64_t wrong_profile = 0;
  std::uint64_t bad_packet_type = 0;
  std::uint64_t bad_crc = 0;
  std::uint64_t wrong_init_id = 0;
  std::uint64_t wrong_serial = 0;
  std::uint64_t column_out_of_range = 0;
  std::uint64_t out_of_order = 0;     // packet of an older frame, duplicate column, or a
                                      // measurement id lower than the previous one
  std::uint64_t dropped_columns = 0;  // window columns that never arrived in delivered frames
  std::uint64_t invalid_columns = 0;  // columns received with the valid bit clear
  std::uint64_t frames = 0;           // delivered frames
  std::uint64_t complete_frames = 0;
  std::uint64_t incomplete_frames = 0;
  std::uint64_t imu_packets = 0;
  std::uint64_t imu_ok = 0;
  std::uint64_t imu_bad_size = 0;
  std::uint64_t imu_not_finite = 0;

  void count(PacketStatus s);
  void count(ImuStatus s);
  std::uint64_t rejectedPackets() const;
  // {"bad_size": n, …}: every error counter by its snake_case name.
  std::vector<std::pair<std::string, std::uint64_t>> errors() const;
};

struct ScanAssemblerConfig {
  bool compute_points = true;  // fill LidarScan::S_points through the XYZ table
  bool keep_signal = true;     // fill signal / reflectivity where the profile has them
  // "sensor": column times are the sensor's timestamps. "receive": shifted onto the receive clock
  // by the smallest (receive − column time) seen in the frame, i.e. the least-delayed packet.
  bool stamp_with_receive_time = false;
};

class ScanAssembler {
 public:
  explicit ScanAssembler(const Metadata& m, ScanAssemblerConfig cfg = {});

  // Parses and assembles one lidar packet. Returns its parse status (counted either way).
  PacketStatus addPacket(std::span<const std::uint8_t> bytes, TimeNs receive_time_ns = 0);
  // Assembles an already parsed packet (the view must come from this assembler's format()).
  void addPacket(const LidarPacketView& view, TimeNs receive_time_ns = 0);
  // Delivers the frame in progress (end of stream). It is complete only if nothing is missing.
  void flush();
  // Forgets the frame in progress, the frame history, queued scans and counters (a new stream,
  // e.g. after the sensor re-initialised).
  void reset();

  // Delivered scans, oldest first.
  bool hasScan() const { return !ready_.empty(); }
  std::optional<LidarScan> popScan();
  // Hands a consumed scan's buffers back, so the next frame reuses them instead of allocating
  // and page-faulting 2.5 MB (an OS-1-128 frame) ten times a second.
  void recycle(LidarScan&& scan);

  const OusterCounters& counters() const { return counters_; }
  OusterCounters& counters() { return counters_; }
  const PacketFormat& format() const { return format_; }
  const XyzLut& lut() const { return lut_; }
  const Metadata& metadata() const { return meta_; }

 private:
  void startFrame(std::uint32_t frame_id);
  void deliver();
  bool newer(std::uint32_t a, std::uint32_t b) const;  // frame id a is after b

  Metadata meta_;
  ScanAssemblerConfig cfg_;
  PacketFormat format_;
  XyzLut lut_;
  int window_columns_;

  bool in_frame_ = false;
  LidarScan scan_;
  std::vector<std::uint8_t> received_;  // [columns] column arrived in this frame
  int received_in_window_ = 0;
  int last_mid_ = -1;
  TimeNs min_offset_ns_ = 0;
  bool have_offset_ = false;
  std::optional<std::uint32_t> last_delivered_;
  std::deque<LidarScan> ready_;
  std::vector<LidarScan> spare_;
  OusterCounters counters_;
};

}  // namespace vantage::ouster
