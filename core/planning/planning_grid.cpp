// The planner's dense map mirror (see planning_grid.h).
#include "core/planning/planning_grid.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace vantage::planning {
namespace {

int floorDiv(double v) { return static_cast<int>(std::floor(v)); }

}  // namespace

PlanningGrid::PlanningGrid(const GridConfig& config, const GridFootprint& footprint,
                           double resolution_m)
    : config_(config), footprint_(footprint), res_(resolution_m) {
  assert(res_ > 0.0);
  const BoundsConfig& b = config_.bounds;
  ox_ = floorDiv(b.min_x_m / res_ + 1e-9);
  oy_ = floorDiv(b.min_y_m / res_ + 1e-9);
  oz_ = floorDiv(b.min_z_m / res_ + 1e-9);
  nx_ = std::max(1, static_cast<int>(std::ceil(b.max_x_m / res_ - 1e-9)) - ox_);
  ny_ = std::max(1, static_cast<int>(std::ceil(b.max_y_m / res_ - 1e-9)) - oy_);
  nz_ = std::max(1, static_cast<int>(std::ceil(b.max_z_m / res_ - 1e-9)) - oz_);
  cells_.assign(static_cast<std::size_t>(nx_) * ny_ * nz_, 0);

  auto zIndexUp = [&](double z) {
    return std::clamp(static_cast<int>(std::ceil(z / res_ - 1e-6)) - oz_, 0, nz_ - 1);
  };
  auto zIndexDown = [&](double z) {
    return std::clamp(static_cast<int>(std::floor(z / res_ - 1e-6)) - oz_, 0, nz_ - 1);
  };
  band_lo_ = zIndexUp(config_.floor_z_m + config_.obstacle_min_height_m);
  band_hi_ = std::max(band_lo_, zIndexDown(config_.floor_z_m + footprint_.body_height_m));
  fband_lo_ = zIndexUp(config_.floor_z_m + config_.frontier_min_height_m);
  fband_hi_ = std::max(fband_lo_, zIndexDown(config_.floor_z_m + config_.frontier_max_height_m));
  const int band_cells = band_hi_ - band_lo_ + 1;
  min_free_cells_ =
      config_.verified_free_fraction <= 0.0
          ? 0
          : std::max(
                1, static_cast<int>(std::ceil(config_.verified_free_fraction * band_cells - 1e-9)));

  const std::size_t columns = static_cast<std::size_t>(nx_) * ny_;
  col_occ_.assign(columns, 0);
  col_free_.assign(columns, 0);
  col_assumed_.assign(columns, 0);
  col_low_.assign(columns, 0);
  const double radii[3] = {footprint_.body_radius_m, footprint_.turn_radius_m,
                           footprint_.contact_radius_m};
  for (int c = 0; c < 3; ++c) {
    infl_[c].assign(columns, 0);
    // A column counts as within r when its centre is closer than r plus a cell: the obstacle
    // cell's near face is half a cell closer than its centre, and a segment walked through a
    // column passes up to half a diagonal from its centre.
    const double reach = radii[c] + res_;
    const int rc = static_cast<int>(std::ceil(reach / res_));
    for (int dy = -rc; dy <= rc; ++dy) {
      for (int dx = -rc; dx <= rc; ++dx) {
        if (std::hypot(dx * res_, dy * res_) <= reach) disc_[c].push_back({dx, dy});
      }
    }
  }

  bin_cells_ = std::max(1, static_cast<int>(std::lround(config_.frontier_bin_m / res_)));
  bnx_ = (nx_ + bin_cells_ - 1) / bin_cells_;
  bny_ = (ny_ + bin_cells_ - 1) / bin_cells_;
  bnz_ = (fband_hi_ - fband_lo_) / bin_cells_ + 1;
  bin_count_.assign(static_cast<std::size_t>(bnx_) * bny_ * bnz_, 0);

  tile_cells_ = std::max(1, static_cast<int>(std::lround(config_.tile_m / res_)));
  tnx_ = (nx_ + tile_cells_ - 1) / tile_cells_;
  tny_ = (ny_ + tile_cells_ - 1) / tile_cells_;
  tile_known_.assign(static_cast<std::size_t>(tnx_) * tny_, 0);
  tile_occ_.assign(static_cast<std::size_t>(tnx_) * tny_, 0);
}

