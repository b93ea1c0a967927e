// Ouster lidar and IMU UDP packets: wire layouts, a pure parser with an explicit result for every
// reject, and an encoder producing byte-identical sensor packets (for the simulator and tests).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "drivers/ouster/metadata.h"

namespace vantage::ouster {

// Wire layouts, little endian, exactly as Ouster's "Sensor Data" documentation draws them. The
// parser reads fields by offset with memcpy (packets are not aligned); these structs pin the
// offsets down and the static_asserts keep them honest.
namespace wire {
#pragma pack(push, 1)
// LEGACY: no packet header; every column starts with this and ends with a u32 status.
struct LegacyColumnHeader {
  std::uint64_t timestamp_ns;
  std::uint16_t measurement_id;
  std::uint16_t frame_id;
  std::uint32_t encoder_count;  // 90112 ticks per revolution
};
struct LegacyPixel {
  std::uint32_t range_and_flags;  // bits 0-19 range mm
  std::uint16_t reflectivity;     // 8 bits used since FW 2.1
  std::uint16_t signal;
  std::uint16_t nir;
  std::uint16_t unused;
};
// Non-legacy 32-byte packet headers.
struct StandardPacketHeader {
  std::uint16_t packet_type;  // 0x0001 = lidar
  std::uint16_t frame_id;
  std::uint8_t init_id[3];  // 24 bits
  std::uint8_t prod_sn[5];  // 40 bits
  std::uint8_t alert_flags;
  std::uint8_t reserved0[3];
  std::uint8_t countdown_thermal_shutdown;
  std::uint8_t countdown_shot_limiting;
  std::uint8_t thermal_shutdown;  // low 4 bits
  std::uint8_t shot_limiting;     // low 4 bits
  std::uint8_t reserved1[12];
};
struct FusaPacketHeader {
  std::uint8_t packet_type;  // 0x01 = lidar
  std::uint8_t init_id[3];
  std::uint32_t frame_id;  // 32 bits, never wraps in practice
  std::uint8_t alert_flags;
  std::uint8_t reserved0[2];
  std::uint8_t prod_sn[5];
  std::uint8_t countdown_thermal_shutdown;
  std::uint8_t countdown_shot_limiting;
  std::uint8_t thermal_shutdown;
  std::uint8_t shot_limiting;
  std::uint8_t reserved1[12];
};
struct ColumnHeader {
  std::uint64_t timestamp_ns;
  std::uint16_t measurement_id;
  std::uint16_t status;  // bit 0 = valid
};
struct PacketFooter {
  std::uint8_t reserved[24];
  std::uint64_t crc64;  // CRC-64 of every byte before it, where the profile carries one
};
// RNG19_RFL8_SIG16_NIR16
struct SinglePixel {
  std::uint32_t range_and_flags;  // bits 0-18 range mm, 19-23 flags
  std::uint8_t reflectivity;
  std::uint8_t reserved0;
  std::uint16_t signal;
  std::uint16_t nir;
  std::uint8_t reserved1;
  std::uint8_t window;
};
// RNG19_RFL8_SIG16_NIR16_DUAL
struct DualPixel {
  std::uint8_t range_and_flags[3];  // bits 0-18 range mm, 19-23 flags
  std::uint8_t reflectivity;
  std::uint8_t range2_and_flags[3];
  std::uint8_t reflectivity2;
  std::uint16_t signal;
  std::uint16_t signal2;
  std::uint16_t nir;
  std::uint8_t reserved;
  std::uint8_t window;
};
// RNG15_RFL8_NIR8
struct LowBandwidthPixel {
  std::uint16_t range_and_flag;  // bits 0-14 range in 8 mm, bit 15 flag
  std::uint8_t reflectivity;
  std::uint8_t nir;  // nir / 16
};
// RNG15_RFL8_NIR8_DUAL and FUSA_RNG15_RFL8_NIR8_DUAL
struct LowBandwidthDualPixel {
  std::uint16_t range_and_flag;
  std::uint8_t reflectivity;
  std::uint8_t nir;
  std::uint16_t range2_and_flag;
  std::uint8_t reflectivity2;
  std::uint8_t window;
};
// FIVE_WORD_PIXEL
struct FiveWordPixel {
  std::uint8_t range_and_flags[3];
  std::uint8_t reflectivity;
  std::uint8_t range2_and_flags[3];
  std::uint8_t reflectivity2;
  std::uint16_t signal;
  std::uint16_t signal2;
  std::uint16_t nir;
  std::uint8_t reserved[6];
};
// IMU packet of the LEGACY IMU profile.
struct LegacyImuPacket {
  std::uint64_t sys_timestamp_ns;
  std::uint64_t accel_timestamp_ns;
  std::uint64_t gyro_timestamp_ns;
  float accel_g[3];     // linear acceleration, g
  float gyro_deg_s[3];  // angular velocity, deg/s
};
#pragma pack(pop)

static_assert(std::endian::native == std::endian::little, "the parser reads wire fields in place");
static_assert(sizeof(LegacyColumnHeader) == 16);
static_assert(offsetof(LegacyColumnHeader, measurement_id) == 8);
static_assert(offsetof(LegacyColumnHeader, frame_id) == 10);
static_assert(offsetof(LegacyColumnHeader, encoder_count) == 12);
static_assert(sizeof(LegacyPixel) == 12);
static_assert(offsetof(LegacyPixel, reflectivity) == 4 && offsetof(LegacyPixel, signal) == 6 &&
              offsetof(LegacyPixel, nir) == 8);
static_assert(sizeof(StandardPacketHeader) == 32);
static_assert(offsetof(StandardPacketHeader, frame_id) == 2);
static_assert(offsetof(StandardPacketHeader, init_id) == 4);
static_assert(offsetof(StandardPacketHeader, prod_sn) == 7);
static_assert(offsetof(StandardPacketHeader, alert_flags) == 12);
static_assert(offsetof(StandardPacketHeader, countdown_thermal_shutdown) == 16);
static_assert(offsetof(StandardPacketHeader, shot_limiting) == 19);
static_assert(sizeof(FusaPacketHeader) == 32);
static_assert(offsetof(FusaPacketHeader, init_id) == 1);
static_assert(offsetof(FusaPacketHeader, frame_id) == 4);
static_assert(offsetof(FusaPacketHeader, alert_flags) == 8);
static_assert(offsetof(FusaPacketHeader, prod_sn) == 11);
static_assert(offsetof(FusaPacketHeader, countdown_thermal_shutdown) == 16);
static_assert(sizeof(ColumnHeader) == 12);
static_assert(offsetof(ColumnHeader, measurement_id) == 8 && offsetof(ColumnHeader, status) == 10);
static_assert(sizeof(PacketFooter) == 32 && offsetof(PacketFooter, crc64) == 24);
static_assert(sizeof(SinglePixel) == 12);
static_assert(offsetof(SinglePixel, reflectivity) == 4 && offsetof(SinglePixel, signal) == 6 &&
              offsetof(SinglePixel, nir) == 8 && offsetof(SinglePixel, window) == 11);
static_assert(sizeof(DualPixel) == 16);
static_assert(offsetof(DualPixel, reflectivity) == 3 &&
              offsetof(DualPixel, range2_and_flags) == 4 &&
              offsetof(DualPixel, reflectivity2) == 7 && offsetof(DualPixel, signal) == 8 &&
              offsetof(DualPixel, signal2) == 10 && offsetof(DualPixel, nir) == 12 &&
              offsetof(DualPixel, window) == 15);
static_assert(sizeof(LowBandwidthPixel) == 4);
static_assert(offsetof(LowBandwidthPixel, reflectivity) == 2 &&
              offsetof(LowBandwidthPixel, nir) == 3);
static_assert(sizeof(LowBandwidthDualPixel) == 8);
static_assert(offsetof(LowBandwidthDualPixel, range2_and_flag) == 4 &&
              offsetof(LowBandwidthDualPixel, reflectivity2) == 6 &&
              offsetof(LowBandwidthDualPixel, window) == 7);
static_assert(sizeof(FiveWordPixel) == 20);
static_assert(offsetof(FiveWordPixel, signal) == 8 && offsetof(FiveWordPixel, nir) == 12);
static_assert(sizeof(LegacyImuPacket) == 48);
static_assert(offsetof(LegacyImuPacket, accel_g) == 24 &&
              offsetof(LegacyImuPacket, gyro_deg_s) == 36);

constexpr std::uint32_t kEncoderTicksPerRev = 90112;
constexpr std::uint16_t kLidarPacketType = 0x0001;
}  // namespace wire

// CRC-64 as the sensor computes it: ECMA-182 polynomial, reflected (0xC96C5795D7870F42), initial
// value and final xor all ones (the variant also known as CRC-64/XZ; check("123456789") =
// 0x995DC9BBDF1939FA).
std::uint64_t crc64(const std::uint8_t* data, std::size_t size);

// The byte layout of one sensor configuration's lidar packets.
class PacketFormat {
 public:
  explicit PacketFormat(const Metadata& m);

