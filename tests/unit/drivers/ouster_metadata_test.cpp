// Metadata parsing: both layouts, defaults, round trip, and a named error for each bad field.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "drivers/ouster/metadata.h"

namespace vantage::ouster {
namespace {

const std::string kRealMeta =
    std::string(VANTAGE_SHARED_DIR) + "/data/ouster/OS-1-64_sensor_config_reduced.json";

nlohmann::json flatDoc() {
  nlohmann::json j;
  j["prod_line"] = "OS-1-32";
  j["prod_sn"] = "992011000121";
  j["build_rev"] = "v2.0.0";
  j["initialization_id"] = 1234;
  j["lidar_mode"] = "512x20";
  j["udp_port_lidar"] = 7000;
  j["beam_altitude_angles"] = std::vector<double>(32, 1.5);
  j["beam_azimuth_angles"] = std::vector<double>(32, -2.0);
  j["data_format"]["pixels_per_column"] = 32;
  j["data_format"]["columns_per_frame"] = 512;
  j["data_format"]["udp_profile_lidar"] = "RNG19_RFL8_SIG16_NIR16";
  return j;
}

void expectErrorField(const std::string& json, const std::string& field) {
  try {
    parseMetadata(json);
    FAIL() << "expected MetadataError on " << field;
  } catch (const MetadataError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

TEST(OusterMetadata, ParsesRealReducedLegacyFile) {
  if (!std::filesystem::exists(kRealMeta)) GTEST_SKIP() << "shared recording absent: " << kRealMeta;
  const Metadata m = loadMetadataFile(kRealMeta);
  EXPECT_EQ(m.pixels_per_column, 64);
  EXPECT_EQ(m.columns_per_frame, 1024);
  EXPECT_DOUBLE_EQ(m.frame_rate_hz, 10.0);
  EXPECT_EQ(m.udp_profile_lidar, Profile::Legacy);
  EXPECT_DOUBLE_EQ(m.beam_altitude_angles.front(), 16.46);
  EXPECT_DOUBLE_EQ(m.beam_azimuth_angles.back(), -3.17);
  // Omitted fields take Ouster's defaults.
  EXPECT_DOUBLE_EQ(m.lidar_origin_to_beam_origin_mm, 12.163);
  EXPECT_DOUBLE_EQ(m.lidar_to_sensor_transform(2, 3), 36.18);
  EXPECT_DOUBLE_EQ(m.lidar_to_sensor_transform(0, 0), -1.0);
  EXPECT_EQ(m.pixel_shift_by_row[0], 18);
  EXPECT_EQ(m.pixel_shift_by_row[3], 0);
  EXPECT_EQ(m.column_window[1], 1023);
  EXPECT_FALSE(m.footerHasCrc());
}

TEST(OusterMetadata, ParsesFlatLayoutFields) {
  const Metadata m = parseMetadata(flatDoc().dump());
  EXPECT_EQ(m.prod_line, "OS-1-32");
  EXPECT_EQ(m.serialNumber(), 992011000121ull);
  EXPECT_EQ(m.init_id, 1234u);
  EXPECT_EQ(m.columns_per_frame, 512);
  EXPECT_DOUBLE_EQ(m.frame_rate_hz, 20.0);
  EXPECT_EQ(m.udp_port_lidar, 7000);
  EXPECT_EQ(m.udp_port_imu, 7503);
  EXPECT_EQ(m.udp_profile_lidar, Profile::Rng19Rfl8Sig16Nir16);
  EXPECT_DOUBLE_EQ(m.lidar_origin_to_beam_origin_mm, 15.806);  // OS-1 default
  EXPECT_DOUBLE_EQ(m.beam_to_lidar_transform(0, 3), 15.806);
  EXPECT_EQ(m.firmwareMajor(), 2);
  EXPECT_FALSE(m.footerHasCrc());  // FW 2 footers are reserved
}

TEST(OusterMetadata, ParsesNestedLayoutAndHeaderType) {
  nlohmann::json j;
  j["sensor_info"]["prod_line"] = "OS-0-128";
  j["sensor_info"]["build_rev"] = "v3.2.0";
  j["config_params"]["lidar_mode"] = "1024x10";
  j["config_params"]["udp_profile_lidar"] = "RNG15_RFL8_NIR8_DUAL";
  j["lidar_data_format"]["pixels_per_column"] = 4;
  j["lidar_data_format"]["header_type"] = "FUSA";
  j["lidar_data_format"]["column_window"] = {100, 900};
  j["lidar_data_format"]["pixel_shift_by_row"] = {12, 4, -4, -12};
  j["beam_intrinsics"]["beam_altitude_angles"] = {1, 2, 3, 4};
  j["beam_intrinsics"]["beam_azimuth_angles"] = {4, 1, -1, -4};
  const Metadata m = parseMetadata(j.dump());
  EXPECT_EQ(m.udp_profile_lidar, Profile::Rng15Rfl8Nir8Dual);
  EXPECT_EQ(m.header_type, HeaderType::Fusa);
  EXPECT_EQ(m.pixel_shift_by_row[3], -12);
  EXPECT_EQ(m.columnsInWindow(), 801);
  EXPECT_TRUE(m.columnInWindow(100));
  EXPECT_FALSE(m.columnInWindow(901));
  EXPECT_DOUBLE_EQ(m.lidar_origin_to_beam_origin_mm, 27.67);
  EXPECT_FALSE(m.footerHasCrc());  // FUSA header carries no CRC
}

TEST(OusterMetadata, FusaProfileImpliesFusaHeader) {
  nlohmann::json j = flatDoc();
  j["data_format"]["udp_profile_lidar"] = "FUSA_RNG15_RFL8_NIR8_DUAL";
  EXPECT_EQ(parseMetadata(j.dump()).header_type, HeaderType::Fusa);
}

TEST(OusterMetadata, ToJsonRoundTripsEveryField) {
  Metadata m = makeOs1_128(2048, 10, Profile::Rng19Rfl8Sig16Nir16Dual);
  m.udp_dest = "10.0.0.2";
  m.column_window[0] = 1500;
  m.column_window[1] = 300;  // wrapping window
  m.lidar_to_sensor_transform(0, 3) = 0.123456789012345;
  const Metadata r = parseMetadata(toJson(m));
  EXPECT_EQ(r.prod_line, m.prod_line);
  EXPECT_EQ(r.serial, m.serial);
  EXPECT_EQ(r.firmware, m.firmware);
  EXPECT_EQ(r.image_rev, m.image_rev);
  EXPECT_EQ(r.prod_pn, m.prod_pn);
  EXPECT_EQ(r.init_id, m.init_id);
  EXPECT_EQ(r.lidar_mode, m.lidar_mode);
  EXPECT_EQ(r.columns_per_frame, m.columns_per_frame);
  EXPECT_EQ(r.pixels_per_column, m.pixels_per_column);
  EXPECT_EQ(r.columns_per_packet, m.columns_per_packet);
  EXPECT_EQ(r.column_window[0], 1500);
  EXPECT_EQ(r.column_window[1], 300);
  EXPECT_EQ(r.columnsInWindow(), 2048 - 1500 + 301);
  EXPECT_EQ(r.frame_rate_hz, m.frame_rate_hz);
  EXPECT_EQ(r.udp_profile_lidar, m.udp_profile_lidar);
  EXPECT_EQ(r.udp_profile_imu, m.udp_profile_imu);
  EXPECT_EQ(r.header_type, m.header_type);
  EXPECT_EQ(r.pixel_shift_by_row, m.pixel_shift_by_row);
  EXPECT_EQ(r.udp_port_lidar, m.udp_port_lidar);
  EXPECT_EQ(r.udp_port_imu, m.udp_port_imu);
  EXPECT_EQ(r.udp_dest, m.udp_dest);
  EXPECT_EQ(r.beam_altitude_angles, m.beam_altitude_angles);
  EXPECT_EQ(r.beam_azimuth_angles, m.beam_azimuth_angles);
  EXPECT_EQ(r.lidar_origin_to_beam_origin_mm, m.lidar_origin_to_beam_origin_mm);
  EXPECT_EQ(r.beam_to_lidar_transform, m.beam_to_lidar_transform);
  EXPECT_EQ(r.lidar_to_sensor_transform, m.lidar_to_sensor_transform);
  EXPECT_EQ(r.imu_to_sensor_transform, m.imu_to_sensor_transform);
}

TEST(OusterMetadata, MakeOs1_128IsRealistic) {
  const Metadata m = makeOs1_128(1024, 10, Profile::Rng19Rfl8Sig16Nir16);
  EXPECT_EQ(validate(m), "");
  EXPECT_EQ(m.pixels_per_column, 128);
  EXPECT_NEAR(m.beam_altitude_angles.front() - m.beam_altitude_angles.back(), 42.9, 1e-9);
  EXPECT_DOUBLE_EQ(m.lidar_origin_to_beam_origin_mm, 15.806);
  EXPECT_EQ(m.pixel_shift_by_row[0], 12);  // 4.2° at 1024 columns
  EXPECT_EQ(m.pixel_shift_by_row[3], -12);
  EXPECT_TRUE(m.footerHasCrc());
  EXPECT_EQ(makeOs1_128(512, 20, Profile::Legacy).pixel_shift_by_row[1], 2);
  EXPECT_THROW(makeOs1_128(2048, 20, Profile::Legacy), MetadataError);
  EXPECT_THROW(makeOs1_128(1000, 10, Profile::Legacy), MetadataError);
  EXPECT_EQ(makeOs1_128(1024, 10, Profile::FusaRng15Rfl8Nir8Dual).header_type, HeaderType::Fusa);
}

TEST(OusterMetadata, RejectsInvalidJson) { expectErrorField("{not json", "$"); }

TEST(OusterMetadata, NamesMissingBeamAngles) {
  nlohmann::json j = flatDoc();
  j.erase("beam_altitude_angles");
  expectErrorField(j.dump(), "beam_altitude_angles");
  nlohmann::json n;
  n["config_params"]["lidar_mode"] = "1024x10";
  n["beam_intrinsics"]["beam_altitude_angles"] = {1.0};
  expectErrorField(n.dump(), "beam_intrinsics.beam_azimuth_angles");
}

TEST(OusterMetadata, NamesMissingLidarMode) {
  nlohmann::json j = flatDoc();
  j.erase("lidar_mode");
  j["data_format"].erase("columns_per_frame");
  expectErrorField(j.dump(), "lidar_mode");
}

TEST(OusterMetadata, NamesBadFields) {
  nlohmann::json j = flatDoc();
  j["lidar_mode"] = "fast";
  expectErrorField(j.dump(), "lidar_mode");
  j = flatDoc();
  j["data_format"]["columns_per_frame"] = 1024;  // contradicts 512x20
  expectErrorField(j.dump(), "data_format.columns_per_frame");
  j = flatDoc();
  j["beam_azimuth_angles"] = std::vector<double>(31, 0.0);
  expectErrorField(j.dump(), "beam_azimuth_angles");
  j = flatDoc();
  j["beam_altitude_angles"][3] = "up";
  expectErrorField(j.dump(), "beam_altitude_angles[3]");
  j = flatDoc();
  j["data_format"]["udp_profile_lidar"] = "RNG99";
  expectErrorField(j.dump(), "data_format.udp_profile_lidar");
  j = flatDoc();
  j["lidar_to_sensor_transform"] = {1, 0, 0};
  expectErrorField(j.dump(), "lidar_to_sensor_transform");
  j = flatDoc();
  j["data_format"]["column_window"] = {0, 512};
  expectErrorField(j.dump(), "data_format.column_window[1]");
  j = flatDoc();
  j["udp_port_lidar"] = 70000;
  expectErrorField(j.dump(), "udp_port_lidar");
  j = flatDoc();
  j["data_format"]["pixel_shift_by_row"] = {1, 2};
  expectErrorField(j.dump(), "data_format.pixel_shift_by_row");
}

TEST(OusterMetadata, ProfileNamesRoundTrip) {
  for (Profile p : allProfiles()) EXPECT_EQ(profileFromName(profileName(p)), p);
  EXPECT_FALSE(profileFromName("LEGACY2").has_value());
  EXPECT_TRUE(isDualReturn(Profile::FusaRng15Rfl8Nir8Dual));
  EXPECT_FALSE(isDualReturn(Profile::Rng15Rfl8Nir8));
}

}  // namespace
}  // namespace vantage::ouster
