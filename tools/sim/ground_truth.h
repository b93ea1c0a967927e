// Ground truth of a scene for one set of mission settings (§III-B, DESIGN.md "Figures"):
//  - the observable voxels V \ V_res at the map resolution: poses reachable by the robot's
//    footprint from the start (flood fill over free floor in (x, y, heading)), and the voxels
//    that LiDAR rays from a dense sampling of those poses cross or hit within the effective range;
//  - per target object: instance id, label, box, and which of the M sectors are expected: a
//    valid detection of the object can be taken from a reachable pose inside the sector. From
//    the camera's and the LiDAR's mounts on a body there (at one of view_headings headings), the
//    camera sees a share of the object's surface samples, the detector gets at least its fewest
//    pixels of it, and the LiDAR at least the fewest returns that fusion measures from: on the
//    object above the floor's ground band, and seen by the camera too (under its mask);
//  - surface point clouds with normals sampled from the meshes (≤ 1 cm spacing) for every target
//    and for the background, restricted to observable voxels. The background is a uniform random
//    subsample when the full density would exceed max_background_points (its keep fraction is
//    recorded): completeness estimated on it is unbiased, and distances to the surface should be
//    taken point-to-plane with the normals.
// Computed once and cached on disk by a hash of every input (world geometry, settings, version).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/config_fields.h"
#include "core/geometry/aabb.h"
#include "core/geometry/sectors.h"
#include "core/geometry/types.h"
#include "core/sensors/panorama.h"
#include "tools/sim/world.h"

namespace vantage::sim {

struct GroundTruthConfig {
  double resolution_m = 0.1;         // voxel edge (the occupancy map's)
  double effective_range_m = 8.0;    // mission's effective mapping range
  double safe_distance_m = 0.1;      // footprint inflation for reachability
  double floor_resolution_m = 0.05;  // reachability grid
  int headings = 16;                 // heading bins over [0, π) (the footprint is symmetric)
  double pose_spacing_m = 1.0;       // sensor pose sampling of the reachable area
  int rays_azimuth = 720;
  int rays_elevation = 64;
  double sector_pose_spacing_m = 0.25;
  int visibility_samples = 160;       // object surface samples tested per candidate pose
  double min_visible_fraction = 0.1;  // share of them that must be seen
  // LiDAR returns on the object (within the effective range) a sector's pose must get: fusion's
  // fewest points of a measurement (mapping.fusion.min_points, which a mission hands down).
  int min_lidar_points = 10;
  // Returns lower than this above the floor do not count: fusion takes them for the floor
  // (mapping.fusion.ground_height_m, which a mission hands down).
  double ground_height_m = 0.05;
  int view_headings = 8;  // body headings tried per candidate place, the first facing the object
  double surface_spacing_m = 0.01;  // mean spacing of surface samples
  int max_background_points = 3'000'000;
  SectorConfig sectors;