  Profile profile() const { return profile_; }
  HeaderType headerType() const { return header_type_; }
  bool legacy() const { return profile_ == Profile::Legacy; }
  bool dualReturn() const { return isDualReturn(profile_); }
  bool hasSignal() const;  // the profile carries signal photons
  bool hasCrc() const { return has_crc_; }
  int columnsPerPacket() const { return columns_per_packet_; }
  int pixelsPerColumn() const { return pixels_per_column_; }
  int columnsPerFrame() const { return columns_per_frame_; }
  std::uint32_t initId() const { return init_id_; }  // 0 = not checked
  std::uint64_t serial() const { return serial_; }   // 0 = not checked

  std::size_t packetSize() const { return packet_size_; }
  std::size_t packetHeaderSize() const { return legacy() ? 0 : 32; }
  std::size_t columnHeaderSize() const { return legacy() ? 16 : 12; }
  std::size_t pixelSize() const { return pixel_size_; }
  std::size_t columnFooterSize() const { return legacy() ? 4 : 0; }
  std::size_t columnSize() const { return column_size_; }  // stride between columns
  std::size_t packetFooterSize() const { return legacy() ? 0 : 32; }
  std::size_t columnOffset(int col) const {
    return packetHeaderSize() + static_cast<std::size_t>(col) * column_size_;
  }
  std::size_t pixelOffset(int col, int px) const {
    return columnOffset(col) + columnHeaderSize() + static_cast<std::size_t>(px) * pixel_size_;
  }
  // Largest range the profile can carry, mm.
  std::uint32_t maxRangeMm() const;

