#include "core/metrics/sector_approach.h"

#include <cmath>

namespace vantage::metrics {

std::vector<SectorApproach> sectorApproaches(const Aabb3& W_box, const SectorConfig& sectors,
                                             std::span<const PathSample> path, double sample_m) {
  const int M = sectors.count;
  std::vector<SectorApproach> out(static_cast<std::size_t>(std::max(M, 0)));
  for (int m = 0; m < M; ++m) out[static_cast<std::size_t>(m)].sector = m;
  if (M <= 0 || W_box.empty()) return out;

  // Time inside and entries.
  int prev = -1;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const int m = observationSector(W_box, path[i].p, sectors);
    if (m >= 0) {
      SectorApproach& a = out[static_cast<std::size_t>(m)];
      if (m != prev) ++a.entries;
      if (i + 1 < path.size()) a.time_inside_s += path[i + 1].t_s - path[i].t_s;
      if (a.closest_m > 0) {
        a.closest_m = 0;
        a.closest_t_s = path[i].t_s;
        a.closest_at = path[i].p;
      }
    }
    prev = m;
  }

  // Sectors never entered: the distance to a sampling of each on a grid.
  if (!(sample_m > 0) || path.empty()) return out;
  std::vector<std::vector<Vec2>> samples(static_cast<std::size_t>(M));
  bool any_missing = false;
  for (const auto& a : out) any_missing = any_missing || a.entries == 0;
  if (!any_missing) return out;
  const double x0 = W_box.min.x() - sectors.radius_m, x1 = W_box.max.x() + sectors.radius_m;
  const double y0 = W_box.min.y() - sectors.radius_m, y1 = W_box.max.y() + sectors.radius_m;
  const long nx = static_cast<long>(std::ceil((x1 - x0) / sample_m));
  const long ny = static_cast<long>(std::ceil((y1 - y0) / sample_m));
  for (long iy = 0; iy <= ny; ++iy) {
    for (long ix = 0; ix <= nx; ++ix) {
      const Vec2 q(x0 + static_cast<double>(ix) * sample_m,
                   y0 + static_cast<double>(iy) * sample_m);
      const int m = observationSector(W_box, q, sectors);
      if (m >= 0 && out[static_cast<std::size_t>(m)].entries == 0) {
        samples[static_cast<std::size_t>(m)].push_back(q);
      }
    }
  }
  for (int m = 0; m < M; ++m) {
    SectorApproach& a = out[static_cast<std::size_t>(m)];
    const std::vector<Vec2>& qs = samples[static_cast<std::size_t>(m)];
    if (a.entries > 0 || qs.empty()) continue;
    double best2 = std::numeric_limits<double>::infinity();
    for (const PathSample& s : path) {
      // The sector lies within radius_m of the footprint: no nearer than this.
      const double lower = footprintDistance(W_box, s.p) - sectors.radius_m;
      if (lower > 0 && lower * lower >= best2) continue;
      for (const Vec2& q : qs) {
        const double d2 = (q - s.p).squaredNorm();
        if (d2 < best2) {
          best2 = d2;
          a.closest_t_s = s.t_s;
          a.closest_at = s.p;
        }
      }
    }
    a.closest_m = std::sqrt(best2);
  }
  return out;
}

PointApproach closestApproach(const Vec2& q, std::span<const PathSample> path) {
  PointApproach a;
  double best2 = std::numeric_limits<double>::infinity();
  for (const PathSample& s : path) {
    const double d2 = (s.p - q).squaredNorm();
    if (d2 < best2) {
      best2 = d2;
      a.t_s = s.t_s;
    }
  }
  a.distance_m = std::sqrt(best2);
  return a;
}

}  // namespace vantage::metrics
