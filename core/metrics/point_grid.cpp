#include "core/metrics/point_grid.h"

#include <stdexcept>

namespace vantage::metrics {

using mapping::VoxelBlockTable;

CellIndex::CellIndex(std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed, double cell_m)
    : cell_(cell_m), inv_cell_(1.0 / cell_m) {
  if (!(cell_m > 0.0)) throw std::invalid_argument("CellIndex: cell_m must be > 0");
  std::sort(keyed.begin(), keyed.end());
  items_.reserve(keyed.size());
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    if (i == 0 || keyed[i].first != keyed[i - 1].first) {
      table_.insert(keyed[i].first, static_cast<std::uint32_t>(begin_.size()));
      begin_.push_back(static_cast<std::uint32_t>(i));
      int x, y, z;
      VoxelBlockTable::unpack(keyed[i].first, x, y, z);
      cells_.emplace_back(x, y, z);
    }
    items_.push_back(keyed[i].second);
  }
  begin_.push_back(static_cast<std::uint32_t>(keyed.size()));
  // Super-cell index over the occupied cells.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> coarse;
  coarse.reserve(cells_.size());
  for (std::uint32_t ci = 0; ci < cells_.size(); ++ci) {
    const int x = floorDiv(cells_[ci].x()), y = floorDiv(cells_[ci].y()),
              z = floorDiv(cells_[ci].z());
    if (!VoxelBlockTable::packable(x, y, z)) {
      uncoarse_.push_back(ci);
      continue;
    }
    coarse.emplace_back(VoxelBlockTable::pack(x, y, z), ci);
  }
  std::sort(coarse.begin(), coarse.end());
  coarse_cells_.reserve(coarse.size());
  for (std::size_t i = 0; i < coarse.size(); ++i) {
    if (i == 0 || coarse[i].first != coarse[i - 1].first) {
      coarse_table_.insert(coarse[i].first, static_cast<std::uint32_t>(coarse_begin_.size()));
      coarse_begin_.push_back(static_cast<std::uint32_t>(i));
      int x, y, z;
      VoxelBlockTable::unpack(coarse[i].first, x, y, z);
      coarse_coords_.emplace_back(x, y, z);
    }
    coarse_cells_.push_back(coarse[i].second);
  }
  coarse_begin_.push_back(static_cast<std::uint32_t>(coarse.size()));
}

namespace {
std::vector<std::pair<std::uint64_t, std::uint32_t>> keyPoints(std::span<const Vec3f> points,
                                                               double cell_m) {
  if (!(cell_m > 0.0)) throw std::invalid_argument("PointGrid: cell_m must be > 0");
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  keyed.reserve(points.size());
  const double inv = 1.0 / cell_m;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3f& p = points[i];
    if (!p.allFinite()) continue;
    int k[3];
    for (int a = 0; a < 3; ++a) {
      k[a] = static_cast<int>(std::clamp(std::floor(p[a] * inv), -1e9, 1e9));
    }
    if (!VoxelBlockTable::packable(k[0], k[1], k[2])) continue;
    keyed.emplace_back(VoxelBlockTable::pack(k[0], k[1], k[2]), static_cast<std::uint32_t>(i));
  }
  return keyed;
}
}  // namespace

PointGrid::PointGrid(std::span<const Vec3f> points, double cell_m)
    : points_(points), index_(keyPoints(points, cell_m), cell_m) {}

bool PointGrid::anyWithin(const Vec3f& p, double radius_m) const {
  bool found = false;
  forEachWithin(p, radius_m, [&](std::uint32_t, double) {
    found = true;
    return false;
  });
  return found;
}

std::int64_t PointGrid::nearest(const Vec3f& p, double* distance_m) const {
  const Vec3 pd = p.cast<double>();
  double best2 = std::numeric_limits<double>::infinity();
  std::int64_t best = -1;
  index_.searchOutward(
      pd,
      [&](std::uint32_t i) {
        const double d2 = (points_[i].cast<double>() - pd).squaredNorm();
        if (d2 < best2 || (d2 == best2 && i < best)) {
          best2 = d2;
          best = i;
        }
      },
      [&] { return std::sqrt(best2); });
  if (distance_m)
    *distance_m = best >= 0 ? std::sqrt(best2) : std::numeric_limits<double>::infinity();
  return best;
}

}  // namespace vantage::metrics