  static std::size_t pixelSizeOf(Profile p);
  static std::size_t packetSizeOf(Profile p, int pixels_per_column, int columns_per_packet);

 private:
  Profile profile_;
  HeaderType header_type_;
  bool has_crc_;
  int columns_per_packet_, pixels_per_column_, columns_per_frame_;
  std::uint32_t init_id_;
  std::uint64_t serial_;
  std::size_t pixel_size_, column_size_, packet_size_;
};

// Why a packet was dropped. Every reject has its own value (and its own counter downstream).
enum class PacketStatus {
  Ok,
  WrongSize,         // size matches no configuration of this sensor
  WrongProfile,      // size is that of another udp_profile_lidar: the metadata does not match
  BadPacketType,     // header's packet_type is not lidar
  BadCrc,            // CRC-64 footer does not match the contents
  WrongInitId,       // initialization_id differs from the metadata (sensor re-initialised)
  WrongSerial,       // prod_sn differs from the metadata (another sensor)
  ColumnOutOfRange,  // a measurement_id ≥ columns_per_frame
};
const char* packetStatusName(PacketStatus s);  // snake_case, as in counters and JSON

// A validated lidar packet: accessors decode fields on demand, without copying. Valid only while
// the bytes it was parsed from are alive.
class LidarPacketView {
 public:
  const PacketFormat& format() const { return *format_; }
  const std::uint8_t* data() const { return data_; }

  std::uint32_t frameId() const;
  std::uint32_t initId() const;      // 0 for LEGACY
  std::uint64_t serial() const;      // 0 for LEGACY
  std::uint16_t packetType() const;  // 0 for LEGACY
  std::uint8_t alertFlags() const;
  std::uint8_t shotLimiting() const;
  std::uint8_t thermalShutdown() const;

  std::uint64_t columnTimestampNs(int col) const { return load<std::uint64_t>(colBase(col)); }
  std::uint16_t measurementId(int col) const { return load<std::uint16_t>(colBase(col) + 8); }
  std::uint32_t columnStatus(int col) const;
  bool columnValid(int col) const { return (columnStatus(col) & 1u) != 0; }
  std::uint32_t encoderCount(int col) const;   // LEGACY only, else 0
  std::uint16_t columnFrameId(int col) const;  // LEGACY per-column frame id, else frameId()