  template <class V>
  void visit(V& v) {
    v.field("resolution_m", resolution_m, "voxel edge", cfg::Range{0.02, 1}, "m");
    v.field("effective_range_m", effective_range_m, "effective mapping range", cfg::Range{0.5, 200},
            "m");
    v.field("safe_distance_m", safe_distance_m, "footprint inflation", cfg::Range{0, 2}, "m");
    v.field("floor_resolution_m", floor_resolution_m, "reachability grid cell",
            cfg::Range{0.01, 0.5}, "m");
    v.field("headings", headings, "heading bins over 180 deg", cfg::Range{1, 64}, "");
    v.field("pose_spacing_m", pose_spacing_m, "sensor pose sampling", cfg::Range{0.1, 10}, "m");
    v.field("rays_azimuth", rays_azimuth, "rays per pose in azimuth", cfg::Range{16, 8192}, "");
    v.field("rays_elevation", rays_elevation, "rays per pose in elevation", cfg::Range{2, 1024},
            "");
    v.field("sector_pose_spacing_m", sector_pose_spacing_m, "candidate pose spacing in sectors",
            cfg::Range{0.05, 5}, "m");
    v.field("visibility_samples", visibility_samples, "surface samples per visibility test",
            cfg::Range{4, 10000}, "");
    v.field("min_visible_fraction", min_visible_fraction, "share that must be seen",
            cfg::Range{0.001, 1}, "");
    v.field("min_lidar_points", min_lidar_points,
            "LiDAR returns on the object a sector's pose must get (fusion's min_points)",
            cfg::Range{0, 1e6}, "");
    v.field("ground_height_m", ground_height_m,
            "returns lower above the floor do not count (fusion's ground_height_m)",
            cfg::Range{0, 2}, "m");
    v.field("view_headings", view_headings, "body headings tried per candidate place",
            cfg::Range{1, 64}, "");
    v.field("surface_spacing_m", surface_spacing_m, "surface sample spacing",
            cfg::Range{0.001, 0.5}, "m");
    v.field("max_background_points", max_background_points, "background subsample cap",
            cfg::Range{1000, 1e9}, "");
    v.section("sectors", sectors);
  }
};

// Everything ground truth depends on besides the world.
struct GroundTruthSettings {
  GroundTruthConfig config;
  double body_length_m = 0.99, body_width_m = 0.67;  // footprint
  double body_height_m = 0.8, ground_clearance_m = 0.1;
  double sensor_height_m = 0.8;  // LiDAR origin above the floor
  double camera_height_m = 0.9;
  double fov_up_deg = 21.0, fov_down_deg = 21.9;  // LiDAR vertical field of view
  // What a sector's detection needs (the mounts' roll and pitch are taken as 0, as on every
  // profile; the panorama is 360°, so the camera's yaw does not matter).
  Vec2 camera_xy_m = Vec2::Zero();  // camera mount on the body, x forward, y left
  Vec2 lidar_xy_m = Vec2::Zero();   // LiDAR mount
  PanoramaModel panorama;           // the camera's image
  double camera_max_range_m = 60.0;
  int min_pixels = 40;                     // the detector's smallest detectable instance
  std::vector<double> beam_altitudes_deg;  // LiDAR beams; empty: 128 evenly over the FOV
  int lidar_columns = 1024;                // columns per rotation
  double lidar_min_range_m = 0.3;
};

// A dense bit grid over the world bounds, indexed by CellKey = floor(W_p / resolution).
class VoxelSet {
 public:
  VoxelSet() = default;
  VoxelSet(const Vec3i& min_key, const Vec3i& dims);
  bool contains(const Vec3i& key) const;
  void insert(const Vec3i& key);
  std::size_t size() const;           // number of members
  void merge(const VoxelSet& other);  // same grid
  const Vec3i& minKey() const { return min_key_; }
  const Vec3i& dims() const { return dims_; }
  std::vector<std::uint64_t>& words() { return bits_; }
  const std::vector<std::uint64_t>& words() const { return bits_; }
  template <class F>
  void forEach(F&& f) const;  // f(key) for each member, in index order

  // Linear index, or -1 outside.
  std::int64_t index(const Vec3i& k) const {
    const Vec3i l = k - min_key_;
    if ((l.array() < 0).any() || (l.array() >= dims_.array()).any()) return -1;
    return (static_cast<std::int64_t>(l.z()) * dims_.y() + l.y()) * dims_.x() + l.x();
  }

