// Tests of the dense-cloud metrics on synthetic surfaces with known answers.
#include "core/metrics/cloud_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/metrics/point_grid.h"

namespace vantage::metrics {
namespace {

// Samples of the unit square z = 0 at `step` (points at odd multiples of step / 2 when
// `offset`), normals +z.
SurfaceSamples square(double step, double x_max = 1.0, double offset = 0.0) {
  SurfaceSamples s;
  s.spacing_m = step;
  for (double y = offset; y < 1.0; y += step) {
    for (double x = offset; x < x_max - 1e-9; x += step) {
      s.points.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.0f);
      s.normals.emplace_back(0.0f, 0.0f, 1.0f);
    }
  }
  return s;
}

TEST(PointGrid, FindsNearestAndRadiusNeighboursLikeBruteForce) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  std::vector<Vec3f> points(3000);
  for (Vec3f& p : points) p = Vec3f(u(rng), u(rng), u(rng));
  const PointGrid grid(points, 0.1);
  for (int q = 0; q < 300; ++q) {
    // Some queries far outside the cloud exercise the all-cells fallback.
    const float scale = q % 10 == 0 ? 20.0f : 1.0f;
    const Vec3f p(scale * u(rng), u(rng), u(rng));
    std::size_t within = 0;
    double best = 1e300;
    for (const Vec3f& x : points) {
      const double d = (x.cast<double>() - p.cast<double>()).norm();
      best = std::min(best, d);
      within += d <= 0.15 ? 1 : 0;
    }
    double d = 0;
    const std::int64_t found = grid.nearest(p, &d);
    ASSERT_GE(found, 0);
    EXPECT_DOUBLE_EQ(d, best);
    std::size_t counted = 0;
    grid.forEachWithin(p, 0.15, [&](std::uint32_t, double) { return ++counted, true; });
    EXPECT_EQ(counted, within);
    EXPECT_EQ(grid.anyWithin(p, 0.15), within > 0);
  }
}

TEST(CloudCompleteness, CountsGroundTruthPointsWithAReconstructionWithinRadius) {
  // Ground truth: columns x = 0.003 + 0.01 k (k < 100); reconstruction: x = 0.00 … 0.49 on the
  // same rows. Column k is covered when 0.003 + 0.01 k − 0.49 ≤ 0.025, i.e. k ≤ 51: 52 %.
  SurfaceSamples gt = square(0.01);
  for (Vec3f& p : gt.points) p.x() += 0.003f;
  const SurfaceSamples rec = square(0.01, 0.4999);
  EXPECT_NEAR(cloudCompleteness(gt.points, rec.points, 0.025), 0.52, 1e-12);
  EXPECT_DOUBLE_EQ(cloudCompleteness(gt.points, gt.points, 0.025), 1.0);
  EXPECT_DOUBLE_EQ(cloudCompleteness(gt.points, {}, 0.025), 0.0);
  EXPECT_DOUBLE_EQ(cloudCompleteness({}, rec.points, 0.025), 0.0);
}

TEST(CloudCompleteness, PointsFartherThanTheRadiusDoNotCount) {
  const SurfaceSamples gt = square(0.02);
  std::vector<Vec3f> lifted = gt.points;
  for (Vec3f& p : lifted) p.z() = 0.03f;  // 3 cm above every ground-truth point
  EXPECT_DOUBLE_EQ(cloudCompleteness(gt.points, lifted, 0.025), 0.0);
  for (Vec3f& p : lifted) p.z() = 0.02f;
  EXPECT_DOUBLE_EQ(cloudCompleteness(gt.points, lifted, 0.025), 1.0);
}

TEST(SampledSurfaceDistance, IsThePointToPlaneDistanceInsideASampledPlane) {
  const SurfaceSamples gt = square(0.01);
  const SampledSurfaceDistance distance(gt);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.1f, 0.9f), h(-0.05f, 0.05f);
  for (int i = 0; i < 200; ++i) {
    const Vec3f p(u(rng), u(rng), h(rng));
    EXPECT_NEAR(distance(p), std::abs(p.z()), 1e-6) << p.transpose();
  }
}

