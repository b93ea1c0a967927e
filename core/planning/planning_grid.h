// The planner's own mirror of the occupancy map inside the exploration bounds (§III-B's bounded
// volume V): dense cell states kept current from the map's change journal, plus what planning
// derives from them incrementally — frontier cells and their bins, 2D body-band columns,
// inflated obstacle counts at the robot's radii, and per-tile change counters that tell which
// cached information gains went stale. Every query is an array look-up.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/common/config_fields.h"
#include "core/geometry/types.h"
#include "core/mapping/occupancy_map.h"

namespace vantage::planning {

using mapping::CellChange;
using mapping::CellKey;
using mapping::Occupancy;

struct BoundsConfig {
  double min_x_m = -25, min_y_m = -25, min_z_m = -0.2;
  double max_x_m = 25, max_y_m = 25, max_z_m = 4.5;

  template <class V>
  void visit(V& v) {
    v.field("min_x_m", min_x_m, "exploration volume V, lower x", cfg::Range{-1e4, 1e4}, "m");
    v.field("min_y_m", min_y_m, "exploration volume V, lower y", cfg::Range{-1e4, 1e4}, "m");
    v.field("min_z_m", min_z_m, "exploration volume V, lower z", cfg::Range{-100, 100}, "m");
    v.field("max_x_m", max_x_m, "exploration volume V, upper x", cfg::Range{-1e4, 1e4}, "m");
    v.field("max_y_m", max_y_m, "exploration volume V, upper y", cfg::Range{-1e4, 1e4}, "m");
    v.field("max_z_m", max_z_m, "exploration volume V, upper z", cfg::Range{-100, 100}, "m");
  }
  std::string validate() const {
    if (max_x_m <= min_x_m || max_y_m <= min_y_m || max_z_m <= min_z_m)
      return "bounds: every max_*_m must exceed its min_*_m";
    return "";
  }
};

struct GridConfig {
  BoundsConfig bounds;
  double floor_z_m = 0.0;               // the floor the robot drives on
  double obstacle_min_height_m = 0.1;   // body band starts here above the floor (below: floor)
  double frontier_min_height_m = 0.1;   // frontier cells are tracked in this height band …
  double frontier_max_height_m = 2.0;   // … above the floor (above it frontiers are V_res)
  double frontier_bin_m = 0.5;          // frontier cells are queued per bin of this edge
  double verified_free_fraction = 0.5;  // a column is known free with no occupied band cell and
                                        // at least this share of its band cells free
  double tile_m = 2.0;                  // change-counting tiles (stale IG, pruning)

  template <class V>
  void visit(V& v) {
    v.section("bounds", bounds);
    v.field("floor_z_m", floor_z_m, "height of the floor", cfg::Range{-100, 100}, "m");
    v.field("obstacle_min_height_m", obstacle_min_height_m,
            "lowest obstacle height above the floor", cfg::Range{0.0, 1.0}, "m");
    v.field("frontier_min_height_m", frontier_min_height_m, "frontier band, lower edge",
            cfg::Range{0.0, 10.0}, "m");
    v.field("frontier_max_height_m", frontier_max_height_m, "frontier band, upper edge",
            cfg::Range{0.1, 20.0}, "m");
    v.field("frontier_bin_m", frontier_bin_m, "frontier queue bin edge", cfg::Range{0.1, 5.0}, "m");
    v.field("verified_free_fraction", verified_free_fraction,
            "share of a column's body band that must be free to count as known free",
            cfg::Range{0.0, 1.0}, "");
    v.field("tile_m", tile_m, "change-counting tile edge", cfg::Range{0.5, 20.0}, "m");
  }
  std::string validate() const {
    if (frontier_max_height_m <= frontier_min_height_m)
      return "frontier_max_height_m must exceed frontier_min_height_m";
    return "";
  }
};

// The robot as the grid sees it: the body band and the clearance radii of the three checks.
struct GridFootprint {
  double body_height_m = 0.7;
  double body_radius_m = 0.4;      // inscribed half-width + safe distance: edges (driving straight)
  double turn_radius_m = 0.68;     // circumscribed radius + safe distance: nodes (turning)
  double contact_radius_m = 0.25;  // half the body width: leaving a tight spot
};

enum class Clearance : int { Body = 0, Turn = 1, Contact = 2 };

class PlanningGrid {
 public:
  PlanningGrid(const GridConfig& config, const GridFootprint& footprint, double resolution_m);

  const GridConfig& config() const { return config_; }
  const GridFootprint& footprint() const { return footprint_; }
  double resolution() const { return res_; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }

  // Applies changes of the occupancy map (cells outside the bounds are ignored).
  void apply(std::span<const CellChange> changes);
  void apply(const CellChange& change);
  // Forgets everything (all unknown), e.g. before a rescan when the journal ran out.
  void clear();
  // From now on every column that turns occupied is appended here too, by its (x, y) indices
  // (nullptr: none recorded): a column that is occupied between two reads of the mirror and free
  // at both is seen so.
  void recordOccupiedColumns(std::vector<std::array<int, 2>>* sink) { occupied_sink_ = sink; }

  // --- cells (3D) --------------------------------------------------------------------------
  bool inBounds(int ix, int iy, int iz) const {
    return ix >= 0 && iy >= 0 && iz >= 0 && ix < nx_ && iy < ny_ && iz < nz_;
  }
  // Grid index of a map key (may be out of bounds).
  std::array<int, 3> local(const CellKey& k) const {
    return {k.x() - ox_, k.y() - oy_, k.z() - oz_};
  }
  Occupancy state(int ix, int iy, int iz) const {
    return inBounds(ix, iy, iz) ? static_cast<Occupancy>(cells_[index(ix, iy, iz)] & kStateMask)
                                : Occupancy::Unknown;
  }
  Occupancy state(const CellKey& k) const {
    const auto l = local(k);
    return state(l[0], l[1], l[2]);
  }
  bool isFrontier(int ix, int iy, int iz) const {
    return inBounds(ix, iy, iz) && (cells_[index(ix, iy, iz)] & kFrontierBit);
  }
  Vec3 center(int ix, int iy, int iz) const {
    return Vec3((ix + ox_ + 0.5) * res_, (iy + oy_ + 0.5) * res_, (iz + oz_ + 0.5) * res_);
  }
  std::array<int, 3> cellOf(const Vec3& W_p) const;

  // --- frontier bins -------------------------------------------------------------------------
  int numBins() const { return bnx_ * bny_ * bnz_; }
  int binOf(int ix, int iy, int iz) const;
  int binCount(int bin) const { return bin_count_[static_cast<std::size_t>(bin)]; }
  Vec3 binCenter(int bin) const;
  // xy of a bin's centre, for assigning bins to regions.
  Vec2 binCenter2(int bin) const {
    const Vec3 c = binCenter(bin);
    return Vec2(c.x(), c.y());
  }
  // Bins with frontier cells whose centre lies in the xy box [lo, hi).
  void binsIn(const Vec2& lo, const Vec2& hi, std::vector<int>& out) const;
  std::size_t numFrontierCells() const { return frontier_cells_; }

  // --- columns (2D) --------------------------------------------------------------------------
  bool inBounds2(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < nx_ && iy < ny_; }
  std::array<int, 2> columnOf(const Vec2& W_p) const;
  Vec2 columnCenter(int ix, int iy) const {
    return Vec2((ix + ox_ + 0.5) * res_, (iy + oy_ + 0.5) * res_);
  }
  // An occupied cell within the clearance radius of the column (out of bounds: blocked).
  bool blocked(int ix, int iy, Clearance c) const {
    return !inBounds2(ix, iy) || infl_[static_cast<int>(c)][index2(ix, iy)] > 0;
  }
  bool blockedAt(const Vec2& W_p, Clearance c) const {
    const auto k = columnOf(W_p);
    return blocked(k[0], k[1], c);
  }
  bool columnOccupied(int ix, int iy) const { return col_occ_[index2(ix, iy)] > 0; }
  // No occupied band cell and enough of the band free (the conservative "actual free space").
  bool columnKnownFree(int ix, int iy) const {
    if (!inBounds2(ix, iy)) return false;
    const std::size_t i = index2(ix, iy);
    return col_occ_[i] == 0 && (col_free_[i] >= min_free_cells_ || col_assumed_[i]);
  }
  bool knownFreeAt(const Vec2& W_p) const {
    const auto k = columnOf(W_p);
    return columnKnownFree(k[0], k[1]);
  }
  // Whether the straight segment a → b keeps the clearance everywhere; with `known_only`, every
  // column on it must also be known free (the conservative, non-AGC assumption).
  bool segmentClear(const Vec2& a, const Vec2& b, Clearance c, bool known_only) const;
  // Whether the body box (half extents half_l along yaw, half_w across, the safe distance
  // included) translated from a to b holding heading `yaw` — a legged base stepping sideways —
  // touches no column with an occupied band cell (or out of bounds); with `known_only`, every
  // column it touches must also be known free. Conservative: a column counts when its square
  // meets the box anywhere, and between samples 0.5 cell apart the box is a quarter cell larger.
  bool sweptBoxClear(const Vec2& a, const Vec2& b, double yaw, double half_l, double half_w,
                     bool known_only) const;
  // The share of the segment's length over columns that are not known free.
  double unknownShare(const Vec2& a, const Vec2& b) const;
  // Marks columns around p (radius r) as known free in the body band, e.g. the robot's start
  // footprint, which the sensor cannot see but the robot stands on.
  void assumeFreeDisc(const Vec2& W_p, double radius_m);
  // Marks the column of map key (key_x, key_y) as holding (or no longer holding) an obstacle
  // below the body band (mapping::LowObstacleSet): the column then counts as occupied.
  void setLowObstacle(int key_x, int key_y, bool blocked);
  bool lowObstacle(int ix, int iy) const { return inBounds2(ix, iy) && col_low_[index2(ix, iy)]; }

