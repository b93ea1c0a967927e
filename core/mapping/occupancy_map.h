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
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/common/config_fields.h"
#include "core/geometry/aabb.h"
#include "core/geometry/types.h"
#include "core/mapping/voxel_ray.h"

namespace vantage::mapping {

enum class Occupancy : std::uint8_t { Unknown = 0, Free = 1, Occupied = 2 };
static_assert(static_cast<int>(Occupancy::Free) == 1 && static_cast<int>(Occupancy::Occupied) == 2,
              "Accessor::state() computes the state arithmetically");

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
  // Scratch grid one scan is marked into before it is applied (1 byte per cell). A scan whose
  // rays span a larger box is processed in several windows with the same result.
  std::size_t scan_window_cells = 1 << 24;
  // Walk four rays at once with AVX2 where the CPU has it (same cells as the portable walk;
  // off only to test or measure the portable walk).
  bool use_simd = true;
  // One ray per end cell and scan: of the rays ending in one cell, the one of least
  // discretizeRank() is kept (a fresh draw every scan, so a robot standing still clears, over a
  // few scans, everything its rays cross). A dense sweep ends tens of returns in a close
  // surface cell; the same cells end up occupied, and since the kept rays are a subset of the
  // scan's, nothing is cleared that the full scan would not clear (octomap's
  // insertPointCloud(discretize = true) casts to the cell centre instead, which can clear a
  // thin obstacle no real ray crossed). Off = every ray.
  bool discretize = false;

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
    v.field("discretize", discretize, "one ray per end cell and scan");
    v.field("scan_window_cells", scan_window_cells, "scratch grid of one scan insertion",
            cfg::Range{512, 1e9}, "cells");
  }
  std::string validate() const {
    if (clamp_min >= clamp_max) return "clamp_min must be below clamp_max";
    if (min_range_m >= max_range_m) return "min_range_m must be below max_range_m";
    return "";
  }
};

// discretize: the draw of ray `ray` (its index in the insertScan() call) for its end cell in
// the scan that makes the map's version `scan_version`; of the rays ending in a cell (hits and
// rays cut at max_range_m counted apart) the least draw is kept, the earlier on a tie.
std::uint32_t discretizeRank(std::uint64_t scan_version, std::size_t ray);

// What the last insertScan() did, for benchmarks and the mapping task's status.
struct ScanStats {
  std::size_t rays = 0;           // rays given
  std::size_t skipped = 0;        // non-finite, shorter than min_range_m or off the grid
  std::size_t merged = 0;         // discretize: rays dropped for ending in a cell already cast
  std::size_t truncated = 0;      // longer than max_range_m (cleared up to it)
  std::size_t windows = 0;        // scratch windows walked (1 for a normal scan)
  std::size_t direct_rays = 0;    // rays too long for any window, walked cell by cell
  std::size_t cells_walked = 0;   // free-cell steps over all rays (before deduplication)
  std::size_t cells_updated = 0;  // distinct cells updated (after deduplication)
  std::size_t changes = 0;        // cells whose state changed
};

struct CellChange {
  CellKey key;
  Occupancy before;
  Occupancy after;
};

// Storage: cells live in dense blocks of 8 × 8 × 8 (one float log-odds each, NaN = unknown)
// found through a flat open-addressing hash table. Blocks are shared copy-on-write between a map
// and its copies/snapshots, so snapshot() costs O(blocks) and later scans copy only the blocks
// they change.
//
// Threads: const members never mutate anything (no hidden caches), so any number of threads may
// query one map at once; insertScan() needs exclusive access, which is why the planner and the
// safety task read snapshot()s while mapping goes on. The mapping thread takes the snapshot
// (it is a read of the live map) and hands it over, e.g. through a latest-value channel.
//
// Costs, thread CPU time on this 2-core development VM (tests/bench/mapping_occupancy_bench.cpp,
// 128 × 1024 scan of a furnished room, 0.1 m, 8 m, ~9.4 M cell steps, 314 k distinct cells):
//   insertScan        16–20 ms on known ground, 25–34 ms on new ground (first-touch page
//                     faults of the new blocks dominate the difference); OctoMap 1.9.7's
//                     insertPointCloud: ~500 ms on the same scan (≈ 24× slower)
//   snapshot()        ~20 µs for 1.4 k blocks (O(blocks): one reference count each)
//   state(key)        ~8 ns at random (one hash probe + one load)
//   Accessor::state   ~2 ns per cell over a neighbourhood in x-fastest order
//   VoxelRay + Accessor (information gain rays)  ~6 ns per cell
//   firstAlong        ~160 ns for a 2 m edge
//   isFrontier        7 state() look-ups; frontierCells() ~8 ms for 490 k known cells
class OccupancyMap {
 public:
  static constexpr int kBlockShift = 3;  // blocks of 2^3 = 8 cells per axis
  static constexpr int kBlockSize = 1 << kBlockShift;
  static constexpr int kBlockCells = kBlockSize * kBlockSize * kBlockSize;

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
  // miss (OctoMap insertPointCloud semantics). Rays shorter than min_range_m and rays with a
  // non-finite or out-of-grid end are skipped. Throws std::invalid_argument when the two spans
  // differ in length.
  void insertScan(std::span<const Vec3f> W_origins, std::span<const Vec3f> W_points);
  const ScanStats& lastScanStats() const;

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
  // A cell that changed in several scans appears once per change.
  bool changesSince(std::uint64_t version, std::vector<CellChange>& out) const;
  // The oldest version changesSince() can still answer for.
  std::uint64_t journalFloor() const;

