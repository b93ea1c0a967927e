#include "core/mapping/dbscan.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace vantage::mapping {

namespace {

struct Entry {
  std::uint64_t key;  // packed (x, y, z) cell, ordered like the tuple
  std::uint32_t index;
  std::int32_t x, y, z;
};

constexpr std::int64_t kKeyBias = 1 << 20;  // cells within ±2^20 of the origin pack in 21 bits

std::uint64_t packCell(std::int32_t x, std::int32_t y, std::int32_t z) {
  return (static_cast<std::uint64_t>(x + kKeyBias) << 42) |
         (static_cast<std::uint64_t>(y + kKeyBias) << 21) |
         static_cast<std::uint64_t>(z + kKeyBias);
}

struct Cell {
  std::int32_t x, y, z;
  std::uint32_t begin, end;  // range in the sorted point order
};

std::uint64_t columnKey(std::int32_t x, std::int32_t y) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) |
         static_cast<std::uint32_t>(y);
}

float dist2ToBox(const Vec3f& p, const Vec3f& lo, const Vec3f& hi) {
  const Vec3f d = (lo - p).cwiseMax(p - hi).cwiseMax(Vec3f::Zero());
  return d.squaredNorm();
}

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t a) {
    while (parent[a] != a) {
      parent[a] = parent[parent[a]];
      a = parent[a];
    }
    return a;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent[b] = a;  // the lower cell index stays root: deterministic
  }
};

}  // namespace