void PlanningGrid::clear() {
  std::fill(cells_.begin(), cells_.end(), 0);
  std::fill(col_occ_.begin(), col_occ_.end(), 0);
  std::fill(col_free_.begin(), col_free_.end(), 0);
  std::fill(col_low_.begin(), col_low_.end(), 0);
  for (auto& v : infl_) std::fill(v.begin(), v.end(), 0);
  std::fill(bin_count_.begin(), bin_count_.end(), 0);
  frontier_cells_ = 0;
  // Tiles only ever count up: readers compare against what they saw, so every tile counts as
  // changed after a clear.
  for (auto& t : tile_known_) ++t;
  for (auto& t : tile_occ_) ++t;
}

void PlanningGrid::apply(std::span<const CellChange> changes) {
  for (const CellChange& c : changes) apply(c);
}

void PlanningGrid::apply(const CellChange& change) {
  const auto l = local(change.key);
  const int ix = l[0], iy = l[1], iz = l[2];
  if (!inBounds(ix, iy, iz)) return;
  std::uint8_t& cell = cells_[index(ix, iy, iz)];
  const Occupancy before = static_cast<Occupancy>(cell & kStateMask);
  const Occupancy after = change.after;
  if (before == after) return;
  cell = static_cast<std::uint8_t>((cell & ~kStateMask) | static_cast<std::uint8_t>(after));

  if (inBand(iz)) {
    const std::size_t c = index2(ix, iy);
    const bool was_occupied = col_occ_[c] > 0;
    if (before == Occupancy::Occupied) --col_occ_[c];
    if (after == Occupancy::Occupied) ++col_occ_[c];
    if (before == Occupancy::Free) --col_free_[c];
    if (after == Occupancy::Free) ++col_free_[c];
    const bool is_occupied = col_occ_[c] > 0;
    if (was_occupied != is_occupied) setColumnOccupied(ix, iy, is_occupied);
  }
  if (before == Occupancy::Unknown) bumpTile(tile_known_, ix, iy);
  if (before == Occupancy::Occupied || after == Occupancy::Occupied) bumpTile(tile_occ_, ix, iy);

  if (iz >= fband_lo_ - 1 && iz <= fband_hi_ + 1) {
    refreshFrontier(ix, iy, iz);
    refreshFrontier(ix - 1, iy, iz);
    refreshFrontier(ix + 1, iy, iz);
    refreshFrontier(ix, iy - 1, iz);
    refreshFrontier(ix, iy + 1, iz);
    refreshFrontier(ix, iy, iz - 1);
    refreshFrontier(ix, iy, iz + 1);
  }
}

void PlanningGrid::refreshFrontier(int ix, int iy, int iz) {
  if (!inBounds(ix, iy, iz) || !inFrontierBand(iz)) return;
  std::uint8_t& cell = cells_[index(ix, iy, iz)];
  bool frontier = false;
  if ((cell & kStateMask) == static_cast<std::uint8_t>(Occupancy::Free)) {
    auto unknown = [&](int x, int y, int z) {
      return inBounds(x, y, z) && inFrontierBand(z) &&
             (cells_[index(x, y, z)] & kStateMask) == static_cast<std::uint8_t>(Occupancy::Unknown);
    };
    frontier = unknown(ix - 1, iy, iz) || unknown(ix + 1, iy, iz) || unknown(ix, iy - 1, iz) ||
               unknown(ix, iy + 1, iz) || unknown(ix, iy, iz - 1) || unknown(ix, iy, iz + 1);
  }
  const bool was = cell & kFrontierBit;
  if (frontier == was) return;
  const int bin = binOf(ix, iy, iz);
  if (frontier) {
    cell |= kFrontierBit;
    ++bin_count_[static_cast<std::size_t>(bin)];
    ++frontier_cells_;
  } else {
    cell &= static_cast<std::uint8_t>(~kFrontierBit);
    --bin_count_[static_cast<std::size_t>(bin)];
    --frontier_cells_;
  }
}

