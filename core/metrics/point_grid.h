// Hashed uniform grids for the cloud metrics: CellIndex lists items (points, triangles) per
// cell; PointGrid answers radius and nearest-neighbour queries over millions of points.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "core/geometry/types.h"
#include "core/mapping/voxel_block_table.h"

namespace vantage::metrics {

// Items grouped by grid cell (sorted once, one hash entry per occupied cell).
class CellIndex {
 public:
  // (packed cell key, item) pairs, in any order; cell_m is the cell edge.
  CellIndex(std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed, double cell_m);

  double cell() const { return cell_; }
  int cellOf(double c) const {
    return static_cast<int>(std::clamp(std::floor(c * inv_cell_), -1e9, 1e9));
  }
  bool empty() const { return items_.empty(); }
  std::span<const std::uint32_t> items() const { return items_; }

  // Items of the cell (x, y, z); empty when it has none.
  std::span<const std::uint32_t> at(int x, int y, int z) const {
    if (!mapping::VoxelBlockTable::packable(x, y, z)) return {};
    const std::uint32_t c = table_.find(mapping::VoxelBlockTable::pack(x, y, z));
    if (c == mapping::VoxelBlockTable::kNone) return {};
    return std::span<const std::uint32_t>(items_).subspan(begin_[c], begin_[c + 1] - begin_[c]);
  }

  // Nearest-item search: calls visit(item) for the items of cells in order of increasing
  // distance from p (shells of cells, then shells of super-cells) until no unvisited cell can
  // hold anything closer than best() returns.
  template <class Visit, class Best>
  void searchOutward(const Vec3& p, Visit&& visit, Best&& best) const {
    if (items_.empty()) return;
    const int c[3] = {cellOf(p.x()), cellOf(p.y()), cellOf(p.z())};
    constexpr int kShells = 6;
    for (int k = 0; k <= kShells; ++k) {
      for (int dz = -k; dz <= k; ++dz) {
        for (int dy = -k; dy <= k; ++dy) {
          const bool face = std::abs(dz) == k || std::abs(dy) == k;
          for (int dx = -k; dx <= k; dx += face ? 1 : std::max(1, 2 * k)) {
            for (std::uint32_t i : at(c[0] + dx, c[1] + dy, c[2] + dz)) visit(i);
          }
        }
      }
      // Anything in shell k + 1 or beyond is at least k cells away.
      if (best() <= k * cell_) return;
    }
    // Far from everything: the same shell search over super-cells of kCoarse³ cells, so a
    // query far from all items costs a bounded number of lookups (instead of visiting every
    // occupied cell); beyond the coarse shells, every occupied cell as a last resort.
    const int sc[3] = {floorDiv(c[0]), floorDiv(c[1]), floorDiv(c[2])};
    const double coarse = cell_ * kCoarse;
    for (int k = 0; k <= kCoarseShells; ++k) {
      for (int dz = -k; dz <= k; ++dz) {
        for (int dy = -k; dy <= k; ++dy) {
          const bool face = std::abs(dz) == k || std::abs(dy) == k;
          for (int dx = -k; dx <= k; dx += face ? 1 : std::max(1, 2 * k)) {
            for (std::uint32_t ci : coarseAt(sc[0] + dx, sc[1] + dy, sc[2] + dz)) {
              for (std::uint32_t i = begin_[ci]; i < begin_[ci + 1]; ++i) visit(items_[i]);
            }
          }
        }
      }
      if (best() <= k * coarse) return;
    }
    // Farther still (a query metres from every item): the super-cells by the distance to their
    // boxes, nearest first, until the next cannot hold anything closer. The farthest corner of
    // the nearest box bounds the answer, so only the boxes within a box's span of it are visited.
    // (Visiting every item instead made a factory run's figures take hours: its false-positive
    // models lie metres from every ground-truth object.)
    for (std::uint32_t ci : uncoarse_) {
      for (std::uint32_t i = begin_[ci]; i < begin_[ci + 1]; ++i) visit(items_[i]);
    }
    double bound = std::numeric_limits<double>::infinity();
    std::vector<std::pair<double, std::uint32_t>> near;  // (distance to the box, super-cell)
    near.reserve(coarse_coords_.size());
    for (std::uint32_t s = 0; s < coarse_coords_.size(); ++s) {
      double lo2 = 0.0, hi2 = 0.0;
      for (int a = 0; a < 3; ++a) {
        const double b0 = coarse_coords_[s][a] * coarse, b1 = b0 + coarse;
        const double out = std::max({b0 - p[a], 0.0, p[a] - b1});
        const double far = std::max(std::abs(p[a] - b0), std::abs(p[a] - b1));
        lo2 += out * out;
        hi2 += far * far;
      }
      bound = std::min(bound, std::sqrt(hi2));
      near.emplace_back(std::sqrt(lo2), s);
    }
    std::erase_if(near, [&](const auto& e) { return e.first > bound; });
    std::sort(near.begin(), near.end());
    for (const auto& [lo, s] : near) {
      if (lo > best()) break;
      for (std::uint32_t k = coarse_begin_[s]; k < coarse_begin_[s + 1]; ++k) {
        const std::uint32_t ci = coarse_cells_[k];
        for (std::uint32_t i = begin_[ci]; i < begin_[ci + 1]; ++i) visit(items_[i]);
      }
    }
  }