  // --- change tiles --------------------------------------------------------------------------
  int tilesX() const { return tnx_; }
  int tilesY() const { return tny_; }
  std::array<int, 2> tileOf(const Vec2& W_p) const;
  // Cumulative counts since construction: cells that became known / changed to or from
  // occupied, per tile.
  std::uint32_t tileKnownChanges(int tx, int ty) const {
    return tile_known_[static_cast<std::size_t>(ty * tnx_ + tx)];
  }
  std::uint32_t tileOccupiedChanges(int tx, int ty) const {
    return tile_occ_[static_cast<std::size_t>(ty * tnx_ + tx)];
  }

  // --- information gain ----------------------------------------------------------------------
  // Rays of a 360° sensor with a vertical field of view, each with the solid angle it stands
  // for, so that the unknown cells it crosses can be counted as a volume.
  struct RayTable {
    std::vector<Vec3> dirs;
    std::vector<double> solid_angle;
  };
  static RayTable makeRays(int azimuths, int elevations, double vfov_deg);
  // IG of a sensor at W_o: the estimated number of unknown cells in range and view (ray walk
  // stops at occupied cells and at the bounds). Appends to `bins` the frontier bins whose
  // frontier cells the rays cross from or into unknown space (sorted, unique).
  double informationGain(const Vec3& W_o, const RayTable& rays, double range_m,
                         std::vector<int>* bins) const;
  // First occupied cell between a and b (3D DDA), ignoring cells inside `ignore` (e.g. the
  // object being looked at); true when the line is unobstructed.
  bool lineOfSight(const Vec3& W_a, const Vec3& W_b, const Aabb3* ignore) const;

 private:
  static constexpr std::uint8_t kStateMask = 0x3;
  static constexpr std::uint8_t kFrontierBit = 0x4;

  std::size_t index(int ix, int iy, int iz) const {
    return (static_cast<std::size_t>(iz) * static_cast<std::size_t>(ny_) +
            static_cast<std::size_t>(iy)) *
               static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(ix);
  }
  std::size_t index2(int ix, int iy) const {
    return static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(ix);
  }
  bool inBand(int iz) const { return iz >= band_lo_ && iz <= band_hi_; }
  bool inFrontierBand(int iz) const { return iz >= fband_lo_ && iz <= fband_hi_; }
  void refreshFrontier(int ix, int iy, int iz);
  void setColumnOccupied(int ix, int iy, bool occupied);
  void bumpTile(std::vector<std::uint32_t>& tiles, int ix, int iy);

  GridConfig config_;
  GridFootprint footprint_;
  double res_;
  int ox_, oy_, oz_;  // key of cell (0, 0, 0)
  int nx_, ny_, nz_;
  std::vector<std::uint8_t> cells_;
  // Body band [band_lo_, band_hi_] and frontier band, as cell z indices.
  int band_lo_, band_hi_, fband_lo_, fband_hi_;
  int min_free_cells_;
  std::vector<std::uint8_t> col_occ_, col_free_, col_assumed_, col_low_;
  std::vector<std::array<int, 2>>* occupied_sink_ = nullptr;
  std::array<std::vector<std::uint16_t>, 3> infl_;
  std::array<std::vector<std::array<int, 2>>, 3> disc_;
  // Frontier bins.
  int bin_cells_, bnx_, bny_, bnz_;
  std::vector<std::int32_t> bin_count_;
  std::size_t frontier_cells_ = 0;
  // Tiles.
  int tile_cells_, tnx_, tny_;
  std::vector<std::uint32_t> tile_known_, tile_occ_;
};

}  // namespace vantage::planning