  // Per pixel; fields the profile lacks read as 0.
  std::uint32_t rangeMm(int col, int px) const;
  std::uint32_t range2Mm(int col, int px) const;
  std::uint16_t signal(int col, int px) const;
  std::uint16_t signal2(int col, int px) const;
  std::uint8_t reflectivity(int col, int px) const;
  std::uint8_t reflectivity2(int col, int px) const;
  std::uint16_t nir(int col, int px) const;

  template <class T>
  static T load(const std::uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
  }

 private:
  friend PacketStatus parseLidarPacket(const PacketFormat&, std::span<const std::uint8_t>,
                                       LidarPacketView&);
  const std::uint8_t* colBase(int col) const { return data_ + format_->columnOffset(col); }
  const std::uint8_t* px(int col, int p) const { return data_ + format_->pixelOffset(col, p); }

  const PacketFormat* format_ = nullptr;
  const std::uint8_t* data_ = nullptr;
};

// Pure: checks size, packet type, CRC, init id, serial and measurement ids, in that order, and
// fills `out` only when the result is Ok. Never reads outside `bytes`.
PacketStatus parseLidarPacket(const PacketFormat& format, std::span<const std::uint8_t> bytes,
                              LidarPacketView& out);

// One pixel's returns in engineering units (mm, photons, 0–255 reflectivity).
struct PixelData {
  std::uint32_t range_mm = 0;  // 0 = no return
  std::uint16_t signal = 0;
  std::uint8_t reflectivity = 0;
  std::uint16_t nir = 0;
  std::uint32_t range2_mm = 0;  // second return (dual profiles)
  std::uint16_t signal2 = 0;
  std::uint8_t reflectivity2 = 0;
};

struct ColumnData {
  std::uint64_t timestamp_ns = 0;
  std::uint16_t measurement_id = 0;
  bool valid = true;
  std::vector<PixelData> pixels;  // [pixels_per_column]
};

// Content of one lidar packet, before encoding or after decoding.
struct LidarPacketColumns {
  std::uint32_t frame_id = 0;       // 16 bits on the wire except with the FUSA header
  std::vector<ColumnData> columns;  // [columns_per_packet]
  // Header fields; the encoder takes init id and serial from the format when these are 0.
  std::uint32_t init_id = 0;
  std::uint64_t serial = 0;
  std::uint8_t alert_flags = 0;
  std::uint8_t shot_limiting = 0;
  std::uint8_t thermal_shutdown = 0;

  // Sizes columns and pixels for the format (values reset to zero).
  void resize(const PacketFormat& format);
};

// Writes a sensor-identical packet (resizing `out` to format.packetSize()). Ranges above what the
// profile can carry are written as no return; the low-bandwidth profiles store range / 8 and
// nir / 16 (truncated) as the sensor does. Throws std::invalid_argument when `in` does not have
// columns_per_packet columns of pixels_per_column pixels or a measurement id is out of range.
void encodeLidarPacket(const PacketFormat& format, const LidarPacketColumns& in,
                       std::vector<std::uint8_t>& out);

// Full decode of a parsed packet (tests, tools; the scan assembler reads the view directly).
void decodeLidarPacket(const LidarPacketView& view, LidarPacketColumns& out);

// One IMU sample in SI units, in the IMU frame.
struct ImuSample {
  std::int64_t receive_time_ns = 0;  // set by the driver from the datagram, not on the wire
  std::uint64_t sys_timestamp_ns = 0;
  std::uint64_t accel_timestamp_ns = 0;
  std::uint64_t gyro_timestamp_ns = 0;
  Eigen::Vector3f accel_mps2 = Eigen::Vector3f::Zero();
  Eigen::Vector3f gyro_radps = Eigen::Vector3f::Zero();
};

constexpr std::size_t kLegacyImuPacketSize = sizeof(wire::LegacyImuPacket);

enum class ImuStatus { Ok, WrongSize, NotFinite };
const char* imuStatusName(ImuStatus s);
// LEGACY IMU profile (48 bytes; g and deg/s on the wire).
ImuStatus parseImuPacket(std::span<const std::uint8_t> bytes, ImuSample& out);
void encodeImuPacket(const ImuSample& in, std::vector<std::uint8_t>& out);

}  // namespace vantage::ouster
