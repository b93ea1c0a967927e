// The robot's body against the map: the oriented body box (plus a margin) tested against the
// occupied cells of an occupancy map with libccd's GJK. The safety task uses it on the newest
// scan's map; the SAESM's backward path check shares the same body geometry.
#pragma once

#include <optional>

#include "core/geometry/types.h"
#include "core/mapping/low_obstacles.h"
#include "core/mapping/occupancy_map.h"
#include "core/robot/profile.h"

namespace vantage::planning {

struct BodyBox {
  double length_m = 1.0;  // along x of B
  double width_m = 0.6;   // along y of B
  double z_min_m = 0.1;   // lowest body point above the floor that an obstacle can touch
  double z_max_m = 0.7;
  static BodyBox of(const RobotProfile& r, double obstacle_min_height_m);
};

// The first occupied cell (by key order of the scan) that intersects the body box at `pose`
// inflated by `margin_m` on every side (floor at floor_z_m), or nullopt when none does.
std::optional<mapping::CellKey> bodyHitsOccupied(const mapping::OccupancyMap& map,
                                                 const Pose2& pose, const BodyBox& body,
                                                 double margin_m, double floor_z_m = 0.0);

// The first blocked low-obstacle column (see mapping::LowObstacleSet) under the body's
// footprint at `pose` inflated by `margin_m`, as the column's centre at its floor; nullopt when
// none is. Low obstacles touch every body that clears the floor by less than their height.
std::optional<Vec3> footprintHitsLow(const mapping::LowObstacleSet& low, const Pose2& pose,
                                     const BodyBox& body, double margin_m);

}  // namespace vantage::planning
