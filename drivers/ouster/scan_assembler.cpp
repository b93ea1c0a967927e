// Scan assembly: columns land at their measurement id; a frame is delivered when its column
// window is full, or incomplete when a newer frame starts first.
#include "drivers/ouster/scan_assembler.h"

#include <algorithm>
#include <cmath>

namespace vantage::ouster {

namespace {
// Sensor timestamps are arbitrary 64-bit values on the wire; arithmetic on them wraps (defined
// in C++20) instead of overflowing, so garbage in gives garbage times, never undefined behaviour.
TimeNs wrapAdd(TimeNs a, TimeNs b) {
  return static_cast<TimeNs>(static_cast<std::uint64_t>(a) + static_cast<std::uint64_t>(b));
}
TimeNs wrapSub(TimeNs a, TimeNs b) {
  return static_cast<TimeNs>(static_cast<std::uint64_t>(a) - static_cast<std::uint64_t>(b));
}
}  // namespace

void OusterCounters::count(PacketStatus s) {
  switch (s) {
    case PacketStatus::Ok:
      ++ok;
      break;
    case PacketStatus::WrongSize:
      ++bad_size;
      break;
    case PacketStatus::WrongProfile:
      ++wrong_profile;
      break;
    case PacketStatus::BadPacketType:
      ++bad_packet_type;
      break;
    case PacketStatus::BadCrc:
      ++bad_crc;
      break;
    case PacketStatus::WrongInitId:
      ++wrong_init_id;
      break;
    case PacketStatus::WrongSerial:
      ++wrong_serial;
      break;
    case PacketStatus::ColumnOutOfRange:
      ++column_out_of_range;
      break;
  }
}

void OusterCounters::count(ImuStatus s) {
  switch (s) {
    case ImuStatus::Ok:
      ++imu_ok;
      break;
    case ImuStatus::WrongSize:
      ++imu_bad_size;
      break;
    case ImuStatus::NotFinite:
      ++imu_not_finite;
      break;
  }
}

std::uint64_t OusterCounters::rejectedPackets() const {
  return bad_size + wrong_profile + bad_packet_type + bad_crc + wrong_init_id + wrong_serial +
         column_out_of_range;
}

std::vector<std::pair<std::string, std::uint64_t>> OusterCounters::errors() const {
  return {{"bad_size", bad_size},
          {"wrong_profile", wrong_profile},
          {"bad_packet_type", bad_packet_type},
          {"bad_crc", bad_crc},
          {"wrong_init_id", wrong_init_id},
          {"wrong_serial", wrong_serial},
          {"column_out_of_range", column_out_of_range},
          {"out_of_order", out_of_order},
          {"dropped_columns", dropped_columns},
          {"invalid_columns", invalid_columns},
          {"incomplete_frames", incomplete_frames},
          {"imu_bad_size", imu_bad_size},
          {"imu_not_finite", imu_not_finite}};
}

ScanAssembler::ScanAssembler(const Metadata& m, ScanAssemblerConfig cfg)
    : meta_(m), cfg_(cfg), format_(m), lut_(m), window_columns_(m.columnsInWindow()) {}

bool ScanAssembler::newer(std::uint32_t a, std::uint32_t b) const {
  if (format_.headerType() == HeaderType::Fusa && !format_.legacy()) {
    const std::uint32_t d = a - b;
    return d != 0 && d < 0x80000000u;
  }
  const std::uint32_t d = (a - b) & 0xFFFFu;
  return d != 0 && d < 0x8000u;
}

PacketStatus ScanAssembler::addPacket(std::span<const std::uint8_t> bytes, TimeNs receive_time_ns) {
  ++counters_.lidar_packets;
  LidarPacketView view;
  const PacketStatus s = parseLidarPacket(format_, bytes, view);
  counters_.count(s);
  if (s == PacketStatus::Ok) addPacket(view, receive_time_ns);
  return s;
}

void ScanAssembler::startFrame(std::uint32_t frame_id) {
  const int rows = meta_.pixels_per_column, cols = meta_.columns_per_frame;
  scan_ = LidarScan{};
  scan_.resize(rows, cols);
  if (!cfg_.compute_points) scan_.S_points.clear();
  const std::size_t n = static_cast<std::size_t>(rows) * cols;
  if (cfg_.keep_signal) {
    if (format_.hasSignal()) scan_.signal.assign(n, 0);
    scan_.reflectivity.assign(n, 0);
  }
  scan_.frame_id = frame_id;
  received_.assign(cols, 0);
  received_in_window_ = 0;
  last_mid_ = -1;
  have_offset_ = false;
  in_frame_ = true;
}

void ScanAssembler::addPacket(const LidarPacketView& v, TimeNs receive_time_ns) {
  const std::uint32_t frame_id = v.frameId();
  if (in_frame_ && frame_id != scan_.frame_id) {
    if (!newer(frame_id, scan_.frame_id)) {
      ++counters_.out_of_order;  // a late packet of an older frame: never glued to this one
      return;
    }
    deliver();
  }
  if (!in_frame_) {
    if (last_delivered_ && !newer(frame_id, *last_delivered_)) {
      // Belongs to a frame already delivered. Columns outside the window arriving after the
      // window filled are expected (the sensor sends them marked invalid); anything else is late.
      for (int c = 0; c < format_.columnsPerPacket(); ++c) {
        if (v.columnValid(c) && meta_.columnInWindow(v.measurementId(c))) {
          ++counters_.out_of_order;
          break;
        }
      }
      return;
    }
    startFrame(frame_id);
  }

  const int cols = meta_.columns_per_frame;
  const int rows = meta_.pixels_per_column;
  const bool points = cfg_.compute_points;
  const bool keep_signal = cfg_.keep_signal && !scan_.signal.empty();
  const bool keep_refl = cfg_.keep_signal && !scan_.reflectivity.empty();
  bool reordered = false;
  for (int c = 0; c < format_.columnsPerPacket(); ++c) {
    const int m = v.measurementId(c);
    if (received_[m]) {
      ++counters_.out_of_order;  // duplicate column
      continue;
    }
    if (m < last_mid_) reordered = true;
    last_mid_ = m;
    received_[m] = 1;
    const bool in_window = meta_.columnInWindow(m);
    if (in_window) ++received_in_window_;
    const auto t = static_cast<TimeNs>(v.columnTimestampNs(c));
    scan_.column_time_ns[m] = t;
    if (receive_time_ns != 0) {
      const TimeNs off = wrapSub(receive_time_ns, t);
      if (!have_offset_ || off < min_offset_ns_) min_offset_ns_ = off;
      have_offset_ = true;
    }
    if (!v.columnValid(c)) {
      if (in_window) ++counters_.invalid_columns;
      continue;
    }
    scan_.column_valid[m] = 1;
    for (int r = 0; r < rows; ++r) {
      const std::size_t i = static_cast<std::size_t>(r) * cols + m;
      const std::uint32_t mm = v.rangeMm(c, r);
      const float range_m = static_cast<float>(mm) * 1e-3f;
      scan_.range_m[i] = range_m;
      if (points && mm != 0) scan_.S_points[i] = lut_.pointAt(r, m, range_m);
      if (keep_signal) scan_.signal[i] = v.signal(c, r);
      if (keep_refl) scan_.reflectivity[i] = v.reflectivity(c, r);
    }
  }
  if (reordered) ++counters_.out_of_order;
  if (received_in_window_ == window_columns_) deliver();
}

void ScanAssembler::deliver() {
  if (!in_frame_) return;
  const int cols = meta_.columns_per_frame;
  bool all_valid = received_in_window_ == window_columns_;
  for (int m = 0; m < cols && all_valid; ++m)
    if (meta_.columnInWindow(m) && !scan_.column_valid[m]) all_valid = false;
  scan_.complete = all_valid;
  counters_.dropped_columns += static_cast<std::uint64_t>(window_columns_ - received_in_window_);

  // Columns that never arrived get the time they would have fired at, so per-column times stay
  // monotonic and stamp() is meaningful even when column 0 was lost.
  const auto first = std::find(received_.begin(), received_.end(), 1);
  if (first != received_.end()) {
    const int ref = static_cast<int>(first - received_.begin());
    const double dt_ns = 1e9 / meta_.frame_rate_hz / cols;
    for (int m = 0; m < cols; ++m) {
      if (!received_[m])
        scan_.column_time_ns[m] = wrapAdd(scan_.column_time_ns[ref],
                                          static_cast<TimeNs>(std::llround((m - ref) * dt_ns)));
    }
  }
  if (cfg_.stamp_with_receive_time && have_offset_) {
    for (auto& t : scan_.column_time_ns) t = wrapAdd(t, min_offset_ns_);
  }
  ++counters_.frames;
  if (scan_.complete)
    ++counters_.complete_frames;
  else
    ++counters_.incomplete_frames;
  last_delivered_ = scan_.frame_id;
  ready_.push_back(std::move(scan_));
  scan_ = LidarScan{};
  in_frame_ = false;
}

void ScanAssembler::flush() { deliver(); }

void ScanAssembler::reset() {
  in_frame_ = false;
  scan_ = LidarScan{};
  received_.clear();
  received_in_window_ = 0;
  last_mid_ = -1;
  have_offset_ = false;
  last_delivered_.reset();
  ready_.clear();
  counters_ = OusterCounters{};
}

std::optional<LidarScan> ScanAssembler::popScan() {
  if (ready_.empty()) return std::nullopt;
  LidarScan s = std::move(ready_.front());
  ready_.pop_front();
  return s;
}

}  // namespace vantage::ouster