 private:
  double cell_;
  double inv_cell_;
  std::vector<std::uint32_t> items_;    // grouped by cell
  std::vector<std::uint32_t> begin_;    // cell c: items_[begin_[c], begin_[c + 1])
  std::vector<Eigen::Vector3i> cells_;  // coordinates of cell c
  mapping::VoxelBlockTable table_;      // packed cell key → c
  // Super-cells of kCoarse³ cells: the occupied cells in each.
  static constexpr int kCoarse = 16;
  static constexpr int kCoarseShells = 8;
  static int floorDiv(int a) { return a >= 0 ? a / kCoarse : -((-a + kCoarse - 1) / kCoarse); }
  std::span<const std::uint32_t> coarseAt(int x, int y, int z) const {
    if (!mapping::VoxelBlockTable::packable(x, y, z)) return {};
    const std::uint32_t c = coarse_table_.find(mapping::VoxelBlockTable::pack(x, y, z));
    if (c == mapping::VoxelBlockTable::kNone) return {};
    return std::span<const std::uint32_t>(coarse_cells_)
        .subspan(coarse_begin_[c], coarse_begin_[c + 1] - coarse_begin_[c]);
  }
  std::vector<std::uint32_t> coarse_cells_;  // fine cell indices grouped by super-cell
  std::vector<std::uint32_t> coarse_begin_;
  std::vector<Eigen::Vector3i> coarse_coords_;  // coordinates of super-cell s
  std::vector<std::uint32_t> uncoarse_;         // cells too far out for a super-cell key
  mapping::VoxelBlockTable coarse_table_;
};

// Points in a CellIndex. Non-finite points and points beyond ±2^20 cells are left out.
class PointGrid {
 public:
  PointGrid(std::span<const Vec3f> points, double cell_m);

  std::size_t size() const { return index_.items().size(); }

  // Calls fn(index, squared distance) for every point within radius_m of p.
  template <class Fn>
  void forEachWithin(const Vec3f& p, double radius_m, Fn&& fn) const {
    const double r2 = radius_m * radius_m;
    const Vec3 pd = p.cast<double>();
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = index_.cellOf(pd[a] - radius_m);
      hi[a] = index_.cellOf(pd[a] + radius_m);
    }
    for (int z = lo[2]; z <= hi[2]; ++z) {
      for (int y = lo[1]; y <= hi[1]; ++y) {
        for (int x = lo[0]; x <= hi[0]; ++x) {
          for (std::uint32_t i : index_.at(x, y, z)) {
            const double d2 = (points_[i].cast<double>() - pd).squaredNorm();
            if (d2 <= r2 && fn(i, d2) == false) return;
          }
        }
      }
    }
  }

  // True when some point lies within radius_m of p.
  bool anyWithin(const Vec3f& p, double radius_m) const;

  // Index of the nearest point (-1 when there are none); its distance in *distance_m.
  std::int64_t nearest(const Vec3f& p, double* distance_m = nullptr) const;

 private:
  std::span<const Vec3f> points_;
  CellIndex index_;
};

}  // namespace vantage::metrics