 private:
  Vec3i min_key_ = Vec3i::Zero();
  Vec3i dims_ = Vec3i::Zero();
  std::vector<std::uint64_t> bits_;
};

struct GroundTruthObject {
  int instance = kNoInstance;
  std::string name;
  std::string label;
  Aabb3 W_box;
  std::vector<std::uint8_t> sector_expected;  // [M] 1 = a reachable pose inside sees it
  // [M] for an expected sector, the first reachable pose found that sees it (x, y) and how many of
  // the visibility samples it sees (of sector_samples); NaN and 0 for one not expected.
  std::vector<Vec2> sector_witness;
  std::vector<std::uint16_t> sector_witness_seen;
  // [M] the witness's camera pixels and LiDAR returns on the object (its whole counts).
  std::vector<std::uint16_t> sector_witness_pixels, sector_witness_returns;
  int sector_samples = 0;              // visibility samples tried per pose
  std::vector<Vec3f> points, normals;  // observable surface samples
};

struct GroundTruth {
  std::uint64_t key = 0;
  double resolution_m = 0.1;
  VoxelSet observable;           // V \ V_res (free and occupied)
  VoxelSet observable_occupied;  // the observable voxels that hold a surface
  // Reachable floor: cell (r, c) covers x in [origin_x + c·res, +res), y likewise.
  double floor_resolution_m = 0.05, floor_origin_x = 0, floor_origin_y = 0;
  int floor_cols = 0, floor_rows = 0;
  std::vector<std::uint8_t> reachable;  // [rows * cols]
  std::vector<GroundTruthObject> objects;
  std::vector<Vec3f> background_points, background_normals;
  double background_keep_fraction = 1.0;  // uniform subsample share of the full density
  double surface_spacing_m = 0.01;
  std::size_t sensor_poses = 0;
  double compute_seconds = 0;
  bool from_cache = false;

  bool isReachable(double x, double y) const;
  std::size_t reachableCells() const;
  int expectedSectors() const;
};

// The reachable floor of a world for a footprint (stage 1 of ground truth, cheap on its own).
struct ReachableFloor {
  double resolution_m = 0.05, origin_x = 0, origin_y = 0;
  int cols = 0, rows = 0;
  std::vector<std::uint8_t> reachable;  // any heading
  bool start_free = false;
};
ReachableFloor computeReachableFloor(const World& world, const GroundTruthSettings& s);

// What a detection of target `id` needs, counted as the sector test counts it (up to `need`):
// - the pixels of it in the panorama taken at C with the image's x axis along `yaw`, as the
//   simulated camera renders them (rays through pixel centres, to max_range);
int panoramaPixels(const World& world, const PanoramaModel& pm, const Vec3& C, double yaw, int id,
                   double max_range, int need);
// - the LiDAR returns on it from S (`columns` azimuths per turn, one ray per beam altitude,
//   ranges in [min_range, max_range]) that lie above the ground band (z ≥ ground_z: fusion takes
//   what lies lower for the floor) and that the camera at C sees too: its ray to the return
//   meets the object first, so the return falls under the object's mask, as fusion needs it to.
int fusableReturns(const World& world, const Vec3& S, const Vec3& C,
                   const std::vector<double>& altitudes_rad, int columns, int id, double ground_z,
                   double min_range, double max_range, int need);

std::uint64_t groundTruthKey(const World& world, const GroundTruthSettings& s);
GroundTruth computeGroundTruth(const World& world, const GroundTruthSettings& s);

// $VANTAGE_CACHE_DIR, else $XDG_CACHE_HOME/vantage, else ~/.cache/vantage.
std::string defaultCacheDir();
// Loads the cached ground truth for these inputs, or computes and caches it (written to a
// temporary file and renamed, so a crash never leaves a torn cache file). cache_dir "" = default.
GroundTruth loadOrComputeGroundTruth(const World& world, const GroundTruthSettings& s,
                                     const std::string& scene_name,
                                     const std::string& cache_dir = "");
// File I/O of the cache format (exposed for tests). load returns false on any mismatch.
void saveGroundTruth(const GroundTruth& gt, const std::string& path);
bool loadGroundTruth(const std::string& path, std::uint64_t expected_key, GroundTruth& out);

template <class F>
void VoxelSet::forEach(F&& f) const {
  for (std::size_t w = 0; w < bits_.size(); ++w) {
    std::uint64_t word = bits_[w];
    while (word) {
      const int b = __builtin_ctzll(word);
      word &= word - 1;
      const std::int64_t i = static_cast<std::int64_t>(w) * 64 + b;
      const std::int64_t x = i % dims_.x(), yz = i / dims_.x();
      const std::int64_t y = yz % dims_.y(), z = yz / dims_.y();
      f(Vec3i(static_cast<int>(x), static_cast<int>(y), static_cast<int>(z)) + min_key_);
    }
  }
}

}  // namespace vantage::sim
