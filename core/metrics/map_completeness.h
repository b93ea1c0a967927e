// Map completeness (DESIGN.md figures): known voxels ∩ ground-truth observable voxels /
// ground-truth observable voxels, on the occupancy map's grid (V \ V_res of §III-B).
#pragma once

#include <cstddef>
#include <span>

#include "core/geometry/types.h"
#include "core/mapping/occupancy_map.h"

namespace vantage::metrics {

struct MapCompleteness {
  std::size_t observable = 0;  // distinct ground-truth observable voxels
  std::size_t known = 0;       // of those, free or occupied in the map
  double ratio() const {
    return observable ? static_cast<double>(known) / static_cast<double>(observable) : 0.0;
  }
};

// Observable voxels given as cell keys of the map's grid; duplicates count once.
MapCompleteness mapCompleteness(const mapping::OccupancyMap& map,
                                std::span<const mapping::CellKey> observable);

// Observable voxels given by points (e.g. voxel centres of the simulator's ground truth); each
// point stands for the map cell it falls in, so the ground truth must use the map's resolution
// and grid (cell k covers [k·res, (k+1)·res)) for the ratio to mean what it says.
MapCompleteness mapCompleteness(const mapping::OccupancyMap& map,
                                std::span<const Vec3f> W_observable);

}  // namespace vantage::metrics
