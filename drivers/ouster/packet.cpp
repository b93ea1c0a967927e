// Ouster packet format, parser and encoder. Offsets are those pinned by the wire structs in
// packet.h; every read is bounds-safe because parseLidarPacket checks the size first.
#include "drivers/ouster/packet.h"

#include <array>
#include <cmath>
#include <stdexcept>

namespace vantage::ouster {

namespace {

// Slicing-by-8 tables for the reflected CRC-64: table[0] is the classic byte table, table[k]
// advances a byte k further, so eight bytes fold in with eight lookups (the sensor's ~25 kB
// packets at 640/s must not cost more than the decoding itself).
using CrcTables = std::array<std::array<std::uint64_t, 256>, 8>;
constexpr CrcTables makeCrcTables() {
  constexpr std::uint64_t kPoly = 0xC96C5795D7870F42ull;  // ECMA-182, bit-reflected
  CrcTables t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint64_t r = i;
    for (int b = 0; b < 8; ++b) r = (r & 1) ? (r >> 1) ^ kPoly : r >> 1;
    t[0][i] = r;
  }
  for (int k = 1; k < 8; ++k)
    for (int i = 0; i < 256; ++i) t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xFF];
  return t;
}
constexpr CrcTables kCrc = makeCrcTables();

template <class T>
void store(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

std::uint32_t load24(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16);
}
std::uint64_t load40(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 4; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
void store24(std::uint8_t* p, std::uint32_t v) {
  p[0] = v & 0xFF;
  p[1] = (v >> 8) & 0xFF;
  p[2] = (v >> 16) & 0xFF;
}
void store40(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 5; ++i) p[i] = (v >> (8 * i)) & 0xFF;
}
// 19-bit range in the low bits of a 3-byte field whose top 5 bits are flags.
void storeRange19(std::uint8_t* p, std::uint32_t range_mm) {
  p[0] = range_mm & 0xFF;
  p[1] = (range_mm >> 8) & 0xFF;
  p[2] = (range_mm >> 16) & 0x07;
}

// Per-profile byte offsets inside a pixel; -1 = the profile lacks the field.
struct PixelLayout {
  int reflectivity, reflectivity2, signal, signal2, nir, range2;
  bool nir8;  // nir stored as nir / 16 in one byte
};

PixelLayout layoutOf(Profile p) {
  switch (p) {
    case Profile::Legacy:
      return {4, -1, 6, -1, 8, -1, false};
    case Profile::Rng19Rfl8Sig16Nir16:
      return {4, -1, 6, -1, 8, -1, false};
    case Profile::Rng19Rfl8Sig16Nir16Dual:
    case Profile::FiveWordPixel:
      return {3, 7, 8, 10, 12, 4, false};
    case Profile::Rng15Rfl8Nir8:
      return {2, -1, -1, -1, 3, -1, true};
    case Profile::Rng15Rfl8Nir8Dual:
    case Profile::FusaRng15Rfl8Nir8Dual:
      return {2, 6, -1, -1, 3, 4, true};
  }
  return {4, -1, 6, -1, 8, -1, false};
}

bool lowBandwidth(Profile p) {
  return p == Profile::Rng15Rfl8Nir8 || p == Profile::Rng15Rfl8Nir8Dual ||
         p == Profile::FusaRng15Rfl8Nir8Dual;
}

}  // namespace