void PlanningGrid::setColumnOccupied(int ix, int iy, bool occupied) {
  if (occupied && occupied_sink_) occupied_sink_->push_back({ix, iy});
  for (int c = 0; c < 3; ++c) {
    for (const auto& d : disc_[c]) {
      const int x = ix + d[0], y = iy + d[1];
      if (!inBounds2(x, y)) continue;
      auto& v = infl_[c][index2(x, y)];
      v = static_cast<std::uint16_t>(occupied ? v + 1 : v - 1);
    }
  }
}

void PlanningGrid::setLowObstacle(int key_x, int key_y, bool blocked) {
  const int ix = key_x - ox_, iy = key_y - oy_;
  if (!inBounds2(ix, iy)) return;
  const std::size_t c = index2(ix, iy);
  if ((col_low_[c] != 0) == blocked) return;
  col_low_[c] = blocked ? 1 : 0;
  const bool was_occupied = col_occ_[c] > 0;
  col_occ_[c] = static_cast<std::uint8_t>(blocked ? col_occ_[c] + 1 : col_occ_[c] - 1);
  if (was_occupied != (col_occ_[c] > 0)) setColumnOccupied(ix, iy, !was_occupied);
  bumpTile(tile_occ_, ix, iy);
}

void PlanningGrid::bumpTile(std::vector<std::uint32_t>& tiles, int ix, int iy) {
  ++tiles[static_cast<std::size_t>((iy / tile_cells_) * tnx_ + ix / tile_cells_)];
}

std::array<int, 3> PlanningGrid::cellOf(const Vec3& W_p) const {
  return {floorDiv(W_p.x() / res_) - ox_, floorDiv(W_p.y() / res_) - oy_,
          floorDiv(W_p.z() / res_) - oz_};
}

std::array<int, 2> PlanningGrid::columnOf(const Vec2& W_p) const {
  return {floorDiv(W_p.x() / res_) - ox_, floorDiv(W_p.y() / res_) - oy_};
}

std::array<int, 2> PlanningGrid::tileOf(const Vec2& W_p) const {
  const auto c = columnOf(W_p);
  return {std::clamp(c[0] / tile_cells_, 0, tnx_ - 1), std::clamp(c[1] / tile_cells_, 0, tny_ - 1)};
}

int PlanningGrid::binOf(int ix, int iy, int iz) const {
  const int bx = ix / bin_cells_, by = iy / bin_cells_, bz = (iz - fband_lo_) / bin_cells_;
  return (bz * bny_ + by) * bnx_ + bx;
}

Vec3 PlanningGrid::binCenter(int bin) const {
  const int bx = bin % bnx_, by = (bin / bnx_) % bny_, bz = bin / (bnx_ * bny_);
  const double h = 0.5 * bin_cells_;
  return Vec3((ox_ + bx * bin_cells_ + h) * res_, (oy_ + by * bin_cells_ + h) * res_,
              (oz_ + fband_lo_ + bz * bin_cells_ + h) * res_);
}

