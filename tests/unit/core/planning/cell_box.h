// Test helper: the occupancy-map changes that set every 0.1 m cell of a box to one state.
#pragma once

#include <cmath>
#include <vector>

#include "core/mapping/occupancy_map.h"
#include "core/planning/planning_grid.h"

namespace vantage::planning::test {

// Changes that set every cell (of edge `res`) of the box [lo, hi) to `s`, from Unknown.
inline std::vector<mapping::CellChange> cellBox(const Vec3& lo, const Vec3& hi,
                                                mapping::Occupancy s, double res = 0.1) {
  std::vector<mapping::CellChange> out;
  for (int z = static_cast<int>(std::floor(lo.z() / res));
       z < static_cast<int>(std::ceil(hi.z() / res - 1e-9)); ++z) {
    for (int y = static_cast<int>(std::floor(lo.y() / res));
         y < static_cast<int>(std::ceil(hi.y() / res - 1e-9)); ++y) {
      for (int x = static_cast<int>(std::floor(lo.x() / res));
           x < static_cast<int>(std::ceil(hi.x() / res - 1e-9)); ++x) {
        out.push_back({mapping::CellKey(x, y, z), mapping::Occupancy::Unknown, s});
      }
    }
  }
  return out;
}

// Sets every cell of the box [lo, hi) of grid g to `s`, whatever it was.
inline void setBox(PlanningGrid& g, const Vec3& lo, const Vec3& hi, mapping::Occupancy s,
                   double res = 0.1) {
  for (mapping::CellChange c : cellBox(lo, hi, s, res)) {
    c.before = g.state(c.key);
    g.apply(c);
  }
}

}  // namespace vantage::planning::test
