// XYZ lookup table from Ouster metadata (see xyz_lut.h for the equations).
#include "drivers/ouster/xyz_lut.h"

#include <cmath>

namespace vantage::ouster {

XyzLut::XyzLut(const Metadata& m) : rows_(m.pixels_per_column), columns_(m.columns_per_frame) {
  const std::string problem = validate(m);
  if (!problem.empty()) {
    const auto colon = problem.find(':');
    throw MetadataError(problem.substr(0, colon), problem.substr(colon + 2));
  }
  const std::size_t n = static_cast<std::size_t>(rows_) * columns_;
  direction_.resize(n);
  offset_.resize(n);

  const double bx_mm = m.beam_to_lidar_transform(0, 3);
  const double bz_mm = m.beam_to_lidar_transform(2, 3);
  const double n_mm = std::sqrt(bx_mm * bx_mm + bz_mm * bz_mm);
  const Eigen::Matrix3d R = m.lidar_to_sensor_transform.topLeftCorner<3, 3>();
  const Vec3 t_mm = m.lidar_to_sensor_transform.topRightCorner<3, 1>();

  for (int row = 0; row < rows_; ++row) {
    const double theta_a = -2.0 * kPi * m.beam_azimuth_angles[row] / 360.0;
    const double phi = 2.0 * kPi * m.beam_altitude_angles[row] / 360.0;
    const double cos_phi = std::cos(phi), sin_phi = std::sin(phi);
    for (int col = 0; col < columns_; ++col) {
      const double theta_e = 2.0 * kPi * (1.0 - static_cast<double>(col) / columns_);
      const Vec3 L_d(std::cos(theta_e + theta_a) * cos_phi, std::sin(theta_e + theta_a) * cos_phi,
                     sin_phi);
      const Vec3 L_o_mm =
          Vec3(bx_mm * std::cos(theta_e), bx_mm * std::sin(theta_e), bz_mm) - n_mm * L_d;
      const std::size_t i = static_cast<std::size_t>(row) * columns_ + col;
      direction_[i] = (R * L_d).cast<float>();
      offset_[i] = ((R * L_o_mm + t_mm) * 1e-3).cast<float>();
    }
  }
}

}  // namespace vantage::ouster
