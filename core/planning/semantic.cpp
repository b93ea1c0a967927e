// Observation score of a semantic viewpoint (see semantic.h).
#include "core/planning/semantic.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace vantage::planning {

ObservationScore observationScore(const mapping::ObjectSummary& object, const Vec3& W_c,
                                  const PlanningGrid& grid, const PanoramaModel& pano,
                                  const SemanticConfig& config) {
  ObservationScore out;
  const std::size_t n = object.W_voxels.size();
  if (n == 0) return out;
  const std::size_t stride =
      std::max<std::size_t>(1, (n + static_cast<std::size_t>(config.max_voxels) - 1) /
                                   static_cast<std::size_t>(config.max_voxels));
  const double cell = config.raster_px;
  const int rw = static_cast<int>(std::ceil(pano.width / cell));
  const int rh = static_cast<int>(std::ceil(pano.height / cell));
  std::vector<std::uint8_t> raster(static_cast<std::size_t>(rw) * rh, 0);
  // A subsampled voxel stands for `stride` voxels: widen its square so the covered area scales.
  const double widen = std::sqrt(static_cast<double>(stride));
  const Aabb3 own = object.W_box.inflated(grid.resolution());
  const double px_per_rad = pano.width / (2.0 * kPi);
  int used = 0, hidden = 0, outside = 0;
  for (std::size_t i = 0; i < n; i += stride) {
    ++used;
    const Vec3 v = object.W_voxels[i].cast<double>();
    // Occlusion: an occupied cell that is not part of the object on the line of sight.
    if (!grid.lineOfSight(W_c, v, &own)) {
      ++hidden;
      continue;
    }
    const auto uv = pano.project(v - W_c);
    if (!uv) {
      ++outside;
      continue;
    }
    const double dist = std::max(0.05, (v - W_c).norm());
    const double half = 0.5 * widen * px_per_rad * grid.resolution() / dist;
    const int x0 = static_cast<int>(std::floor((uv->x() - half) / cell));
    const int x1 = static_cast<int>(std::floor((uv->x() + half) / cell));
    const int y0 = std::max(0, static_cast<int>(std::floor((uv->y() - half) / cell)));
    const int y1 = std::min(rh - 1, static_cast<int>(std::floor((uv->y() + half) / cell)));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const int xw = ((x % rw) + rw) % rw;  // the panorama wraps around in azimuth
        raster[static_cast<std::size_t>(y) * rw + xw] = 1;
      }
    }
  }
  std::size_t marked = 0;
  for (std::uint8_t r : raster) marked += r;
  out.area_px = static_cast<double>(marked) * cell * cell;
  out.occluded_fraction = static_cast<double>(hidden) / used;
  out.incomplete_fraction = static_cast<double>(outside) / used;
  return out;
}

}  // namespace vantage::planning
