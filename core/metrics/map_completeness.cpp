#include "core/metrics/map_completeness.h"

#include <algorithm>
#include <tuple>
#include <vector>

namespace vantage::metrics {

MapCompleteness mapCompleteness(const mapping::OccupancyMap& map,
                                std::span<const mapping::CellKey> observable) {
  std::vector<mapping::CellKey> keys(observable.begin(), observable.end());
  auto less = [](const mapping::CellKey& a, const mapping::CellKey& b) {
    return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
  };
  std::sort(keys.begin(), keys.end(), less);
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  MapCompleteness c;
  c.observable = keys.size();
  // Sorted keys walk the map block by block, so the accessor's cache mostly hits.
  mapping::OccupancyMap::Accessor acc = map.accessor();
  for (const mapping::CellKey& k : keys) {
    c.known += acc.state(k) != mapping::Occupancy::Unknown ? 1 : 0;
  }
  return c;
}

MapCompleteness mapCompleteness(const mapping::OccupancyMap& map,
                                std::span<const Vec3f> W_observable) {
  std::vector<mapping::CellKey> keys;
  keys.reserve(W_observable.size());
  for (const Vec3f& p : W_observable) {
    if (p.allFinite()) keys.push_back(map.keyOf(p.cast<double>()));
  }
  return mapCompleteness(map, keys);
}

}  // namespace vantage::metrics