void PlanningGrid::binsIn(const Vec2& lo, const Vec2& hi, std::vector<int>& out) const {
  const double span = bin_cells_ * res_;
  const int bx0 = std::max(0, floorDiv((lo.x() - ox_ * res_) / span));
  const int by0 = std::max(0, floorDiv((lo.y() - oy_ * res_) / span));
  const int bx1 = std::min(bnx_ - 1, floorDiv((hi.x() - ox_ * res_) / span));
  const int by1 = std::min(bny_ - 1, floorDiv((hi.y() - oy_ * res_) / span));
  for (int bz = 0; bz < bnz_; ++bz) {
    for (int by = by0; by <= by1; ++by) {
      for (int bx = bx0; bx <= bx1; ++bx) {
        const int bin = (bz * bny_ + by) * bnx_ + bx;
        if (bin_count_[static_cast<std::size_t>(bin)] <= 0) continue;
        const Vec2 c = binCenter2(bin);
        if (c.x() >= lo.x() && c.x() < hi.x() && c.y() >= lo.y() && c.y() < hi.y()) {
          out.push_back(bin);
        }
      }
    }
  }
}

namespace {

// Walks the columns crossed by the 2D segment a → b (Amanatides–Woo), calling fn(ix, iy, len)
// with the length of the segment inside each; stops early when fn returns false.
template <class Fn>
bool walkColumns(const Vec2& a, const Vec2& b, double res, int ox, int oy, Fn&& fn) {
  const Vec2 d = b - a;
  const double len = d.norm();
  int ix = static_cast<int>(std::floor(a.x() / res)) - ox;
  int iy = static_cast<int>(std::floor(a.y() / res)) - oy;
  if (len < 1e-12) return fn(ix, iy, 0.0);
  const Vec2 u = d / len;
  const int sx = u.x() > 0 ? 1 : -1, sy = u.y() > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  auto boundary = [&](double p, double dir, int i, int o, int s) {
    if (std::abs(dir) < 1e-12) return inf;
    const double edge = (i + o + (s > 0 ? 1 : 0)) * res;
    return (edge - p) / dir;
  };
  double tx = boundary(a.x(), u.x(), ix, ox, sx), ty = boundary(a.y(), u.y(), iy, oy, sy);
  const double dx = std::abs(u.x()) < 1e-12 ? inf : res / std::abs(u.x());
  const double dy = std::abs(u.y()) < 1e-12 ? inf : res / std::abs(u.y());
  double t = 0.0;
  while (true) {
    const double next = std::min({tx, ty, len});
    if (!fn(ix, iy, next - t)) return false;
    if (next >= len) return true;
    t = next;
    if (tx < ty) {
      ix += sx;
      tx += dx;
    } else {
      iy += sy;
      ty += dy;
    }
  }
}

}  // namespace

bool PlanningGrid::segmentClear(const Vec2& a, const Vec2& b, Clearance c, bool known_only) const {
  return walkColumns(a, b, res_, ox_, oy_, [&](int ix, int iy, double) {
    if (blocked(ix, iy, c)) return false;
    return !known_only || columnKnownFree(ix, iy);
  });
}

bool PlanningGrid::sweptBoxClear(const Vec2& a, const Vec2& b, double yaw, double half_l,
                                 double half_w, bool known_only) const {
  const double len = (b - a).norm();
  const int samples = std::max(1, static_cast<int>(std::ceil(len / (0.5 * res_))));
  const double pad = len > 1e-9 ? 0.25 * res_ : 0.0;
  const double hx = half_l + pad, hy = half_w + pad;
  const double c = std::cos(yaw), s = std::sin(yaw), ac = std::abs(c), as = std::abs(s);
  const double ex = ac * hx + as * hy, ey = as * hx + ac * hy;  // the box's axis-aligned extent
  const double h = 0.5 * res_;
  const double sq = (ac + as) * h;  // a column square's half extent along either body axis
  const auto lo = columnOf(a.cwiseMin(b) - Vec2(ex, ey));
  const auto hi = columnOf(a.cwiseMax(b) + Vec2(ex, ey));
  for (int iy = lo[1]; iy <= hi[1]; ++iy) {
    for (int ix = lo[0]; ix <= hi[0]; ++ix) {
      const Vec2 q = columnCenter(ix, iy);
      bool touched = false;
      for (int k = 0; k <= samples && !touched; ++k) {
        const Vec2 d = q - (a + (b - a) * (static_cast<double>(k) / samples));
        // Separating axes of the oriented box and the axis-aligned square.
        touched = std::abs(c * d.x() + s * d.y()) <= hx + sq &&
                  std::abs(-s * d.x() + c * d.y()) <= hy + sq && std::abs(d.x()) <= ex + h &&
                  std::abs(d.y()) <= ey + h;
      }
      if (!touched) continue;
      if (!inBounds2(ix, iy) || columnOccupied(ix, iy)) return false;
      if (known_only && !columnKnownFree(ix, iy)) return false;
    }
  }
  return true;
}

