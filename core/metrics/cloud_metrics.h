// Dense-cloud accuracy against ground truth, as the paper measures it (§V-D): completeness =
// share of ground-truth surface points with a reconstructed point within 2.5 cm; error = mean
// distance of the reconstructed points to the ground-truth surface.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "core/geometry/types.h"

namespace vantage::metrics {

// The ground-truth surface as dense samples with unit normals (the simulator samples every
// surface at ≤ spacing_m).
struct SurfaceSamples {
  std::vector<Vec3f> points;
  std::vector<Vec3f> normals;  // same size as points
  double spacing_m = 0.01;     // largest distance between neighbouring samples
};

// The ground-truth surface as a triangle mesh (exact distances).
struct SurfaceMesh {
  std::vector<Vec3f> vertices;
  std::vector<Eigen::Vector3i> triangles;  // vertex indices
};

struct CloudAccuracy {
  double completeness = 0.0;  // share of ground-truth points with a reconstruction within radius
  double mean_error_m = 0.0;  // mean distance of reconstructed points to the surface
  double rms_error_m = 0.0;
  double max_error_m = 0.0;
  double within_radius = 0.0;  // share of reconstructed points within radius of the surface
  std::size_t gt_points = 0;
  std::size_t reconstructed_points = 0;
  // The error figures are over every reconstructed point up to kMaxErrorSamples, else over an
  // even stride of them (an office's background holds ~90 M points: measuring each took ten
  // minutes; 2 M evenly spread give the mean to well under 0.1 mm).
  std::size_t error_samples = 0;
  static constexpr std::size_t kMaxErrorSamples = 2'000'000;
};

// Share of `gt` points that have a point of `reconstructed` within radius_m (0 when gt is
// empty). Hashed grid with cells of radius_m: 27 cells per query at most, stops at the first
// hit. Non-finite points are ignored.
double cloudCompleteness(std::span<const Vec3f> gt, std::span<const Vec3f> reconstructed,
                         double radius_m = 0.025);

// Distance of p to a surface given as samples (our choice for the mean error, as the
// simulator's ground truth comes as samples with normals): the surface around each sample is
// the disk of radius spacing_m in the sample's tangent plane, and the distance is the smallest
// distance to those disks,
//   d = sqrt((n·(p−q))² + max(0, |tangential offset| − spacing_m)²).
// This is exact on planar patches (plain nearest-sample distance overestimates there by up to
// about half the spacing, ~0.5 cm at 1 cm sampling, which would swamp a 1.75 cm error figure),
// follows curved surfaces to ~spacing²/radius, and errs by at most ~spacing at surface borders
// and sharp edges. Points farther than kDiskRange spacings from every sample get the distance
// to the nearest sample (then within one spacing of the true distance).
// Keeps a reference to `gt`, which must outlive it.
class SampledSurfaceDistance {
 public:
  static constexpr double kDiskRange = 10.0;

  explicit SampledSurfaceDistance(const SurfaceSamples& gt);
  ~SampledSurfaceDistance();
  double operator()(const Vec3f& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Exact distance of p to a triangle mesh (point-to-triangle, through a grid over triangles).
// Keeps a reference to `mesh`, which must outlive it.
class MeshDistance {
 public:
  explicit MeshDistance(const SurfaceMesh& mesh);
  ~MeshDistance();
  double operator()(const Vec3f& p) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Exact distance from p to triangle abc (Ericson, Real-Time Collision Detection §5.1.5).
double pointTriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// Completeness and error of `reconstructed` against samples / a mesh of the same surface
// (the mesh variant takes its completeness points from `gt_points`).
CloudAccuracy cloudAccuracy(const SurfaceSamples& gt, std::span<const Vec3f> reconstructed,
                            double radius_m = 0.025);
// As above, with completeness over `gt_points` (e.g. the background's samples) and errors
// measured to `surface` (e.g. background and objects: a reconstructed point on an object that
// no model claimed is not an error of the background's geometry).
CloudAccuracy cloudAccuracy(const SurfaceSamples& surface, std::span<const Vec3f> gt_points,
                            std::span<const Vec3f> reconstructed, double radius_m = 0.025);
CloudAccuracy cloudAccuracy(const SurfaceMesh& mesh, std::span<const Vec3f> gt_points,
                            std::span<const Vec3f> reconstructed, double radius_m = 0.025);

}  // namespace vantage::metrics
