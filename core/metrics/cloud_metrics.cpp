#include "core/metrics/cloud_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/mapping/voxel_block_table.h"
#include "core/metrics/point_grid.h"

namespace vantage::metrics {

using mapping::VoxelBlockTable;

double cloudCompleteness(std::span<const Vec3f> gt, std::span<const Vec3f> reconstructed,
                         double radius_m) {
  if (!(radius_m > 0.0)) throw std::invalid_argument("cloudCompleteness: radius_m must be > 0");
  const PointGrid grid(reconstructed, radius_m);
  std::size_t total = 0, covered = 0;
  for (const Vec3f& p : gt) {
    if (!p.allFinite()) continue;
    ++total;
    covered += grid.anyWithin(p, radius_m) ? 1 : 0;
  }
  return total ? static_cast<double>(covered) / static_cast<double>(total) : 0.0;
}

// ---------------------------------------------------------------------------------------------

struct SampledSurfaceDistance::Impl {
  Impl(const SurfaceSamples& s) : gt(s), grid(s.points, 2.0 * s.spacing_m) {}
  const SurfaceSamples& gt;
  PointGrid grid;
};

SampledSurfaceDistance::SampledSurfaceDistance(const SurfaceSamples& gt) {
  if (gt.normals.size() != gt.points.size()) {
    throw std::invalid_argument("SurfaceSamples: " + std::to_string(gt.points.size()) +
                                " points but " + std::to_string(gt.normals.size()) + " normals");
  }
  if (!(gt.spacing_m > 0.0)) throw std::invalid_argument("SurfaceSamples: spacing_m must be > 0");
  impl_ = std::make_unique<Impl>(gt);
}
SampledSurfaceDistance::~SampledSurfaceDistance() = default;

double SampledSurfaceDistance::operator()(const Vec3f& p) const {
  const double s = impl_->gt.spacing_m;
  double d0 = std::numeric_limits<double>::infinity();
  if (impl_->grid.nearest(p, &d0) < 0) return d0;
  if (d0 > kDiskRange * s) return d0;
  // A sample whose disk is nearer than d0 has normal offset ≤ d0 and tangential offset
  // ≤ d0 + s, so it lies within √2·d0 + s.
  double best2 = d0 * d0;
  impl_->grid.forEachWithin(p, std::sqrt(2.0) * d0 + s, [&](std::uint32_t i, double) {
    const Vec3 d = p.cast<double>() - impl_->gt.points[i].cast<double>();
    const Vec3 n = impl_->gt.normals[i].cast<double>().normalized();
    const double normal = n.dot(d);
    const double tangential = (d - normal * n).norm();
    const double outside = std::max(0.0, tangential - s);
    best2 = std::min(best2, normal * normal + outside * outside);
    return true;
  });
  return std::sqrt(best2);
}

// ---------------------------------------------------------------------------------------------

double pointTriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Closest point by Voronoi region of the triangle (vertex, edge or face).
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return (p - (a + v * ab)).norm();
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return (p - (a + w * ac)).norm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return (p - (b + w * (c - b))).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  if (!std::isfinite(denom)) {  // degenerate triangle: its edges
    return std::min(
        {(p - (a + std::clamp(ap.dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0) * ab))
             .norm(),
         (p - (a + std::clamp(ap.dot(ac) / std::max(ac.squaredNorm(), 1e-300), 0.0, 1.0) * ac))
             .norm()});
  }
  const double v = vb * denom, w = vc * denom;
  return (p - (a + ab * v + ac * w)).norm();
}

// Triangles are listed in every grid cell their box overlaps (cells about a triangle's size,
// within 5–50 cm); a query searches outward from p's cell.
struct MeshDistance::Impl {
  Impl(const SurfaceMesh& m, std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed,
       double cell)
      : mesh(m), index(std::move(keyed), cell) {}
  const SurfaceMesh& mesh;
  CellIndex index;
};

namespace {
double meshCell(const SurfaceMesh& mesh) {
  const int nv = static_cast<int>(mesh.vertices.size());
  double extent_sum = 0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if ((t.array() < 0).any() || (t.array() >= nv).any()) {
      throw std::invalid_argument("SurfaceMesh: triangle with a vertex index out of range");
    }
    const Vec3f& a = mesh.vertices[t[0]];
    const Vec3f& b = mesh.vertices[t[1]];
    const Vec3f& c = mesh.vertices[t[2]];
    const double e = (a.cwiseMax(b).cwiseMax(c) - a.cwiseMin(b).cwiseMin(c)).maxCoeff();
    if (std::isfinite(e)) extent_sum += e;
  }
  const double mean = mesh.triangles.empty() ? 0.1 : extent_sum / mesh.triangles.size();
  return std::clamp(mean, 0.05, 0.5);
}