double PlanningGrid::unknownShare(const Vec2& a, const Vec2& b) const {
  double unknown = 0.0, total = 0.0;
  walkColumns(a, b, res_, ox_, oy_, [&](int ix, int iy, double len) {
    total += len;
    if (!columnKnownFree(ix, iy)) unknown += len;
    return true;
  });
  return total > 0.0 ? unknown / total : (knownFreeAt(a) ? 0.0 : 1.0);
}

void PlanningGrid::assumeFreeDisc(const Vec2& W_p, double radius_m) {
  const auto c = columnOf(W_p);
  const int r = static_cast<int>(std::ceil(radius_m / res_));
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (std::hypot(dx * res_, dy * res_) > radius_m || !inBounds2(c[0] + dx, c[1] + dy)) continue;
      col_assumed_[index2(c[0] + dx, c[1] + dy)] = 1;
    }
  }
}

PlanningGrid::RayTable PlanningGrid::makeRays(int azimuths, int elevations, double vfov_deg) {
  RayTable t;
  const double half = 0.5 * vfov_deg * kPi / 180.0;
  const double daz = 2.0 * kPi / azimuths;
  for (int e = 0; e < elevations; ++e) {
    const double lo = -half + 2.0 * half * e / elevations;
    const double hi = -half + 2.0 * half * (e + 1) / elevations;
    const double el = 0.5 * (lo + hi);
    const double omega = daz * (std::sin(hi) - std::sin(lo));
    for (int a = 0; a < azimuths; ++a) {
      const double az = (a + 0.5 * (e % 2)) * daz;  // staggered rows cover the gaps
      t.dirs.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      t.solid_angle.push_back(omega);
    }
  }
  return t;
}