  // A consistent read-only copy for another thread (O(number of blocks), copy-on-write).
  std::shared_ptr<const OccupancyMap> snapshot() const;

  // A free cell with at least one unknown 6-neighbour.
  bool isFrontier(const CellKey& key) const;
  // Every frontier cell (optionally only those whose centre lies in W_box), in the
  // deterministic order of forEachKnown().
  std::vector<CellKey> frontierCells() const;
  std::vector<CellKey> frontierCells(const Aabb3& W_box) const;
  // Walks the cells from a to b (3D DDA); returns the first cell whose state is in `stop_mask`
  // (bit i = Occupancy(i)), or nullopt when none is met. Both end cells are included.
  std::optional<CellKey> firstAlong(const Vec3& W_a, const Vec3& W_b, unsigned stop_mask) const;

  std::size_t numFree() const;
  std::size_t numOccupied() const;
  std::size_t numBlocks() const;
  // Heap bytes of the blocks and the table (not the journal).
  std::size_t memoryBytes() const;
  // Box of the known cells (their outer faces); empty when nothing is known.
  Aabb3 knownBounds() const;
  // Calls fn(key, state) for every known cell, in an unspecified but deterministic order.
  void forEachKnown(const std::function<void(const CellKey&, Occupancy)>& fn) const;
  // States of many cells at once (out.size() must equal keys.size()); uses an Accessor.
  void states(std::span<const CellKey> keys, std::span<Occupancy> out) const;

  // Writes the map as an OctoMap binary tree (.bt) to `out`, loadable by octovis.
  void writeBinaryOctomap(std::ostream& out) const;

  // Fast repeated point queries: remembers the block of the previous query, so runs of nearby
  // cells (a ray, a neighbourhood) cost a compare and a load each. One per thread; it must not
  // outlive the map, and insertScan() on the map invalidates it (it may hold a block the scan
  // replaces): use it on a snapshot while mapping goes on.
  class Accessor {
   public:
    explicit Accessor(const OccupancyMap& map);
    Occupancy state(const CellKey& key) {
      // Branch-free: Occupied = 2, Free = 1, Unknown = 0 (NaN and the threshold itself).
      const float lo = logOddsOrNan(key);
      return static_cast<Occupancy>(2 * (lo > threshold_) + (lo < threshold_));
    }
    // NaN for unknown cells.
    float logOddsOrNan(const CellKey& key) {
      const Eigen::Vector3i block(key.x() >> kBlockShift, key.y() >> kBlockShift,
                                  key.z() >> kBlockShift);
      if (block != block_) {
        block_ = block;
        cells_ = map_->blockCells(block);
      }
      if (cells_ == nullptr) return std::numeric_limits<float>::quiet_NaN();
      constexpr int kMask = kBlockSize - 1;
      return cells_[(key.x() & kMask) | ((key.y() & kMask) << kBlockShift) |
                    ((key.z() & kMask) << (2 * kBlockShift))];
    }

   private:
    const OccupancyMap* map_;
    float threshold_;
    Eigen::Vector3i block_;  // starts at a value no key's block can take
    const float* cells_ = nullptr;
  };
  Accessor accessor() const { return Accessor(*this); }

 private:
  struct Impl;
  explicit OccupancyMap(std::shared_ptr<Impl> impl);
  // The cells of a block (kBlockCells floats, x fastest), or nullptr when it does not exist.
  const float* blockCells(const Eigen::Vector3i& block) const;

  std::shared_ptr<Impl> impl_;
};

}  // namespace vantage::mapping
