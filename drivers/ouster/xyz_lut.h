// Range → XYZ for an Ouster sensor, as Ouster's "Lidar Range to XYZ" documentation defines it:
// per pixel (row, measurement id) a unit direction and an offset so that S_p = offset + r · dir.
#pragma once

#include <vector>

#include "core/geometry/types.h"
#include "drivers/ouster/metadata.h"

namespace vantage::ouster {

// For beam i at measurement id m of a W-column frame (angles from the metadata):
//   θ_e = 2π (1 − m / W)                encoder angle
//   θ_a = −2π · beam_azimuth_angles[i] / 360
//   φ   =  2π · beam_altitude_angles[i] / 360
//   n   = √(B(0,3)² + B(2,3)²)          B = beam_to_lidar_transform (mm)
//   L_d = (cos(θ_e+θ_a) cos φ, sin(θ_e+θ_a) cos φ, sin φ)
//   L_o = (B(0,3) cos θ_e, B(0,3) sin θ_e, B(2,3)) − n · L_d
//   L_p = L_o + r · L_d,  S_p = lidar_to_sensor_transform · L_p
// Directions and offsets are stored already in the sensor frame, offsets in metres.
class XyzLut {
 public:
  explicit XyzLut(const Metadata& m);

  int rows() const { return rows_; }
  int columns() const { return columns_; }

  // Unit direction of pixel (row, measurement_id) in the sensor frame.
  const Vec3f& direction(int row, int measurement_id) const {
    return direction_[static_cast<std::size_t>(row) * columns_ + measurement_id];
  }
  // Point of zero range for that pixel, in the sensor frame, metres.
  const Vec3f& offset(int row, int measurement_id) const {
    return offset_[static_cast<std::size_t>(row) * columns_ + measurement_id];
  }
  // S_p for a range in metres (range 0 gives the offset; callers mark no-returns themselves).
  Vec3f pointAt(int row, int measurement_id, float range_m) const {
    const std::size_t i = static_cast<std::size_t>(row) * columns_ + measurement_id;
    return offset_[i] + range_m * direction_[i];
  }

  // Row-major [rows * columns] tables, the same indexing as LidarScan.
  const std::vector<Vec3f>& directions() const { return direction_; }
  const std::vector<Vec3f>& offsets() const { return offset_; }

 private:
  int rows_ = 0;
  int columns_ = 0;
  std::vector<Vec3f> direction_;
  std::vector<Vec3f> offset_;
};

}  // namespace vantage::ouster
