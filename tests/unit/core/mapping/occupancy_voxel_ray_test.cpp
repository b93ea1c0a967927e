// Tests of VoxelRay, the cell walk behind the occupancy map's ray queries.
#include "core/mapping/voxel_ray.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace vantage::mapping {
namespace {

std::vector<Eigen::Vector3i> walk(const Vec3& a, const Vec3& b, double res) {
  std::vector<Eigen::Vector3i> cells;
  for (VoxelRay ray(a, b, res); !ray.done(); ray.next()) cells.push_back(ray.key());
  return cells;
}

// Distance-free check that segment a-b touches the closed cube of cell k (slab test).
bool segmentTouchesCell(const Vec3& a, const Vec3& b, const Eigen::Vector3i& k, double res) {
  double t0 = 0.0, t1 = 1.0;
  const Vec3 d = b - a;
  constexpr double kEps = 1e-9;
  for (int i = 0; i < 3; ++i) {
    const double lo = k[i] * res - kEps, hi = (k[i] + 1) * res + kEps;
    if (std::abs(d[i]) < 1e-15) {
      if (a[i] < lo || a[i] > hi) return false;
      continue;
    }
    double ta = (lo - a[i]) / d[i], tb = (hi - a[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

TEST(VoxelRay, VisitsBothEndCellsForAnAxisAlignedSegment) {
  const auto cells = walk(Vec3(0.05, 0.05, 0.05), Vec3(0.45, 0.05, 0.05), 0.1);
  ASSERT_EQ(cells.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(cells[i], Eigen::Vector3i(i, 0, 0));
}

TEST(VoxelRay, SingleCellSegmentVisitsOneCell) {
  const auto cells = walk(Vec3(-0.01, 0.02, 0.03), Vec3(-0.02, 0.03, 0.04), 0.1);
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_EQ(cells[0], Eigen::Vector3i(-1, 0, 0));
}

TEST(VoxelRay, WalksFaceAdjacentCellsThatTheSegmentTouches) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    const double res = 0.1;
    const auto cells = walk(a, b, res);
    const Eigen::Vector3i ka((a / res).array().floor().cast<int>());
    const Eigen::Vector3i kb((b / res).array().floor().cast<int>());
    ASSERT_EQ(cells.front(), ka);
    ASSERT_EQ(cells.back(), kb);
    ASSERT_EQ(static_cast<int>(cells.size()), (kb - ka).cwiseAbs().sum() + 1);
    for (std::size_t i = 0; i < cells.size(); ++i) {
      ASSERT_TRUE(segmentTouchesCell(a, b, cells[i], res)) << "trial " << trial << " cell " << i;
      if (i > 0) {
        ASSERT_EQ((cells[i] - cells[i - 1]).cwiseAbs().sum(), 1);
      }
    }
  }
}

TEST(VoxelRay, ReportsCellsLeftAndExitParameter) {
  VoxelRay ray(Vec3(0.05, 0.05, 0.05), Vec3(0.35, 0.05, 0.05), 0.1);
  EXPECT_EQ(ray.left(), 3);
  EXPECT_NEAR(ray.exitT(), 1.0 / 6.0, 1e-12);  // leaves cell 0 at x = 0.1
  ray.next();
  EXPECT_EQ(ray.left(), 2);
  EXPECT_NEAR(ray.exitT(), 0.5, 1e-12);
}

}  // namespace
}  // namespace vantage::mapping