double PlanningGrid::informationGain(const Vec3& W_o, const RayTable& rays, double range_m,
                                     std::vector<int>* bins) const {
  const auto start = cellOf(W_o);
  if (!inBounds(start[0], start[1], start[2])) return 0.0;
  const double inv_cell_volume = 1.0 / (res_ * res_ * res_);
  const double inf = std::numeric_limits<double>::infinity();
  const std::size_t first_bin = bins ? bins->size() : 0;
  const int dims[3] = {nx_, ny_, nz_};
  const std::ptrdiff_t stride[3] = {1, nx_, static_cast<std::ptrdiff_t>(nx_) * ny_};
  const int o[3] = {ox_, oy_, oz_};
  const std::size_t start_idx = index(start[0], start[1], start[2]);
  constexpr auto kFree = static_cast<std::uint8_t>(Occupancy::Free);
  constexpr auto kUnknown = static_cast<std::uint8_t>(Occupancy::Unknown);
  constexpr auto kOccupied = static_cast<std::uint8_t>(Occupancy::Occupied);
  double ig = 0.0;
  for (std::size_t r = 0; r < rays.dirs.size(); ++r) {
    const Vec3& d = rays.dirs[r];
    int c[3] = {start[0], start[1], start[2]};
    int step[3];
    double t_next[3], t_delta[3];
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-12) {
        step[a] = 0;
        t_next[a] = inf;
        t_delta[a] = inf;
        continue;
      }
      step[a] = d[a] > 0 ? 1 : -1;
      const double edge = (c[a] + o[a] + (d[a] > 0 ? 1 : 0)) * res_;
      t_next[a] = (edge - W_o[a]) / d[a];
      t_delta[a] = res_ / std::abs(d[a]);
    }
    // Unknown cells are counted as volume: Σ ω t² dt over the ray inside them.
    double unknown_moment = 0.0;
    double t = 0.0;
    std::size_t idx = start_idx;
    std::size_t prev = idx;
    std::uint8_t prev_cell = cells_[idx];
    bool first = true;
    while (t < range_m) {
      const std::uint8_t cell = cells_[idx];
      const std::uint8_t st = cell & kStateMask;
      if (st == kOccupied) break;
      const int axis =
          t_next[0] < t_next[1] ? (t_next[0] < t_next[2] ? 0 : 2) : (t_next[1] < t_next[2] ? 1 : 2);
      const double t_exit = std::min(t_next[axis], range_m);
      if (st == kUnknown) {
        unknown_moment += (t_exit * t_exit * t_exit - t * t * t) * (1.0 / 3.0);
      }
      if (bins && !first) {
        const std::uint8_t pst = prev_cell & kStateMask;
        if (pst == kFree && st == kUnknown && (prev_cell & kFrontierBit)) {
          const std::size_t pz = prev / static_cast<std::size_t>(stride[2]);
          const std::size_t rem = prev % static_cast<std::size_t>(stride[2]);
          bins->push_back(binOf(static_cast<int>(rem % static_cast<std::size_t>(nx_)),
                                static_cast<int>(rem / static_cast<std::size_t>(nx_)),
                                static_cast<int>(pz)));
        } else if (pst == kUnknown && st == kFree && (cell & kFrontierBit)) {
          bins->push_back(binOf(c[0], c[1], c[2]));
        }
      }
      first = false;
      prev = idx;
      prev_cell = cell;
      t = t_exit;
      c[axis] += step[axis];
      if (c[axis] < 0 || c[axis] >= dims[axis]) break;
      idx = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(idx) + step[axis] * stride[axis]);
      t_next[axis] += t_delta[axis];
    }
    ig += rays.solid_angle[r] * unknown_moment * inv_cell_volume;
  }
  if (bins) {
    std::sort(bins->begin() + static_cast<std::ptrdiff_t>(first_bin), bins->end());
    bins->erase(std::unique(bins->begin() + static_cast<std::ptrdiff_t>(first_bin), bins->end()),
                bins->end());
  }
  return ig;
}

bool PlanningGrid::lineOfSight(const Vec3& W_a, const Vec3& W_b, const Aabb3* ignore) const {
  const Vec3 d = W_b - W_a;
  const double len = d.norm();
  if (len < 1e-9) return true;
  const Vec3 u = d / len;
  auto c = cellOf(W_a);
  const auto end = cellOf(W_b);
  const double inf = std::numeric_limits<double>::infinity();
  int step[3];
  double t_next[3], t_delta[3];
  const int o[3] = {ox_, oy_, oz_};
  for (int a = 0; a < 3; ++a) {
    if (std::abs(u[a]) < 1e-12) {
      step[a] = 0;
      t_next[a] = inf;
      t_delta[a] = inf;
      continue;
    }
    step[a] = u[a] > 0 ? 1 : -1;
    t_next[a] = ((c[a] + o[a] + (u[a] > 0 ? 1 : 0)) * res_ - W_a[a]) / u[a];
    t_delta[a] = res_ / std::abs(u[a]);
  }
  for (int guard = 0; guard < 100000; ++guard) {
    if (state(c[0], c[1], c[2]) == Occupancy::Occupied &&
        !(ignore && ignore->contains(center(c[0], c[1], c[2])))) {
      return false;
    }
    if (c == end) return true;
    const int axis =
        t_next[0] < t_next[1] ? (t_next[0] < t_next[2] ? 0 : 2) : (t_next[1] < t_next[2] ? 1 : 2);
    if (t_next[axis] > len) return true;
    c[axis] += step[axis];
    t_next[axis] += t_delta[axis];
  }
  return true;
}

}  // namespace vantage::planning