DbscanResult dbscan(std::span<const Vec3f> points, const DbscanConfig& config) {
  DbscanResult res;
  const std::size_t n = points.size();
  res.labels.assign(n, kNoise);
  res.core.assign(n, 0);
  if (n == 0 || !(config.eps_m > 0.0)) return res;

  const double eps = config.eps_m;
  const float eps2 = static_cast<float>(eps * eps);
  // Cells of edge ε/√3 have a diagonal of ε: all points of one cell are mutual neighbours.
  const double side = eps / std::sqrt(3.0);
  const std::size_t min_pts = static_cast<std::size_t>(std::max(1, config.min_points));
  constexpr double kMaxCell = kKeyBias - 8;  // room for the neighbour offsets

  std::vector<Entry> entries;
  entries.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3f& p = points[i];
    if (!p.allFinite()) continue;
    const double cx = std::floor(p.x() / side), cy = std::floor(p.y() / side),
                 cz = std::floor(p.z() / side);
    if (std::abs(cx) > kMaxCell || std::abs(cy) > kMaxCell || std::abs(cz) > kMaxCell) continue;
    const auto x = static_cast<std::int32_t>(cx), y = static_cast<std::int32_t>(cy),
               z = static_cast<std::int32_t>(cz);
    entries.push_back({packCell(x, y, z), static_cast<std::uint32_t>(i), x, y, z});
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.key != b.key ? a.key < b.key : a.index < b.index;
  });

  std::vector<std::uint32_t> order(entries.size());
  std::vector<Cell> cells;
  std::vector<std::uint32_t> cell_of(n, 0);
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const Entry& e = entries[k];
    order[k] = e.index;
    if (cells.empty() || cells.back().x != e.x || cells.back().y != e.y || cells.back().z != e.z) {
      cells.push_back({e.x, e.y, e.z, static_cast<std::uint32_t>(k), 0});
    }
    cells.back().end = static_cast<std::uint32_t>(k + 1);
    cell_of[e.index] = static_cast<std::uint32_t>(cells.size() - 1);
  }
  const std::size_t num_cells = cells.size();

  // Cells sorted by (x, y, z): each (x, y) column is a contiguous run.
  std::unordered_map<std::uint64_t, std::pair<std::uint32_t, std::uint32_t>> columns;
  columns.reserve(num_cells);
  for (std::uint32_t c = 0; c < num_cells; ++c) {
    auto [it, inserted] = columns.try_emplace(columnKey(cells[c].x, cells[c].y), c, c + 1);
    if (!inserted) it->second.second = c + 1;
  }

  // Neighbour cells: those whose nearest points can be within ε.
  const int reach = static_cast<int>(std::ceil(eps / side));
  const double gap_limit = (eps / side) * (eps / side) + 1e-9;
  auto gap = [](int d) { return std::max(std::abs(d) - 1, 0); };
  std::vector<std::uint32_t> nb_begin(num_cells + 1, 0);
  std::vector<std::uint32_t> nb;
  nb.reserve(num_cells * 16);
  for (std::uint32_t c = 0; c < num_cells; ++c) {
    nb_begin[c] = static_cast<std::uint32_t>(nb.size());
    const Cell& cell = cells[c];
    for (int dx = -reach; dx <= reach; ++dx) {
      for (int dy = -reach; dy <= reach; ++dy) {
        const int gxy = gap(dx) * gap(dx) + gap(dy) * gap(dy);
        if (gxy > gap_limit) continue;
        const auto it = columns.find(columnKey(cell.x + dx, cell.y + dy));
        if (it == columns.end()) continue;
        const auto first = cells.begin() + it->second.first;
        const auto last = cells.begin() + it->second.second;
        auto lo = std::lower_bound(first, last, cell.z - reach,
                                   [](const Cell& a, std::int32_t z) { return a.z < z; });
        for (; lo != last && lo->z <= cell.z + reach; ++lo) {
          const int dz = lo->z - cell.z;
          if (dx == 0 && dy == 0 && dz == 0) continue;
          if (gxy + gap(dz) * gap(dz) > gap_limit) continue;
          nb.push_back(static_cast<std::uint32_t>(lo - cells.begin()));
        }
      }
    }
  }
  nb_begin[num_cells] = static_cast<std::uint32_t>(nb.size());

  // Core points.
  for (std::uint32_t c = 0; c < num_cells; ++c) {
    const Cell& cell = cells[c];
    const std::size_t own = cell.end - cell.begin;
    for (std::uint32_t k = cell.begin; k < cell.end; ++k) {
      const std::uint32_t i = order[k];
      std::size_t count = own;
      for (std::uint32_t j = nb_begin[c]; j < nb_begin[c + 1] && count < min_pts; ++j) {
        const Cell& other = cells[nb[j]];
        for (std::uint32_t m = other.begin; m < other.end && count < min_pts; ++m) {
          if ((points[order[m]] - points[i]).squaredNorm() <= eps2) ++count;
        }
      }
      res.core[i] = count >= min_pts ? 1 : 0;
    }
  }

  // Join cells through pairs of core points within ε; boxes of core points prune the search.
  std::vector<std::uint8_t> has_core(num_cells, 0);
  std::vector<Vec3f> core_lo(num_cells, Vec3f::Constant(std::numeric_limits<float>::max()));
  std::vector<Vec3f> core_hi(num_cells, Vec3f::Constant(-std::numeric_limits<float>::max()));
  for (std::uint32_t c = 0; c < num_cells; ++c) {
    for (std::uint32_t k = cells[c].begin; k < cells[c].end; ++k) {
      const std::uint32_t i = order[k];
      if (!res.core[i]) continue;
      has_core[c] = 1;
      core_lo[c] = core_lo[c].cwiseMin(points[i]);
      core_hi[c] = core_hi[c].cwiseMax(points[i]);
    }
  }
  UnionFind uf(num_cells);
  for (std::uint32_t c = 0; c < num_cells; ++c) {
    if (!has_core[c]) continue;
    for (std::uint32_t j = nb_begin[c]; j < nb_begin[c + 1]; ++j) {
      const std::uint32_t o = nb[j];
      if (o < c || !has_core[o] || uf.find(c) == uf.find(o)) continue;
      bool joined = false;
      for (std::uint32_t k = cells[c].begin; k < cells[c].end && !joined; ++k) {
        const std::uint32_t i = order[k];
        if (!res.core[i] || dist2ToBox(points[i], core_lo[o], core_hi[o]) > eps2) continue;
        for (std::uint32_t m = cells[o].begin; m < cells[o].end; ++m) {
          const std::uint32_t q = order[m];
          if (res.core[q] && (points[q] - points[i]).squaredNorm() <= eps2) {
            joined = true;
            break;
          }
        }
      }
      if (joined) uf.unite(c, o);
    }
  }

  // Clusters numbered by their lowest core point index.
  std::vector<int> cluster_of_root(num_cells, kNoise);
  for (std::size_t i = 0; i < n; ++i) {
    if (!res.core[i]) continue;
    const std::uint32_t r = uf.find(cell_of[i]);
    if (cluster_of_root[r] == kNoise) cluster_of_root[r] = res.clusters++;
    res.labels[i] = cluster_of_root[r];
  }

  // Border points: the cluster of the first core point within ε (own cell first).
  for (std::uint32_t c = 0; c < num_cells; ++c) {
    for (std::uint32_t k = cells[c].begin; k < cells[c].end; ++k) {
      const std::uint32_t i = order[k];
      if (res.core[i]) continue;
      int label = kNoise;
      if (has_core[c]) label = cluster_of_root[uf.find(c)];  // same cell: within ε
      for (std::uint32_t j = nb_begin[c]; j < nb_begin[c + 1] && label == kNoise; ++j) {
        const std::uint32_t o = nb[j];
        if (!has_core[o] || dist2ToBox(points[i], core_lo[o], core_hi[o]) > eps2) continue;
        for (std::uint32_t m = cells[o].begin; m < cells[o].end; ++m) {
          const std::uint32_t q = order[m];
          if (res.core[q] && (points[q] - points[i]).squaredNorm() <= eps2) {
            label = res.labels[q];
            break;
          }
        }
      }
      res.labels[i] = label;
    }
  }
  return res;
}

}  // namespace vantage::mapping
