// Body box against occupied cells with libccd (see footprint.h).
#include "core/planning/footprint.h"

#include <ccd/ccd.h>

#include <algorithm>
#include <cmath>

namespace vantage::planning {
namespace {

// An oriented box (yaw only) and an axis-aligned cube, as libccd support functions.
struct OrientedBox {
  Vec3 c;
  double yaw;
  Vec3 half;
};
struct Cube {
  Vec3 c;
  double half;
};

void supportBox(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto* b = static_cast<const OrientedBox*>(obj);
  const double cy = std::cos(b->yaw), sy = std::sin(b->yaw);
  // Direction in the box frame.
  const double lx = cy * dir->v[0] + sy * dir->v[1];
  const double ly = -sy * dir->v[0] + cy * dir->v[1];
  const double px = (lx >= 0 ? 1 : -1) * b->half.x();
  const double py = (ly >= 0 ? 1 : -1) * b->half.y();
  const double pz = (dir->v[2] >= 0 ? 1 : -1) * b->half.z();
  out->v[0] = b->c.x() + cy * px - sy * py;
  out->v[1] = b->c.y() + sy * px + cy * py;
  out->v[2] = b->c.z() + pz;
}

void supportCube(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto* q = static_cast<const Cube*>(obj);
  for (int a = 0; a < 3; ++a) out->v[a] = q->c[a] + (dir->v[a] >= 0 ? q->half : -q->half);
}

}  // namespace

BodyBox BodyBox::of(const RobotProfile& r, double obstacle_min_height_m) {
  return BodyBox{r.length_m, r.width_m, std::max(r.ground_clearance_m, obstacle_min_height_m),
                 r.height_m};
}

std::optional<mapping::CellKey> bodyHitsOccupied(const mapping::OccupancyMap& map,
                                                 const Pose2& pose, const BodyBox& body,
                                                 double margin_m, double floor_z_m) {
  const OrientedBox box{Vec3(pose.x, pose.y, floor_z_m + 0.5 * (body.z_min_m + body.z_max_m)),
                        pose.yaw,
                        Vec3(0.5 * body.length_m + margin_m, 0.5 * body.width_m + margin_m,
                             0.5 * (body.z_max_m - body.z_min_m))};
  // Candidate cells: the box's axis-aligned bounds.
  const double cy = std::abs(std::cos(pose.yaw)), sy = std::abs(std::sin(pose.yaw));
  const double ex = cy * box.half.x() + sy * box.half.y();
  const double ey = sy * box.half.x() + cy * box.half.y();
  const double res = map.resolution();
  const mapping::CellKey lo =
      map.keyOf(Vec3(pose.x - ex, pose.y - ey, box.c.z() - box.half.z() + 1e-6));
  const mapping::CellKey hi =
      map.keyOf(Vec3(pose.x + ex, pose.y + ey, box.c.z() + box.half.z() - 1e-6));
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = supportBox;
  ccd.support2 = supportCube;
  ccd.max_iterations = 100;
  ccd.epa_tolerance = 1e-6;
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const mapping::CellKey k(x, y, z);
        if (map.state(k) != mapping::Occupancy::Occupied) continue;
        const Cube cube{map.centerOf(k), 0.5 * res};
        if (ccdGJKIntersect(&box, &cube, &ccd)) return k;
      }
    }
  }
  return std::nullopt;
}

std::optional<Vec3> footprintHitsLow(const mapping::LowObstacleSet& low, const Pose2& pose,
                                     const BodyBox& body, double margin_m) {
  if (low.empty()) return std::nullopt;
  const double hx = 0.5 * body.length_m + margin_m, hy = 0.5 * body.width_m + margin_m;
  if (hx <= 0.0 || hy <= 0.0) return std::nullopt;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double ac = std::abs(c), as = std::abs(s);
  const double ex = ac * hx + as * hy, ey = as * hx + ac * hy;
  const double res = low.resolution(), h = 0.5 * res;
  const mapping::ColumnKey lo = low.columnOf(Vec2(pose.x - ex, pose.y - ey));
  const mapping::ColumnKey hi = low.columnOf(Vec2(pose.x + ex, pose.y + ey));
  for (int y = lo.y; y <= hi.y; ++y) {
    for (int x = lo.x; x <= hi.x; ++x) {
      if (!low.blocked(x, y)) continue;
      // Separating axes of an oriented rectangle and an axis-aligned square: the world axes
      // (the candidate range already covers them) and the body's two axes.
      const Vec2 q = low.centerOf({x, y});
      const double dx = q.x() - pose.x, dy = q.y() - pose.y;
      const double along = c * dx + s * dy, across = -s * dx + c * dy;
      const double sq = (ac + as) * h;  // the square's half extent along either body axis
      if (std::abs(along) > hx + sq || std::abs(across) > hy + sq) continue;
      if (std::abs(dx) > ex + h || std::abs(dy) > ey + h) continue;
      return Vec3(q.x(), q.y(), low.floorZ());
    }
  }
  return std::nullopt;
}

}  // namespace vantage::planning
