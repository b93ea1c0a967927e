// The dense point cloud of §IV-B: every registered return is filed in the 0.1 m voxel it falls
// in. A voxel keeps a uniform sample (reservoir) of at most K of its points, each quantised to
// 10 bits per axis relative to the voxel, so memory per voxel is bounded whatever the dwell time.
//
// Raw points rather than per-sub-cell running means: 3D bins split the range noise along the
// surface normal, so the means of the outer bins are as far off as their points and every bin
// counts once (on a plane with σ = 1.5 cm: 1.5–2.3 cm mean error for 2 cm bins, 1.15 cm for raw
// points). Noise is removed on extraction instead, by projecting planar voxels onto their plane.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/common/config_fields.h"
#include "core/geometry/types.h"
#include "core/mapping/occupancy_map.h"
#include "core/mapping/registered_scan.h"

namespace vantage::mapping {

struct DenseCloudConfig {
  double resolution_m = 0.1;      // voxel edge; the object models' lattice (same edge)
  int max_points_per_voxel = 96;  // K: reservoir size (≈1 point per cm² of a 10 × 10 cm patch)
  int min_points_per_voxel = 3;   // voxels that saw fewer returns are left out of extraction
  double min_range_m = 0.3;       // returns closer than this (the robot itself) are not stored
  double max_range_m = 8.0;       // effective range: farther returns are not stored
  std::uint64_t seed = 1;         // reservoir sampling; same seed + same input = same cloud
  // Extraction removes range noise: a voxel whose kept points are planar (smallest over middle
  // eigenvalue of their covariance at most this) has them moved onto their plane. 0 = raw.
  double planarity = 0.35;

  template <class V>
  void visit(V& v) {
    v.field("resolution_m", resolution_m, "dense cloud voxel edge", cfg::Range{0.02, 1}, "m");
    v.field("max_points_per_voxel", max_points_per_voxel,
            "points kept per voxel (uniform sample of all its returns)", cfg::Range{1, 4096},
            "points");
    v.field("min_points_per_voxel", min_points_per_voxel,
            "voxels with fewer returns are filtered out on extraction", cfg::Range{1, 1e6},
            "points");
    v.field("min_range_m", min_range_m, "closest return stored", cfg::Range{0, 10}, "m");
    v.field("max_range_m", max_range_m, "farthest return stored", cfg::Range{0.5, 200}, "m");
    v.field("seed", seed, "seed of the reservoir sampling", cfg::Range{0, 1e15}, "");
    v.field("planarity", planarity,
            "extraction: project a voxel's points onto their plane below this eigenvalue ratio "
            "(0 = raw points)",
            cfg::Range{0, 1}, "");
  }
  std::string validate() const {
    return min_range_m < max_range_m ? "" : "min_range_m must be below max_range_m";
  }
};

struct DenseExtractOptions {
  int min_points_per_voxel = -1;  // -1: the config's
  int max_points_per_voxel = 0;   // 0: every kept point; else this many, spread over arrivals
  double planarity = -1.0;        // -1: the config's; 0: raw points (see DenseCloudConfig)
};

// Moves the points onto their least-squares plane when they are planar enough (see
// DenseCloudConfig::planarity) and there are at least 8 of them; returns whether it did.
bool projectOntoPlane(std::span<Vec3f> points, double planarity);

class DenseCloud {
 public:
  explicit DenseCloud(const DenseCloudConfig& config = {});
  ~DenseCloud();
  DenseCloud(DenseCloud&&) noexcept;
  DenseCloud& operator=(DenseCloud&&) noexcept;

  const DenseCloudConfig& config() const { return config_; }

  // Files the scan's returns within [min_range_m, max_range_m].
  void insert(const RegisteredScan& scan);
  // Files points as they are (no range filter).
  void insert(std::span<const Vec3f> W_points);

  std::size_t numVoxels() const { return num_voxels_; }
  std::uint64_t numInserted() const { return inserted_; }
  std::size_t numStored() const;
  // Every heap byte the cloud holds (blocks, voxel pages, counters, the block index), allocator
  // headers included as 16 bytes per allocation.
  std::size_t memoryBytes() const;

  CellKey keyOf(const Vec3& W_p) const;
  // Returns filed in a voxel (all of them, not only the kept sample); 0 for an empty voxel.
  std::uint32_t seen(const CellKey& key) const;
  // The kept points of a voxel, decoded.
  std::vector<Vec3f> points(const CellKey& key) const;

  // Visits every voxel with at least `min_points` returns in a deterministic order (the order in
  // which voxel blocks were first touched), with its kept points decoded.
  void forEachVoxel(int min_points,
                    const std::function<void(const CellKey& key, std::uint32_t seen,
                                             std::span<const Vec3f> points)>& fn) const;

  // The points of the voxels passing the filter (and `keep`, when given).
  std::vector<Vec3f> extract(const DenseExtractOptions& options = {},
                             const std::function<bool(const CellKey&)>& keep = {}) const;

 private:
  struct Block;
  struct InsertCursor {
    std::uint64_t block_key = 0;
    Block* block = nullptr;  // the block of the previous return: consecutive returns share it
  };
  void insertPoint(const Vec3f& W_p, InsertCursor& cursor);
  std::uint32_t* voxelData(std::uint32_t voxel);
  const std::uint32_t* voxelData(std::uint32_t voxel) const;
  std::uint32_t newVoxel();
  Block* block(std::uint64_t block_key, const CellKey& block_coord);

  DenseCloudConfig config_;
  double inv_res_;
  std::uint32_t stride_;  // K: quantised points per voxel in the pages
  std::vector<std::unique_ptr<Block>> blocks_;
  std::unordered_map<std::uint64_t, std::uint32_t> block_index_;
  std::vector<std::unique_ptr<std::uint32_t[]>> pages_;
  std::vector<std::uint32_t> seen_;  // per voxel: returns filed
  std::size_t num_voxels_ = 0;
  std::uint64_t inserted_ = 0;
  std::uint64_t rng_;
};

}  // namespace vantage::mapping