std::uint64_t crc64(const std::uint8_t* data, std::size_t size) {
  std::uint64_t crc = ~0ull;
  std::size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, data + i, 8);  // little-endian host (static_assert'ed layouts assume it)
    crc ^= w;
    crc = kCrc[7][crc & 0xFF] ^ kCrc[6][(crc >> 8) & 0xFF] ^ kCrc[5][(crc >> 16) & 0xFF] ^
          kCrc[4][(crc >> 24) & 0xFF] ^ kCrc[3][(crc >> 32) & 0xFF] ^ kCrc[2][(crc >> 40) & 0xFF] ^
          kCrc[1][(crc >> 48) & 0xFF] ^ kCrc[0][crc >> 56];
  }
  for (; i < size; ++i) crc = kCrc[0][(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

// ---------------------------------------------------------------- PacketFormat

std::size_t PacketFormat::pixelSizeOf(Profile p) {
  switch (p) {
    case Profile::Legacy:
      return sizeof(wire::LegacyPixel);
    case Profile::Rng19Rfl8Sig16Nir16:
      return sizeof(wire::SinglePixel);
    case Profile::Rng19Rfl8Sig16Nir16Dual:
      return sizeof(wire::DualPixel);
    case Profile::Rng15Rfl8Nir8:
      return sizeof(wire::LowBandwidthPixel);
    case Profile::Rng15Rfl8Nir8Dual:
    case Profile::FusaRng15Rfl8Nir8Dual:
      return sizeof(wire::LowBandwidthDualPixel);
    case Profile::FiveWordPixel:
      return sizeof(wire::FiveWordPixel);
  }
  return 12;
}

std::size_t PacketFormat::packetSizeOf(Profile p, int pixels_per_column, int columns_per_packet) {
  const bool legacy = p == Profile::Legacy;
  const std::size_t col =
      (legacy ? sizeof(wire::LegacyColumnHeader) + 4 : sizeof(wire::ColumnHeader)) +
      pixelSizeOf(p) * static_cast<std::size_t>(pixels_per_column);
  return (legacy ? 0 : sizeof(wire::StandardPacketHeader) + sizeof(wire::PacketFooter)) +
         col * static_cast<std::size_t>(columns_per_packet);
}

PacketFormat::PacketFormat(const Metadata& m)
    : profile_(m.udp_profile_lidar),
      header_type_(m.header_type),
      has_crc_(m.footerHasCrc()),
      columns_per_packet_(m.columns_per_packet),
      pixels_per_column_(m.pixels_per_column),
      columns_per_frame_(m.columns_per_frame),
      init_id_(m.init_id),
      serial_(m.serialNumber()) {
  const std::string problem = validate(m);
  if (!problem.empty()) {
    const auto colon = problem.find(':');
    throw MetadataError(problem.substr(0, colon), problem.substr(colon + 2));
  }
  pixel_size_ = pixelSizeOf(profile_);
  column_size_ = columnHeaderSize() + pixel_size_ * pixels_per_column_ + columnFooterSize();
  packet_size_ = packetSizeOf(profile_, pixels_per_column_, columns_per_packet_);
}

bool PacketFormat::hasSignal() const { return layoutOf(profile_).signal >= 0; }

std::uint32_t PacketFormat::maxRangeMm() const {
  if (legacy()) return 0xFFFFF;
  if (lowBandwidth(profile_)) return 0x7FFFu << 3;
  return 0x7FFFF;
}

// ---------------------------------------------------------------- parsing

const char* packetStatusName(PacketStatus s) {
  switch (s) {
    case PacketStatus::Ok:
      return "ok";
    case PacketStatus::WrongSize:
      return "bad_size";
    case PacketStatus::WrongProfile:
      return "wrong_profile";
    case PacketStatus::BadPacketType:
      return "bad_packet_type";
    case PacketStatus::BadCrc:
      return "bad_crc";
    case PacketStatus::WrongInitId:
      return "wrong_init_id";
    case PacketStatus::WrongSerial:
      return "wrong_serial";
    case PacketStatus::ColumnOutOfRange:
      return "column_out_of_range";
  }
  return "unknown";
}

PacketStatus parseLidarPacket(const PacketFormat& f, std::span<const std::uint8_t> bytes,
                              LidarPacketView& out) {
  if (bytes.size() != f.packetSize()) {
    for (Profile p : allProfiles()) {
      if (p != f.profile() &&
          PacketFormat::packetSizeOf(p, f.pixelsPerColumn(), f.columnsPerPacket()) == bytes.size())
        return PacketStatus::WrongProfile;
    }
    return PacketStatus::WrongSize;
  }
  const std::uint8_t* d = bytes.data();
  LidarPacketView v;
  v.format_ = &f;
  v.data_ = d;
  if (!f.legacy()) {
    if (v.packetType() != wire::kLidarPacketType) return PacketStatus::BadPacketType;
    if (f.hasCrc()) {
      const std::size_t n = bytes.size() - sizeof(std::uint64_t);
      if (crc64(d, n) != LidarPacketView::load<std::uint64_t>(d + n)) return PacketStatus::BadCrc;
    }
    const std::uint32_t init = v.initId();
    if (f.initId() != 0 && init != 0 && init != f.initId()) return PacketStatus::WrongInitId;
    const std::uint64_t sn = v.serial();
    if (f.serial() != 0 && sn != 0 && sn != f.serial()) return PacketStatus::WrongSerial;
  }
  for (int c = 0; c < f.columnsPerPacket(); ++c) {
    if (v.measurementId(c) >= f.columnsPerFrame()) return PacketStatus::ColumnOutOfRange;
  }
  out = v;
  return PacketStatus::Ok;
}

std::uint16_t LidarPacketView::packetType() const {
  if (format_->legacy()) return 0;
  if (format_->headerType() == HeaderType::Fusa) return data_[0];
  return load<std::uint16_t>(data_);
}

std::uint32_t LidarPacketView::frameId() const {
  if (format_->legacy()) return load<std::uint16_t>(data_ + 10);
  if (format_->headerType() == HeaderType::Fusa) return load<std::uint32_t>(data_ + 4);
  return load<std::uint16_t>(data_ + 2);
}

std::uint32_t LidarPacketView::initId() const {
  if (format_->legacy()) return 0;
  return load24(data_ + (format_->headerType() == HeaderType::Fusa ? 1 : 4));
}

std::uint64_t LidarPacketView::serial() const {
  if (format_->legacy()) return 0;
  return load40(data_ + (format_->headerType() == HeaderType::Fusa ? 11 : 7));
}

std::uint8_t LidarPacketView::alertFlags() const {
  if (format_->legacy()) return 0;
  return data_[format_->headerType() == HeaderType::Fusa ? 8 : 12];
}

std::uint8_t LidarPacketView::thermalShutdown() const {
  return format_->legacy() ? 0 : data_[18] & 0x0F;
}

std::uint8_t LidarPacketView::shotLimiting() const {
  return format_->legacy() ? 0 : data_[19] & 0x0F;
}

std::uint32_t LidarPacketView::columnStatus(int col) const {
  if (format_->legacy()) {
    return load<std::uint32_t>(colBase(col) + format_->columnSize() - 4);
  }
  return load<std::uint16_t>(colBase(col) + 10);
}

std::uint32_t LidarPacketView::encoderCount(int col) const {
  return format_->legacy() ? load<std::uint32_t>(colBase(col) + 12) : 0;
}

std::uint16_t LidarPacketView::columnFrameId(int col) const {
  return format_->legacy() ? load<std::uint16_t>(colBase(col) + 10)
                           : static_cast<std::uint16_t>(frameId());
}

std::uint32_t LidarPacketView::rangeMm(int col, int p) const {
  const std::uint8_t* q = px(col, p);
  switch (format_->profile()) {
    case Profile::Legacy:
      return load<std::uint32_t>(q) & 0xFFFFF;
    case Profile::Rng19Rfl8Sig16Nir16:
    case Profile::Rng19Rfl8Sig16Nir16Dual:
    case Profile::FiveWordPixel:
      return load24(q) & 0x7FFFF;
    case Profile::Rng15Rfl8Nir8:
    case Profile::Rng15Rfl8Nir8Dual:
    case Profile::FusaRng15Rfl8Nir8Dual:
      return static_cast<std::uint32_t>(load<std::uint16_t>(q) & 0x7FFF) << 3;
  }
  return 0;
}

std::uint32_t LidarPacketView::range2Mm(int col, int p) const {
  const int off = layoutOf(format_->profile()).range2;
  if (off < 0) return 0;
  const std::uint8_t* q = px(col, p) + off;
  if (lowBandwidth(format_->profile()))
    return static_cast<std::uint32_t>(load<std::uint16_t>(q) & 0x7FFF) << 3;
  return load24(q) & 0x7FFFF;
}

std::uint16_t LidarPacketView::signal(int col, int p) const {
  const int off = layoutOf(format_->profile()).signal;
  return off < 0 ? 0 : load<std::uint16_t>(px(col, p) + off);
}

std::uint16_t LidarPacketView::signal2(int col, int p) const {
  const int off = layoutOf(format_->profile()).signal2;
  return off < 0 ? 0 : load<std::uint16_t>(px(col, p) + off);
}

std::uint8_t LidarPacketView::reflectivity(int col, int p) const {
  return px(col, p)[layoutOf(format_->profile()).reflectivity];
}

std::uint8_t LidarPacketView::reflectivity2(int col, int p) const {
  const int off = layoutOf(format_->profile()).reflectivity2;
  return off < 0 ? 0 : px(col, p)[off];
}

std::uint16_t LidarPacketView::nir(int col, int p) const {
  const PixelLayout l = layoutOf(format_->profile());
  if (l.nir8) return static_cast<std::uint16_t>(px(col, p)[l.nir] << 4);
  return load<std::uint16_t>(px(col, p) + l.nir);
}

// ---------------------------------------------------------------- encoding

void LidarPacketColumns::resize(const PacketFormat& f) {
  columns.assign(f.columnsPerPacket(), ColumnData{});
  for (auto& c : columns) c.pixels.assign(f.pixelsPerColumn(), PixelData{});
}

void encodeLidarPacket(const PacketFormat& f, const LidarPacketColumns& in,
                       std::vector<std::uint8_t>& out) {
  if (in.columns.size() != static_cast<std::size_t>(f.columnsPerPacket()))
    throw std::invalid_argument("encodeLidarPacket: " + std::to_string(in.columns.size()) +
                                " columns, the format has " + std::to_string(f.columnsPerPacket()));
  out.assign(f.packetSize(), 0);
  std::uint8_t* d = out.data();
  const Profile profile = f.profile();
  const PixelLayout l = layoutOf(profile);
  const std::uint32_t max_range = f.maxRangeMm();
  const std::uint32_t init_id = in.init_id != 0 ? in.init_id : f.initId();
  const std::uint64_t serial = in.serial != 0 ? in.serial : f.serial();

  if (!f.legacy()) {
    if (f.headerType() == HeaderType::Fusa) {
      d[0] = static_cast<std::uint8_t>(wire::kLidarPacketType);
      store24(d + 1, init_id & 0xFFFFFF);
      store<std::uint32_t>(d + 4, in.frame_id);
      d[8] = in.alert_flags;
      store40(d + 11, serial & 0xFFFFFFFFFFull);
    } else {
      store<std::uint16_t>(d, wire::kLidarPacketType);
      store<std::uint16_t>(d + 2, static_cast<std::uint16_t>(in.frame_id));
      store24(d + 4, init_id & 0xFFFFFF);
      store40(d + 7, serial & 0xFFFFFFFFFFull);
      d[12] = in.alert_flags;
    }
    d[18] = in.thermal_shutdown & 0x0F;
    d[19] = in.shot_limiting & 0x0F;
  }

  auto clampRange = [&](std::uint32_t r) { return r > max_range ? 0u : r; };
  for (int c = 0; c < f.columnsPerPacket(); ++c) {
    const ColumnData& col = in.columns[c];
    if (col.pixels.size() != static_cast<std::size_t>(f.pixelsPerColumn()))
      throw std::invalid_argument("encodeLidarPacket: column " + std::to_string(c) + " has " +
                                  std::to_string(col.pixels.size()) + " pixels, the format has " +
                                  std::to_string(f.pixelsPerColumn()));
    if (col.measurement_id >= f.columnsPerFrame())
      throw std::invalid_argument("encodeLidarPacket: measurement id " +
                                  std::to_string(col.measurement_id) + " out of range");
    std::uint8_t* cb = d + f.columnOffset(c);
    store<std::uint64_t>(cb, col.timestamp_ns);
    store<std::uint16_t>(cb + 8, col.measurement_id);
    if (f.legacy()) {
      store<std::uint16_t>(cb + 10, static_cast<std::uint16_t>(in.frame_id));
      const auto enc = static_cast<std::uint32_t>(static_cast<std::uint64_t>(col.measurement_id) *
                                                  wire::kEncoderTicksPerRev / f.columnsPerFrame());
      store<std::uint32_t>(cb + 12, enc);
      store<std::uint32_t>(cb + f.columnSize() - 4, col.valid ? 0xFFFFFFFFu : 0u);
    } else {
      store<std::uint16_t>(cb + 10, col.valid ? 1 : 0);
    }
    for (int p = 0; p < f.pixelsPerColumn(); ++p) {
      const PixelData& px = col.pixels[p];
      std::uint8_t* q = d + f.pixelOffset(c, p);
      const std::uint32_t r = clampRange(px.range_mm), r2 = clampRange(px.range2_mm);
      switch (profile) {
        case Profile::Legacy:
          store<std::uint32_t>(q, r & 0xFFFFF);
          break;
        case Profile::Rng19Rfl8Sig16Nir16:
        case Profile::Rng19Rfl8Sig16Nir16Dual:
        case Profile::FiveWordPixel:
          storeRange19(q, r);
          break;
        case Profile::Rng15Rfl8Nir8:
        case Profile::Rng15Rfl8Nir8Dual:
        case Profile::FusaRng15Rfl8Nir8Dual:
          store<std::uint16_t>(q, static_cast<std::uint16_t>((r >> 3) & 0x7FFF));
          break;
      }
      q[l.reflectivity] = px.reflectivity;
      if (l.signal >= 0) store<std::uint16_t>(q + l.signal, px.signal);
      if (l.nir8)
        q[l.nir] = static_cast<std::uint8_t>(std::min<std::uint32_t>(px.nir >> 4, 0xFF));
      else
        store<std::uint16_t>(q + l.nir, px.nir);
      if (l.range2 >= 0) {
        if (lowBandwidth(profile))
          store<std::uint16_t>(q + l.range2, static_cast<std::uint16_t>((r2 >> 3) & 0x7FFF));
        else
          storeRange19(q + l.range2, r2);
      }
      if (l.reflectivity2 >= 0) q[l.reflectivity2] = px.reflectivity2;
      if (l.signal2 >= 0) store<std::uint16_t>(q + l.signal2, px.signal2);
    }
  }
  if (f.hasCrc()) {
    const std::size_t n = out.size() - sizeof(std::uint64_t);
    store<std::uint64_t>(d + n, crc64(d, n));
  }
}

void decodeLidarPacket(const LidarPacketView& v, LidarPacketColumns& out) {
  const PacketFormat& f = v.format();
  out.resize(f);
  out.frame_id = v.frameId();
  out.init_id = v.initId();
  out.serial = v.serial();
  out.alert_flags = v.alertFlags();
  out.shot_limiting = v.shotLimiting();
  out.thermal_shutdown = v.thermalShutdown();
  for (int c = 0; c < f.columnsPerPacket(); ++c) {
    ColumnData& col = out.columns[c];
    col.timestamp_ns = v.columnTimestampNs(c);
    col.measurement_id = v.measurementId(c);
    col.valid = v.columnValid(c);
    for (int p = 0; p < f.pixelsPerColumn(); ++p) {
      PixelData& px = col.pixels[p];
      px.range_mm = v.rangeMm(c, p);
      px.signal = v.signal(c, p);
      px.reflectivity = v.reflectivity(c, p);
      px.nir = v.nir(c, p);
      px.range2_mm = v.range2Mm(c, p);
      px.signal2 = v.signal2(c, p);
      px.reflectivity2 = v.reflectivity2(c, p);
    }
  }
}

// ---------------------------------------------------------------- IMU

const char* imuStatusName(ImuStatus s) {
  switch (s) {
    case ImuStatus::Ok:
      return "ok";
    case ImuStatus::WrongSize:
      return "bad_size";
    case ImuStatus::NotFinite:
      return "not_finite";
  }
  return "unknown";
}

ImuStatus parseImuPacket(std::span<const std::uint8_t> bytes, ImuSample& out) {
  if (bytes.size() != kLegacyImuPacketSize) return ImuStatus::WrongSize;
  wire::LegacyImuPacket w;
  std::memcpy(&w, bytes.data(), sizeof(w));
  constexpr float kG = 9.80665f;
  constexpr float kDegToRad = static_cast<float>(3.14159265358979323846 / 180.0);
  ImuSample s;
  s.sys_timestamp_ns = w.sys_timestamp_ns;
  s.accel_timestamp_ns = w.accel_timestamp_ns;
  s.gyro_timestamp_ns = w.gyro_timestamp_ns;
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(w.accel_g[i]) || !std::isfinite(w.gyro_deg_s[i]))
      return ImuStatus::NotFinite;
    s.accel_mps2[i] = w.accel_g[i] * kG;
    s.gyro_radps[i] = w.gyro_deg_s[i] * kDegToRad;
  }
  out = s;
  return ImuStatus::Ok;
}

void encodeImuPacket(const ImuSample& in, std::vector<std::uint8_t>& out) {
  wire::LegacyImuPacket w{};
  w.sys_timestamp_ns = in.sys_timestamp_ns;
  w.accel_timestamp_ns = in.accel_timestamp_ns;
  w.gyro_timestamp_ns = in.gyro_timestamp_ns;
  constexpr float kG = 9.80665f;
  constexpr float kRadToDeg = static_cast<float>(180.0 / 3.14159265358979323846);
  for (int i = 0; i < 3; ++i) {
    w.accel_g[i] = in.accel_mps2[i] / kG;
    w.gyro_deg_s[i] = in.gyro_radps[i] * kRadToDeg;
  }
  out.resize(sizeof(w));
  std::memcpy(out.data(), &w, sizeof(w));
}

}  // namespace vantage::ouster
