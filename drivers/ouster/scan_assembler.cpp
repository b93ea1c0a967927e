// Scan assembly: columns land at their measurement id; a frame is delivered when its column
// window is full, or incomplete when a newer frame starts first.
#include "drivers/ouster/scan_assembler.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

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

// The pixel decoding of one packet, specialised per profile and run row by row, so that the
// writes into the row-major scan and the reads of the XYZ table are contiguous across the
// packet's columns (column-by-column decoding strides a whole image row per pixel).
enum class RangeKind { Bits20, Bits19, Bits15x8 };

struct PixelTarget {
  float* range_m;
  Vec3f* points;  // nullptr = do not compute
  std::uint16_t* signal;
  std::uint8_t* reflectivity;
  const Vec3f* dir;
  const Vec3f* off;
};

template <RangeKind kRange, int kRefl, int kSignal>
void fillPixels(const std::uint8_t* data, const PacketFormat& f, const int* cidx, const int* mids,
                int n, int rows, int cols, const PixelTarget& t) {
  const std::size_t px_size = f.pixelSize();
  const std::size_t head = f.columnHeaderSize();
  std::array<const std::uint8_t*, 64> base{};
  for (int k = 0; k < n; ++k) base[k] = data + f.columnOffset(cidx[k]) + head;
  for (int r = 0; r < rows; ++r) {
    const std::size_t row = static_cast<std::size_t>(r) * cols;
    const std::size_t px_off = static_cast<std::size_t>(r) * px_size;
    for (int k = 0; k < n; ++k) {
      const std::uint8_t* q = base[k] + px_off;
      std::uint32_t mm;
      if constexpr (kRange == RangeKind::Bits20) {
        std::memcpy(&mm, q, 4);
        mm &= 0xFFFFF;
      } else if constexpr (kRange == RangeKind::Bits19) {
        mm = (static_cast<std::uint32_t>(q[0]) | (static_cast<std::uint32_t>(q[1]) << 8) |
              (static_cast<std::uint32_t>(q[2]) << 16)) &
             0x7FFFF;
      } else {
        std::uint16_t v;
        std::memcpy(&v, q, 2);
        mm = static_cast<std::uint32_t>(v & 0x7FFF) << 3;
      }
      const std::size_t i = row + mids[k];
      const float rm = static_cast<float>(mm) * 1e-3f;
      t.range_m[i] = rm;
      // Written even for no-return pixels: recycled buffers are not cleared beforehand.
      if (t.points) t.points[i] = mm != 0 ? Vec3f(t.off[i] + rm * t.dir[i]) : Vec3f::Zero();
      if constexpr (kSignal >= 0) {
        if (t.signal) std::memcpy(&t.signal[i], q + kSignal, 2);
      }
      if (t.reflectivity) t.reflectivity[i] = q[kRefl];
    }
  }
}

void decodePixels(Profile p, const std::uint8_t* data, const PacketFormat& f, const int* cidx,
                  const int* mids, int n, int rows, int cols, const PixelTarget& t) {
  switch (p) {
    case Profile::Legacy:
      return fillPixels<RangeKind::Bits20, 4, 6>(data, f, cidx, mids, n, rows, cols, t);
    case Profile::Rng19Rfl8Sig16Nir16:
      return fillPixels<RangeKind::Bits19, 4, 6>(data, f, cidx, mids, n, rows, cols, t);
    case Profile::Rng19Rfl8Sig16Nir16Dual:
    case Profile::FiveWordPixel:
      return fillPixels<RangeKind::Bits19, 3, 8>(data, f, cidx, mids, n, rows, cols, t);
    case Profile::Rng15Rfl8Nir8:
    case Profile::Rng15Rfl8Nir8Dual:
    case Profile::FusaRng15Rfl8Nir8Dual:
      return fillPixels<RangeKind::Bits15x8, 2, -1>(data, f, cidx, mids, n, rows, cols, t);
  }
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
  const std::size_t n = static_cast<std::size_t>(rows) * cols;
  const bool want_signal = cfg_.keep_signal && format_.hasSignal();
  const bool want_refl = cfg_.keep_signal;
  // A recycled scan of the right shape needs no clearing: every received valid column is fully
  // written, and deliver() zeroes the columns that were not.
  bool reuse = false;
  while (!spare_.empty() && !reuse) {
    scan_ = std::move(spare_.back());
    spare_.pop_back();
    reuse = scan_.rows == rows && scan_.columns == cols && scan_.range_m.size() == n &&
            scan_.S_points.size() == (cfg_.compute_points ? n : 0) &&
            scan_.signal.size() == (want_signal ? n : 0) &&
            scan_.reflectivity.size() == (want_refl ? n : 0) &&
            scan_.column_valid.size() == static_cast<std::size_t>(cols) &&
            scan_.column_time_ns.size() == static_cast<std::size_t>(cols);
  }
  if (reuse) {
    std::fill(scan_.column_valid.begin(), scan_.column_valid.end(), 0);
  } else {
    scan_ = LidarScan{};
    scan_.resize(rows, cols);
    if (!cfg_.compute_points) scan_.S_points.clear();
    if (want_signal) scan_.signal.assign(n, 0);
    if (want_refl) scan_.reflectivity.assign(n, 0);
  }
  scan_.complete = false;
  scan_.frame_id = frame_id;
  received_.assign(cols, 0);
  received_in_window_ = 0;
  last_mid_ = -1;
  have_offset_ = false;
  in_frame_ = true;
}

void ScanAssembler::recycle(LidarScan&& scan) {
  if (spare_.size() < 2) spare_.push_back(std::move(scan));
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

  std::array<int, 64> cidx{}, mids{};  // valid, first-seen columns of this packet
  int n = 0;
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
    cidx[n] = c;
    mids[n] = m;
    ++n;
  }
  if (n > 0) {
    PixelTarget t;
    t.range_m = scan_.range_m.data();
    t.points = cfg_.compute_points ? scan_.S_points.data() : nullptr;
    t.signal = scan_.signal.empty() ? nullptr : scan_.signal.data();
    t.reflectivity = scan_.reflectivity.empty() ? nullptr : scan_.reflectivity.data();
    t.dir = lut_.directions().data();
    t.off = lut_.offsets().data();
    decodePixels(format_.profile(), v.data(), format_, cidx.data(), mids.data(), n,
                 meta_.pixels_per_column, meta_.columns_per_frame, t);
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
  // Columns without valid data read as no return (their buffers may hold an older frame).
  const int rows = meta_.pixels_per_column;
  for (int m = 0; m < cols; ++m) {
    if (scan_.column_valid[m]) continue;
    for (int r = 0; r < rows; ++r) {
      const std::size_t i = scan_.index(r, m);
      scan_.range_m[i] = 0.0f;
      if (!scan_.S_points.empty()) scan_.S_points[i] = Vec3f::Zero();
      if (!scan_.signal.empty()) scan_.signal[i] = 0;
      if (!scan_.reflectivity.empty()) scan_.reflectivity[i] = 0;
    }
  }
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
  ready_.clear();  // spare buffers are kept: they carry no stream state
  counters_ = OusterCounters{};
}

std::optional<LidarScan> ScanAssembler::popScan() {
  if (ready_.empty()) return std::nullopt;
  LidarScan s = std::move(ready_.front());
  ready_.pop_front();
  return s;
}

}  // namespace vantage::ouster
