// The occupancy map (§III-B environment model): log-odds voxels at 0.1 m with OctoMap's
// update semantics, stored as hashed dense blocks so that a full 128 × 1024 scan integrates
// well inside the sensor period. It is the map the planner explores and the safety task checks.
//
// CONTRACT shared by mapping, planning and firmware. Implementations may add members; the
// declarations below are what other areas rely on.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/common/config_fields.h"
#include "core/geometry/aabb.h"
#include "core/geometry/types.h"

namespace vantage::mapping {

enum class Occupancy : std::uint8_t { Unknown = 0, Free = 1, Occupied = 2 };

using CellKey = Eigen::Vector3i;  // integer cell index: floor(W_p / resolution)

struct CellKeyHash {
  std::size_t operator()(const CellKey& k) const noexcept {
    return (static_cast<std::size_t>(k.x()) * 73856093u) ^
           (static_cast<std::size_t>(k.y()) * 19349663u) ^
           (static_cast<std::size_t>(k.z()) * 83492791u);
  }
};

struct OccupancyConfig {
  double resolution_m = 0.1;
  double prob_hit = 0.7;      // OctoMap default
  double prob_miss = 0.4;     // OctoMap default
  double clamp_min = 0.1192;  // OctoMap default clamping thresholds
  double clamp_max = 0.971;
  double occupied_threshold = 0.5;  // occupied above, free below (at exactly 0.5: unknown)
  double max_range_m = 8.0;         // effective mapping range: longer rays clear up to it only
  double min_range_m = 0.3;         // returns closer than this (the robot itself) are ignored
  std::size_t journal_capacity = 1 << 22;  // cell changes kept for changesSince()

  template <class V>
  void visit(V& v) {
    v.field("resolution_m", resolution_m, "voxel edge", cfg::Range{0.02, 1.0}, "m");
    v.field("prob_hit", prob_hit, "hit probability", cfg::Range{0.5001, 0.999}, "");
    v.field("prob_miss", prob_miss, "miss probability", cfg::Range{0.001, 0.4999}, "");
    v.field("clamp_min", clamp_min, "lower clamping probability", cfg::Range{0.001, 0.5}, "");
    v.field("clamp_max", clamp_max, "upper clamping probability", cfg::Range{0.5, 0.999}, "");
    v.field("occupied_threshold", occupied_threshold, "occupied above this probability",
            cfg::Range{0.01, 0.99}, "");
    v.field("max_range_m", max_range_m, "effective mapping range", cfg::Range{0.5, 200}, "m");
    v.field("min_range_m", min_range_m, "returns closer than this are ignored", cfg::Range{0, 5},
            "m");
    v.field("journal_capacity", journal_capacity, "cell changes kept for readers",
            cfg::Range{1024, 1e9}, "cells");
  }
  std::string validate() const {
    if (clamp_min >= clamp_max) return "clamp_min must be below clamp_max";
    if (min_range_m >= max_range_m) return "min_range_m must be below max_range_m";
    return "";
  }
};

struct CellChange {
  CellKey key;
  Occupancy before;
  Occupancy after;
};

class OccupancyMap {
 public:
  explicit OccupancyMap(const OccupancyConfig& config = {});
  ~OccupancyMap();
  OccupancyMap(const OccupancyMap&);             // deep copy of the blocks' contents (shared
  OccupancyMap& operator=(const OccupancyMap&);  // copy-on-write underneath)

  const OccupancyConfig& config() const;
  double resolution() const;

  // Integrates one scan. Ray i runs from W_origins[i] to W_points[i] (world frame; origins
  // differ per column because the sensor moves during a sweep). Every cell a ray crosses gets
  // a miss, the end cell a hit; a ray longer than max_range_m clears up to max_range_m and
  // marks nothing. Within one scan each cell is updated at most once, a hit winning over a
  // miss (OctoMap insertPointCloud semantics).
  void insertScan(std::span<const Vec3f> W_origins, std::span<const Vec3f> W_points);

  Occupancy state(const CellKey& key) const;
  Occupancy stateAt(const Vec3& W_p) const { return state(keyOf(W_p)); }
  // Log-odds of a known cell; 0 for unknown cells.
  float logOdds(const CellKey& key) const;
  CellKey keyOf(const Vec3& W_p) const;
  Vec3 centerOf(const CellKey& key) const;

  // Incremented by every insertScan() (and any other change).
  std::uint64_t version() const;
  // Appends the cells whose state changed after `version` (oldest first) and returns true; if
  // the journal no longer reaches back that far returns false (the reader must rescan).
  bool changesSince(std::uint64_t version, std::vector<CellChange>& out) const;

  // A consistent read-only copy for another thread (O(number of blocks), copy-on-write).
  std::shared_ptr<const OccupancyMap> snapshot() const;

  // A free cell with at least one unknown 6-neighbour.
  bool isFrontier(const CellKey& key) const;
  // Walks the cells from a to b (3D DDA); returns the first cell whose state is in `stop_mask`
  // (bit i = Occupancy(i)), or nullopt when none is met.
  std::optional<CellKey> firstAlong(const Vec3& W_a, const Vec3& W_b, unsigned stop_mask) const;

  std::size_t numFree() const;
  std::size_t numOccupied() const;
  Aabb3 knownBounds() const;
  // Calls fn(key, state) for every known cell, in an unspecified but deterministic order.
  void forEachKnown(const std::function<void(const CellKey&, Occupancy)>& fn) const;

  // Writes the map as an OctoMap binary tree (.bt) to `out`, loadable by octovis.
  void writeBinaryOctomap(std::ostream& out) const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace vantage::mapping