std::vector<std::pair<std::uint64_t, std::uint32_t>> keyTriangles(const SurfaceMesh& mesh,
                                                                  double cell) {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  const double inv = 1.0 / cell;
  auto cellOf = [inv](double c) {
    return static_cast<int>(std::clamp(std::floor(c * inv), -1e9, 1e9));
  };
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    const Vec3f& a = mesh.vertices[t[0]];
    const Vec3f& b = mesh.vertices[t[1]];
    const Vec3f& c = mesh.vertices[t[2]];
    const Vec3f lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    if (!lo.allFinite() || !hi.allFinite()) continue;
    for (int z = cellOf(lo.z()); z <= cellOf(hi.z()); ++z) {
      for (int y = cellOf(lo.y()); y <= cellOf(hi.y()); ++y) {
        for (int x = cellOf(lo.x()); x <= cellOf(hi.x()); ++x) {
          if (!VoxelBlockTable::packable(x, y, z)) continue;
          keyed.emplace_back(VoxelBlockTable::pack(x, y, z), static_cast<std::uint32_t>(i));
        }
      }
    }
  }
  return keyed;
}
}  // namespace

MeshDistance::MeshDistance(const SurfaceMesh& mesh) {
  const double cell = meshCell(mesh);
  impl_ = std::make_unique<Impl>(mesh, keyTriangles(mesh, cell), cell);
}
MeshDistance::~MeshDistance() = default;

double MeshDistance::operator()(const Vec3f& p) const {
  const Vec3 pd = p.cast<double>();
  const SurfaceMesh& mesh = impl_->mesh;
  double best = std::numeric_limits<double>::infinity();
  impl_->index.searchOutward(
      pd,
      [&](std::uint32_t i) {
        const Eigen::Vector3i& t = mesh.triangles[i];
        best = std::min(best, pointTriangleDistance(pd, mesh.vertices[t[0]].cast<double>(),
                                                    mesh.vertices[t[1]].cast<double>(),
                                                    mesh.vertices[t[2]].cast<double>()));
      },
      [&] { return best; });
  return best;
}

// ---------------------------------------------------------------------------------------------

namespace {
template <class Distance>
CloudAccuracy accuracy(Distance& distance, std::span<const Vec3f> gt_points,
                       std::span<const Vec3f> reconstructed, double radius_m) {
  CloudAccuracy a;
  a.completeness = cloudCompleteness(gt_points, reconstructed, radius_m);
  for (const Vec3f& p : gt_points) a.gt_points += p.allFinite() ? 1 : 0;
  double sum = 0, sum2 = 0;
  std::size_t within = 0;
  const std::size_t stride =
      std::max<std::size_t>(1, (reconstructed.size() + CloudAccuracy::kMaxErrorSamples - 1) /
                                   CloudAccuracy::kMaxErrorSamples);
  for (std::size_t i = 0; i < reconstructed.size(); ++i) {
    const Vec3f& p = reconstructed[i];
    if (!p.allFinite()) continue;
    if (i % stride != 0) {
      ++a.reconstructed_points;
      continue;
    }
    const double d = distance(p);
    if (!std::isfinite(d)) continue;  // no surface at all
    ++a.reconstructed_points;
    ++a.error_samples;
    sum += d;
    sum2 += d * d;
    a.max_error_m = std::max(a.max_error_m, d);
    within += d <= radius_m ? 1 : 0;
  }
  if (a.error_samples > 0) {
    const double n = static_cast<double>(a.error_samples);
    a.mean_error_m = sum / n;
    a.rms_error_m = std::sqrt(sum2 / n);
    a.within_radius = static_cast<double>(within) / n;
  }
  return a;
}
}  // namespace

CloudAccuracy cloudAccuracy(const SurfaceSamples& gt, std::span<const Vec3f> reconstructed,
                            double radius_m) {
  const SampledSurfaceDistance distance(gt);
  return accuracy(distance, gt.points, reconstructed, radius_m);
}

CloudAccuracy cloudAccuracy(const SurfaceSamples& surface, std::span<const Vec3f> gt_points,
                            std::span<const Vec3f> reconstructed, double radius_m) {
  const SampledSurfaceDistance distance(surface);
  return accuracy(distance, gt_points, reconstructed, radius_m);
}

CloudAccuracy cloudAccuracy(const SurfaceMesh& mesh, std::span<const Vec3f> gt_points,
                            std::span<const Vec3f> reconstructed, double radius_m) {
  const MeshDistance distance(mesh);
  return accuracy(distance, gt_points, reconstructed, radius_m);
}

}  // namespace vantage::metrics
