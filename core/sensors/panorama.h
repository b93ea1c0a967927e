// The panoramic camera model of §IV-A, Eq. 1-2: a 360° image of width W_img whose column
// encodes azimuth and whose row encodes elevation through f_y and y_0.
//   I_x = W_img (−atan2(Y, X) + π) / 2π
//   I_y = f_y · g(−Z / √(X² + Y²)) + y_0
// with g = identity in the paper's cylindrical form (Eq. 2 exactly), or g = atan for an
// equirectangular image (rows linear in elevation), which is what a Spot CAM 360° × 165°
// stitched panorama is. X, Y, Z are in the camera frame C (x forward, y left, z up).
#pragma once

#include <cmath>
#include <optional>
#include <string>

#include "core/common/config_fields.h"
#include "core/geometry/types.h"

namespace vantage {

struct PanoramaModel {
  int width = 1920;       // W_img, px
  int height = 880;       // px
  double f_y = 0.0;       // px per unit of g(·); 0 = derived from vfov_deg and height
  double y_0 = -1.0;      // principal row, px; < 0 = height / 2
  double vfov_deg = 165;  // vertical field of view used to derive f_y
  std::string vertical = "equirectangular";  // "equirectangular" | "cylindrical" (Eq. 2)

  template <class V>
  void visit(V& v) {
    v.field("width_px", width, "image width W_img", cfg::Range{16, 16384}, "px");
    v.field("height_px", height, "image height", cfg::Range{8, 8192}, "px");
    v.field("f_y_px", f_y, "vertical focal length f_y (0 = from vfov_deg)", cfg::Range{0, 1e5},
            "px");
    v.field("y_0_px", y_0, "principal row y_0 (< 0 = centre)", cfg::Range{-1, 8192}, "px");
    v.field("vfov_deg", vfov_deg, "vertical field of view", cfg::Range{10, 179}, "deg");
    v.field("vertical", vertical, "vertical projection",
            cfg::Choices{"equirectangular", "cylindrical"});
  }

  bool cylindrical() const { return vertical == "cylindrical"; }
  double fy() const {
    if (f_y > 0) return f_y;
    const double half = 0.5 * vfov_deg * kPi / 180.0;
    return 0.5 * height / (cylindrical() ? std::tan(half) : half);
  }
  double y0() const { return y_0 >= 0 ? y_0 : 0.5 * height; }

  // Eq. 1-2. Returns nullopt for points on the vertical axis or outside the image rows.
  std::optional<Vec2> project(const Vec3& C_p) const {
    const double rho = std::hypot(C_p.x(), C_p.y());
    if (rho < 1e-9) return std::nullopt;
    const double ix = width * (-std::atan2(C_p.y(), C_p.x()) + kPi) / (2.0 * kPi);
    const double t = -C_p.z() / rho;
    const double iy = fy() * (cylindrical() ? t : std::atan(t)) + y0();
    if (iy < 0.0 || iy >= height) return std::nullopt;
    return Vec2(ix >= width ? ix - width : ix, iy);
  }

  // Unit ray in C through pixel coordinates (ix, iy) — the inverse of project().
  Vec3 ray(double ix, double iy) const {
    const double az = kPi - 2.0 * kPi * ix / width;  // = atan2(Y, X)
    const double t = (iy - y0()) / fy();
    const double tan_el = -(cylindrical() ? t : std::tan(t));  // Z / rho
    Vec3 d(std::cos(az), std::sin(az), tan_el);
    return d.normalized();
  }
};

}  // namespace vantage