TEST(SampledSurfaceDistance, FollowsACurvedSurface) {
  // Unit sphere sampled at ≤ 1 cm (latitude rings); points 2 cm outside it.
  SurfaceSamples gt;
  gt.spacing_m = 0.01;
  const int rings = static_cast<int>(kPi / 0.01);
  for (int r = 0; r <= rings; ++r) {
    const double th = kPi * r / rings;
    const int n = std::max(1, static_cast<int>(std::ceil(2 * kPi * std::sin(th) / 0.01)));
    for (int k = 0; k < n; ++k) {
      const double ph = 2 * kPi * k / n;
      const Vec3 v(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      gt.points.push_back(v.cast<float>());
      gt.normals.push_back(v.cast<float>());
    }
  }
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  std::vector<Vec3f> rec;
  for (int i = 0; i < 500; ++i) {
    rec.push_back((1.02 * Vec3(g(rng), g(rng), g(rng)).normalized()).cast<float>());
  }
  const CloudAccuracy a = cloudAccuracy(gt, rec);
  EXPECT_NEAR(a.mean_error_m, 0.02, 5e-4);
  EXPECT_NEAR(a.max_error_m, 0.02, 1e-3);
  EXPECT_DOUBLE_EQ(a.within_radius, 1.0);
  EXPECT_EQ(a.reconstructed_points, 500u);
}

TEST(SampledSurfaceDistance, FarPointsGetTheDistanceToTheNearestSample) {
  const SurfaceSamples gt = square(0.01);
  const SampledSurfaceDistance distance(gt);
  // 0.5 m beyond the edge x = 0.99 in the plane, and 2 m above a corner.
  EXPECT_NEAR(distance(Vec3f(1.49f, 0.5f, 0.0f)), 0.5, 1e-6);
  EXPECT_NEAR(distance(Vec3f(0.0f, 0.0f, 2.0f)), 2.0, 1e-6);
}

TEST(SampledSurfaceDistance, RejectsMismatchedNormals) {
  SurfaceSamples gt = square(0.1);
  gt.normals.pop_back();
  EXPECT_THROW(SampledSurfaceDistance{gt}, std::invalid_argument);
}

TEST(CloudAccuracy, MeanErrorOfAnOffsetReconstruction) {
  const SurfaceSamples gt = square(0.01);
  std::vector<Vec3f> rec;
  for (std::size_t i = 0; i < gt.points.size(); i += 7) {
    Vec3f p = gt.points[i];
    p.z() = (i / 7) % 2 ? 0.01f : -0.01f;
    rec.push_back(p);
  }
  rec.emplace_back(0.5f, 0.5f, 0.04f);  // one point 4 cm off
  const CloudAccuracy a = cloudAccuracy(gt, rec);
  const double n = static_cast<double>(rec.size());
  EXPECT_NEAR(a.mean_error_m, ((n - 1) * 0.01 + 0.04) / n, 1e-7);
  EXPECT_NEAR(a.max_error_m, 0.04, 1e-7);
  EXPECT_NEAR(a.within_radius, (n - 1) / n, 1e-12);
  EXPECT_NEAR(a.rms_error_m, std::sqrt(((n - 1) * 1e-4 + 16e-4) / n), 1e-7);
  EXPECT_EQ(a.gt_points, gt.points.size());
}

TEST(PointTriangleDistance, CoversFaceEdgeAndVertexRegions) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_NEAR(pointTriangleDistance(Vec3(0.2, 0.2, 0.5), a, b, c), 0.5, 1e-12);       // face
  EXPECT_NEAR(pointTriangleDistance(Vec3(0.5, -0.3, 0.4), a, b, c), 0.5, 1e-12);      // edge ab
  EXPECT_NEAR(pointTriangleDistance(Vec3(1, 1, 0), a, b, c), std::sqrt(0.5), 1e-12);  // edge bc
  EXPECT_NEAR(pointTriangleDistance(Vec3(-0.3, -0.4, 0), a, b, c), 0.5, 1e-12);       // vertex a
  EXPECT_NEAR(pointTriangleDistance(Vec3(1.3, -0.4, 0), a, b, c), 0.5, 1e-12);        // vertex b
  EXPECT_NEAR(pointTriangleDistance(Vec3(0, 1.2, 0), a, b, c), 0.2, 1e-12);           // vertex c
  EXPECT_NEAR(pointTriangleDistance(Vec3(2, 0, 1), a, a, a), std::sqrt(5.0), 1e-12);  // point
}

TEST(MeshDistance, IsExactForAUnitBox) {
  // The six faces of the unit cube, two triangles each.
  SurfaceMesh box;
  for (int i = 0; i < 8; ++i) box.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const int faces[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    box.triangles.emplace_back(f[0], f[1], f[2]);
    box.triangles.emplace_back(f[0], f[2], f[3]);
  }
  const MeshDistance distance(box);
  EXPECT_NEAR(distance(Vec3f(0.5f, 0.5f, 0.5f)), 0.5, 1e-6);             // centre
  EXPECT_NEAR(distance(Vec3f(0.5f, 0.5f, 1.25f)), 0.25, 1e-6);           // above the top
  EXPECT_NEAR(distance(Vec3f(2.0f, 2.0f, 0.5f)), std::sqrt(2.0), 1e-6);  // off an edge
  EXPECT_NEAR(distance(Vec3f(30.0f, 0.5f, 0.5f)), 29.0, 1e-5);           // far away
  std::vector<Vec3f> rec = {Vec3f(0.5f, 0.5f, 1.01f), Vec3f(0.5f, -0.02f, 0.5f)};
  std::vector<Vec3f> gt_points = {Vec3f(0.5f, 0.5f, 1.0f), Vec3f(0.5f, 0.0f, 0.5f),
                                  Vec3f(0.0f, 0.5f, 0.5f), Vec3f(1.0f, 0.5f, 0.5f)};
  const CloudAccuracy a = cloudAccuracy(box, gt_points, rec);
  EXPECT_NEAR(a.mean_error_m, 0.015, 1e-6);
  EXPECT_NEAR(a.completeness, 0.5, 1e-12);  // the top and the front are covered
}

TEST(MeshDistance, RejectsOutOfRangeVertexIndices) {
  SurfaceMesh mesh;
  mesh.vertices = {Vec3f::Zero(), Vec3f::UnitX()};
  mesh.triangles = {Eigen::Vector3i(0, 1, 2)};
  EXPECT_THROW(MeshDistance{mesh}, std::invalid_argument);
}

}  // namespace
}  // namespace vantage::metrics
