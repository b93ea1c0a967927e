// Obstacles lower than the occupancy map's first cell above the floor: a whiteboard's foot, a
// cable duct, a pallet's lowest board. With 0.1 m cells the floor layer (z < 0.1) is occupied
// by the floor itself, so a 5 cm bar in it is invisible to the 3D map — but it stops a robot
// whose body clears the floor by 3 cm. This 2D layer of floor columns (same edge as the
// occupancy map) keeps, per column, the log-odds of a return in the low band
// [floor + min_height_m, floor + max_height_m): every return in the band raises it, every ray
// that crosses the band there without one lowers it (OctoMap's update, a return weighted
// more, clamped like OctoMap's), and a column is blocked while the odds are above even
// and returns came in at least min_hit_sweeps sweeps. Per ray, not per sweep: a wall's range
// noise spilling a few returns into the next column is outvoted by the rays crossing it. The
// planner treats blocked columns as occupied body-band columns; the SAESM and the safety task
// test the body's footprint against them.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/common/config_fields.h"
#include "core/geometry/types.h"

namespace vantage::mapping {

struct LowObstacleConfig {
  // Returns at least this far above the floor count as an obstacle. < 0: from the robot, its
  // ground clearance plus 0.01 m; when that is not below max_height_m the layer is off (a
  // robot that steps over everything lower than the 3D map's body band, e.g. Spot).
  double min_height_m = -1.0;
  double max_height_m = 0.1;  // where the 3D map's body band starts (planning obstacle height)
  double floor_z_m = 0.0;
  double max_range_m = 6.0;  // horizontal range of the returns that update the layer
  int min_hit_sweeps = 2;    // blocked only after returns in this many sweeps
  // A return counts more than in the occupancy map (0.7): a 3 cm bar fills a third of a 0.1 m
  // column, and the rays crossing the rest of it must not outvote it. (A wall's face within
  // ~1 cm of a column edge then spills its range noise into the next column.)
  double prob_hit = 0.8;
  double prob_miss = 0.4;     // as the occupancy map
  double clamp_min = 0.1192;  // OctoMap's clamping thresholds
  double clamp_max = 0.971;

  template <class V>
  void visit(V& v) {
    v.field("min_height_m", min_height_m,
            "lowest obstacle above the floor (< 0: robot ground clearance + 0.01 m)",
            cfg::Range{-1, 1}, "m");
    v.field("max_height_m", max_height_m, "top of the low band (the 3D map covers above)",
            cfg::Range{0, 1}, "m");
    v.field("floor_z_m", floor_z_m, "height of the floor", cfg::Range{-100, 100}, "m");
    v.field("max_range_m", max_range_m, "horizontal range of the returns used",
            cfg::Range{0.5, 100}, "m");
    v.field("min_hit_sweeps", min_hit_sweeps, "sweeps with a return before a column blocks",
            cfg::Range{1, 100}, "");
    v.field("prob_hit", prob_hit, "probability update of a return in the band", cfg::Range{0.5, 1},
            "");
    v.field("prob_miss", prob_miss, "probability update of a ray crossing the band",
            cfg::Range{0, 0.5}, "");
    v.field("clamp_min", clamp_min, "lower clamping probability", cfg::Range{0.001, 0.5}, "");
    v.field("clamp_max", clamp_max, "upper clamping probability", cfg::Range{0.5, 0.999}, "");
  }
  std::string validate() const {
    if (max_height_m <= 0.0) return "max_height_m must be above the floor";
    return "";
  }
  // The band's lower edge for a robot with this ground clearance (min_height_m when set).
  double resolvedMinHeight(double ground_clearance_m) const {
    return min_height_m >= 0.0 ? min_height_m : ground_clearance_m + 0.01;
  }
};

// Column index of a world point on a grid of edge `res` (the occupancy map's keys in x, y).
struct ColumnKey {
  int x = 0, y = 0;
  std::int64_t packed() const {
    return (static_cast<std::int64_t>(x) << 32) | static_cast<std::uint32_t>(y);
  }
  static ColumnKey unpack(std::int64_t p) {
    return {static_cast<int>(p >> 32), static_cast<int>(static_cast<std::uint32_t>(p))};
  }
  bool operator==(const ColumnKey&) const = default;
};

// The blocked columns at one moment: immutable, shared by snapshots.
class LowObstacleSet {
 public:
  LowObstacleSet() = default;
  LowObstacleSet(double resolution_m, double floor_z_m, std::uint64_t version,
                 std::vector<std::int64_t> sorted_packed);

  double resolution() const { return res_; }
  double floorZ() const { return floor_z_m_; }
  std::uint64_t version() const { return version_; }
  std::size_t size() const { return packed_.size(); }
  bool empty() const { return packed_.empty(); }
  bool blocked(int ix, int iy) const;
  ColumnKey columnOf(const Vec2& W_p) const;
  Vec2 centerOf(const ColumnKey& k) const { return Vec2((k.x + 0.5) * res_, (k.y + 0.5) * res_); }
  // Sorted packed keys (ColumnKey::packed), for diffs.
  const std::vector<std::int64_t>& packed() const { return packed_; }

 private:
  double res_ = 0.1;
  double floor_z_m_ = 0.0;
  std::uint64_t version_ = 0;
  std::vector<std::int64_t> packed_;
};

class LowObstacleMap {
 public:
  // `ground_clearance_m` resolves an automatic min_height_m.
  LowObstacleMap(const LowObstacleConfig& config, double resolution_m, double ground_clearance_m);

  // Off for a robot that clears everything below the band.
  bool enabled() const { return min_h_ < max_h_; }
  double minHeight() const { return min_h_; }
  double maxHeight() const { return max_h_; }

  // One sweep: ray i from W_origins[i] to W_points[i]. Returns how many columns changed from
  // free to blocked or back.
  std::size_t integrate(std::span<const Vec3f> W_origins, std::span<const Vec3f> W_points);

  // The blocked columns now (the same shared set until one changes).
  std::shared_ptr<const LowObstacleSet> snapshot() const { return set_; }
  std::uint64_t version() const { return set_->version(); }
  // Log-odds of a column (0 when never seen) and the sweeps with a return in it (saturating).
  std::pair<float, int> evidence(const ColumnKey& k) const;

 private:
  struct Cell {
    float logodds = 0.0f;
    std::uint8_t hit_sweeps = 0;
    bool blocked = false;
  };
  struct Tally {
    std::uint16_t hits = 0, misses = 0;
  };
  void mark(int ix, int iy, bool hit);

  LowObstacleConfig config_;
  double res_, inv_res_;
  double min_h_, max_h_;
  float l_hit_, l_miss_, l_min_, l_max_;
  std::unordered_map<std::int64_t, Cell> cells_;
  // Per-sweep scratch: a square window of columns around the sweep's first origin, the returns
  // and the crossings of each column, and the columns touched.
  int win_x0_ = 0, win_y0_ = 0, win_n_ = 0;
  std::vector<Tally> window_;
  std::vector<std::int32_t> touched_;
  std::shared_ptr<const LowObstacleSet> set_;
};

}  // namespace vantage::mapping
