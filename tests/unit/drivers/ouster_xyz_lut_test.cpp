// XYZ table against Ouster's documented equations, on hand-checked geometry.
#include <gtest/gtest.h>

#include "drivers/ouster/xyz_lut.h"

namespace vantage::ouster {
namespace {

Metadata flatBeams(int rows, int cols) {
  Metadata m = makeOs1_128(cols, 10, Profile::Legacy);
  m.pixels_per_column = rows;
  m.beam_altitude_angles.assign(rows, 0.0);
  m.beam_azimuth_angles.assign(rows, 0.0);
  m.pixel_shift_by_row.assign(rows, 0);
  return m;
}

TEST(OusterXyzLut, MeasurementZeroLooksAlongMinusXOfTheSensorFrame) {
  const XyzLut lut(flatBeams(4, 1024));
  // θ_e = 2π: lidar +x, which the default lidar_to_sensor (180° about z) turns into sensor −x;
  // the beam-origin offset cancels along the beam, leaving the 36.18 mm lidar height.
  const Vec3f p = lut.pointAt(0, 0, 10.0f);
  EXPECT_NEAR(p.x(), -10.0f, 1e-5);
  EXPECT_NEAR(p.y(), 0.0f, 1e-5);
  EXPECT_NEAR(p.z(), 0.03618f, 1e-6);
  // A quarter turn later (θ_e = 3π/2): lidar −y → sensor +y.
  const Vec3f q = lut.pointAt(0, 256, 10.0f);
  EXPECT_NEAR(q.x(), 0.0f, 1e-5);
  EXPECT_NEAR(q.y(), 10.0f, 1e-5);
}

TEST(OusterXyzLut, DirectionsAreUnitAndAltitudeIsRespected) {
  Metadata m = flatBeams(2, 512);
  m.beam_altitude_angles = {30.0, -10.0};
  m.beam_azimuth_angles = {3.0, -3.0};
  const XyzLut lut(m);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 512; c += 37) {
      EXPECT_NEAR(lut.direction(r, c).norm(), 1.0f, 1e-6);
      const float el = std::asin(lut.direction(r, c).z()) * 180.0f / static_cast<float>(kPi);
      EXPECT_NEAR(el, m.beam_altitude_angles[r], 1e-4);
    }
  }
}

TEST(OusterXyzLut, RangeIsMeasuredFromTheLidarOriginAlongTheBeam) {
  // Ouster: L_p = (r − n)·d + beam_origin, so the beam origin sits n mm from the lidar origin
  // and a return at range r is r − n from the beam origin.
  Metadata m = flatBeams(1, 1024);
  m.beam_altitude_angles = {12.0};
  m.beam_azimuth_angles = {-2.5};
  m.lidar_to_sensor_transform = Mat4::Identity();
  m.beam_to_lidar_transform(0, 3) = 15.806;
  m.beam_to_lidar_transform(2, 3) = 3.0;
  const XyzLut lut(m);
  const double n_m = std::hypot(15.806, 3.0) * 1e-3;
  for (int c : {0, 100, 511, 1023}) {
    const double theta_e = 2.0 * kPi * (1.0 - c / 1024.0);
    const Vec3 origin(15.806e-3 * std::cos(theta_e), 15.806e-3 * std::sin(theta_e), 3.0e-3);
    const Vec3 p = lut.pointAt(0, c, 7.5f).cast<double>();
    EXPECT_NEAR((p - origin).norm(), 7.5 - n_m, 1e-5) << c;
    // Horizontal direction: encoder angle plus the (negated) azimuth offset.
    const double az = std::atan2(p.y() - origin.y(), p.x() - origin.x());
    EXPECT_NEAR(wrapAngle(az - (theta_e - 2.5 * kPi / 180.0 * -1.0)), 0.0, 1e-5);
  }
}

TEST(OusterXyzLut, AppliesLidarToSensorTranslationInMillimetres) {
  Metadata m = flatBeams(1, 512);
  m.lidar_to_sensor_transform = Mat4::Identity();
  m.lidar_to_sensor_transform(0, 3) = 100.0;
  m.lidar_to_sensor_transform(2, 3) = -50.0;
  m.beam_to_lidar_transform = Mat4::Identity();
  const XyzLut lut(m);
  const Vec3f p = lut.pointAt(0, 0, 1.0f);
  EXPECT_NEAR(p.x(), 1.1f, 1e-6);
  EXPECT_NEAR(p.z(), -0.05f, 1e-6);
}

TEST(OusterXyzLut, RejectsInconsistentMetadata) {
  Metadata m = flatBeams(4, 1024);
  m.beam_azimuth_angles.pop_back();
  EXPECT_THROW(XyzLut{m}, MetadataError);
}

}  // namespace
}  // namespace vantage::ouster
