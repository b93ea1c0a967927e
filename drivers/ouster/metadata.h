// Ouster sensor metadata: the JSON a sensor serves (flat legacy layout of FW ≤ 2.1, or the nested
// layout of current firmware), parsed into one struct that the packet format and XYZ table use.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace vantage::ouster {

// udp_profile_lidar: the pixel layout of a lidar packet (Ouster "Lidar Data Packet Format").
enum class Profile {
  Legacy,                   // LEGACY: 12-byte pixels, per-column header + status word
  Rng19Rfl8Sig16Nir16,      // RNG19_RFL8_SIG16_NIR16: single return, 12-byte pixels
  Rng19Rfl8Sig16Nir16Dual,  // RNG19_RFL8_SIG16_NIR16_DUAL: two returns, 16-byte pixels
  Rng15Rfl8Nir8,            // RNG15_RFL8_NIR8: low bandwidth, 4-byte pixels, range in 8 mm
  Rng15Rfl8Nir8Dual,        // RNG15_RFL8_NIR8_DUAL: low bandwidth, two returns, 8-byte pixels
  FusaRng15Rfl8Nir8Dual,    // FUSA_RNG15_RFL8_NIR8_DUAL: as above with the FUSA packet header
  FiveWordPixel,            // FIVE_WORD_PIXEL: two returns, 20-byte pixels
};

// header_type: layout of the 32-byte packet header of non-legacy profiles (FW 3.2 names it;
// before, FUSA profiles implied the FUSA header and every other profile the standard one).
enum class HeaderType { Standard, Fusa };

const char* profileName(Profile p);  // Ouster's string, e.g. "LEGACY"
std::optional<Profile> profileFromName(std::string_view name);
const char* headerTypeName(HeaderType h);  // "STANDARD" | "FUSA"
std::optional<HeaderType> headerTypeFromName(std::string_view name);
bool isDualReturn(Profile p);
// Every profile, for tests and tools that iterate them.
const std::vector<Profile>& allProfiles();

// A metadata document that cannot be used. field() is the JSON path of the offending field,
// e.g. "beam_intrinsics.beam_altitude_angles".
class MetadataError : public std::runtime_error {
 public:
  MetadataError(std::string field, const std::string& what)
      : std::runtime_error("ouster metadata: " + field + ": " + what), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

using Mat4 = Eigen::Matrix4d;

// Everything vantage needs from a sensor's metadata. Transforms are 4x4 homogeneous with their
// translation in millimetres, exactly as Ouster publishes them. Defaults (documented by Ouster's
// SDK for fields older firmware omits) are applied by parseMetadata where a field is missing.
struct Metadata {
  // sensor_info
  std::string prod_line;  // e.g. "OS-1-128"; "" when the document does not say
  std::string serial;     // prod_sn, decimal digits; "" = unknown (not checked in packets)
  std::string firmware;   // build_rev, e.g. "v2.3.0"; "" = unknown
  std::string image_rev;  // e.g. "ousteros-image-prod-aries-v2.3.0+..."
  std::string prod_pn;
  std::uint32_t init_id = 0;  // initialization_id (24 bits); 0 = unknown (not checked)

  // config_params / lidar_data_format
  std::string lidar_mode = "1024x10";  // "<columns>x<rate>"
  int columns_per_frame = 1024;
  int pixels_per_column = 64;
  int columns_per_packet = 16;
  int column_window[2] = {0, 1023};  // first and last measurement id the sensor sends (inclusive)
  double frame_rate_hz = 10.0;       // fps; from lidar_mode when absent
  Profile udp_profile_lidar = Profile::Legacy;
  std::string udp_profile_imu = "LEGACY";
  HeaderType header_type = HeaderType::Standard;
  std::vector<int> pixel_shift_by_row;  // [pixels_per_column] columns to shift when destaggering
  int udp_port_lidar = 7502;
  int udp_port_imu = 7503;
  std::string udp_dest;  // "" = unknown

  // beam_intrinsics / lidar_intrinsics / imu_intrinsics
  std::vector<double> beam_altitude_angles;  // [pixels_per_column] deg, + up
  std::vector<double> beam_azimuth_angles;   // [pixels_per_column] deg, offset from encoder
  double lidar_origin_to_beam_origin_mm = 12.163;
  Mat4 beam_to_lidar_transform = Mat4::Identity();    // translation (0,3) = origin offset, mm
  Mat4 lidar_to_sensor_transform = Mat4::Identity();  // lidar frame → sensor frame, mm
  Mat4 imu_to_sensor_transform = Mat4::Identity();    // imu frame → sensor frame, mm

  // Serial number as the 40-bit integer packet headers carry; 0 when unknown or not numeric.
  std::uint64_t serialNumber() const;
  // Firmware major version from build_rev (or image_rev); -1 when unknown.
  int firmwareMajor() const;
  // Whether the last 8 bytes of a lidar packet hold a CRC-64 of the rest: non-legacy profiles
  // with the standard header from FW 3.0 on (or unknown firmware, i.e. current sensors).
  bool footerHasCrc() const;
  // Number of columns the sensor sends per frame: the column window, wrapped if it wraps.
  int columnsInWindow() const;
  bool columnInWindow(int measurement_id) const;
};

// Ouster SDK defaults, used where a document omits a field and by makeOs1_128.
double defaultLidarOriginToBeamOriginMm(const std::string& prod_line);
Mat4 defaultLidarToSensorTransform();  // rotation of 180° about z, 36.18 mm up
Mat4 defaultImuToSensorTransform();    // (6.253, -11.775, 7.645) mm
std::vector<int> defaultPixelShiftByRow(int columns_per_frame, int pixels_per_column);

// Parses a metadata document in either layout. Throws MetadataError naming the field that is
// missing, has the wrong type or an impossible value. Required: beam_altitude_angles,
// beam_azimuth_angles and one of lidar_mode / columns_per_frame. Everything else has the
// documented default: pixels_per_column = number of beam angles, columns_per_packet = 16,
// column_window = whole frame, fps from lidar_mode, profile LEGACY, header STANDARD (FUSA for
// the FUSA profile), pixel_shift_by_row = Ouster's gen-1 pattern, origin offset by prod_line
// (OS-0 27.67, OS-1 15.806, OS-2 13.762, else 12.163 mm), beam_to_lidar = translation of that
// offset along x, lidar_to_sensor and imu_to_sensor = defaults above, ports 7502 / 7503.
Metadata parseMetadata(const std::string& json);
Metadata loadMetadataFile(const std::string& path);  // MetadataError on an unreadable file

// The current nested layout (sensor_info, config_params, lidar_data_format, beam_intrinsics,
// lidar_intrinsics, imu_intrinsics); parseMetadata(toJson(m)) reproduces m.
std::string toJson(const Metadata& m);

// Checks the cross-field invariants parseMetadata guarantees; "" when consistent, else a message
// naming the bad field. Use it on hand-built metadata.
std::string validate(const Metadata& m);

// A realistic OS-1-128 (Rev C/D class) as its firmware describes itself: 128 beams spread
// over +21° … −21.9°, azimuth offsets in a ±4.2° / ±1.4° four-column pattern, 15.806 mm
// lidar-origin-to-beam-origin, lidar_to_sensor = 180° about z with 36.18 mm up, pixel shifts
// matching the azimuth offsets. columns_per_frame ∈ {512, 1024, 2048}, frame_rate_hz ∈ {10, 20}
// (2048 only at 10 Hz). Throws MetadataError on any other combination.
Metadata makeOs1_128(int columns_per_frame, int frame_rate_hz, Profile profile);

}  // namespace vantage::ouster
