#include "core/mapping/dbscan.h"

#include <gtest/gtest.h>

#include <random>

namespace vantage::mapping {
namespace {

// The textbook algorithm, O(n²): the reference the grid version must agree with.
struct Reference {
  std::vector<std::uint8_t> core;
  std::vector<std::vector<std::size_t>> neighbours;
};

Reference bruteForce(const std::vector<Vec3f>& pts, double eps, int min_pts) {
  Reference r;
  const float eps2 = static_cast<float>(eps * eps);
  r.neighbours.resize(pts.size());
  r.core.assign(pts.size(), 0);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    for (std::size_t j = 0; j < pts.size(); ++j) {
      if ((pts[i] - pts[j]).squaredNorm() <= eps2) r.neighbours[i].push_back(j);
    }
    r.core[i] = static_cast<int>(r.neighbours[i].size()) >= min_pts;
  }
  return r;
}

// Connected components of core points under the ε relation.
std::vector<int> coreComponents(const Reference& r) {
  std::vector<int> comp(r.core.size(), -1);
  int next = 0;
  for (std::size_t s = 0; s < r.core.size(); ++s) {
    if (!r.core[s] || comp[s] >= 0) continue;
    std::vector<std::size_t> stack{s};
    comp[s] = next;
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      for (std::size_t j : r.neighbours[i]) {
        if (r.core[j] && comp[j] < 0) {
          comp[j] = next;
          stack.push_back(j);
        }
      }
    }
    ++next;
  }
  return comp;
}

TEST(Dbscan, MatchesBruteForceOnRandomBlobsAndNoise) {
  std::mt19937 rng(7);
  std::normal_distribution<float> blob(0.0f, 0.08f);
  std::uniform_real_distribution<float> box(-1.5f, 1.5f);
  std::vector<Vec3f> pts;
  const Vec3f centres[] = {{0, 0, 0}, {0.6f, 0, 0}, {-0.8f, 0.7f, 0.2f}, {0.5f, -0.9f, -0.4f}};
  for (const Vec3f& c : centres) {
    for (int i = 0; i < 250; ++i) pts.push_back(c + Vec3f(blob(rng), blob(rng), blob(rng)));
  }
  for (int i = 0; i < 300; ++i) pts.push_back(Vec3f(box(rng), box(rng), box(rng)));

  const DbscanConfig cfg{0.07, 6};
  const DbscanResult got = dbscan(pts, cfg);
  const Reference ref = bruteForce(pts, cfg.eps_m, cfg.min_points);
  const std::vector<int> comp = coreComponents(ref);

  int ref_clusters = 0;
  for (int c : comp) ref_clusters = std::max(ref_clusters, c + 1);
  EXPECT_EQ(got.clusters, ref_clusters);
  EXPECT_GE(got.clusters, 4);
  std::size_t cores = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    ASSERT_EQ(got.core[i], ref.core[i]) << "point " << i;
    if (ref.core[i]) ++cores;
  }
  EXPECT_GT(cores, 500u);
  // The same partition of core points (cluster numbers may differ).
  std::vector<int> map_ref_to_got(ref_clusters, -1);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!ref.core[i]) continue;
    int& m = map_ref_to_got[comp[i]];
    if (m < 0) m = got.labels[i];
    ASSERT_EQ(got.labels[i], m) << "core point " << i << " split from its component";
  }
  std::sort(map_ref_to_got.begin(), map_ref_to_got.end());
  EXPECT_EQ(std::unique(map_ref_to_got.begin(), map_ref_to_got.end()), map_ref_to_got.end())
      << "two components merged";
  // Border points join a cluster of a core neighbour; everything else is noise.
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (ref.core[i]) continue;
    bool near_core = false, near_own = false;
    for (std::size_t j : ref.neighbours[i]) {
      if (!ref.core[j]) continue;
      near_core = true;
      near_own = near_own || got.labels[j] == got.labels[i];
    }
    if (near_core) {
      EXPECT_TRUE(near_own) << "border point " << i << " in a cluster it does not touch";
    } else {
      EXPECT_EQ(got.labels[i], kNoise) << "point " << i;
    }
  }
}

TEST(Dbscan, SeparatesBlobsFartherApartThanEps) {
  std::vector<Vec3f> pts;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      pts.emplace_back(0.02f * i, 0.02f * j, 0.0f);         // blob A: 25 points
      pts.emplace_back(0.3f + 0.02f * i, 0.02f * j, 0.0f);  // blob B, 0.22 m from A
    }
  }
  const DbscanResult r = dbscan(pts, DbscanConfig{0.1, 4});
  ASSERT_EQ(r.clusters, 2);
  int a = 0, b = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) (r.labels[i] == r.labels[0] ? a : b)++;
  EXPECT_EQ(a, 25);
  EXPECT_EQ(b, 25);
}

TEST(Dbscan, ChainsPointsWithinEpsAndLeavesIsolatedOnesAsNoise) {
  std::vector<Vec3f> chain, sparse;
  for (int i = 0; i < 40; ++i) chain.emplace_back(0.09f * i, 0.0f, 0.0f);
  for (int i = 0; i < 40; ++i) sparse.emplace_back(0.11f * i, 0.0f, 0.0f);
  const DbscanResult c = dbscan(chain, DbscanConfig{0.1, 2});
  EXPECT_EQ(c.clusters, 1);
  EXPECT_EQ(std::count(c.labels.begin(), c.labels.end(), 0), 40);
  const DbscanResult s = dbscan(sparse, DbscanConfig{0.1, 2});
  EXPECT_EQ(s.clusters, 0);
  EXPECT_EQ(std::count(s.labels.begin(), s.labels.end(), kNoise), 40);
}

TEST(Dbscan, BorderPointJoinsWithoutBeingCore) {
  // Five points within ε of each other, and one more within ε of only the last of them.
  std::vector<Vec3f> pts = {{0, 0, 0},     {0.01f, 0, 0}, {0.02f, 0, 0},
                            {0.03f, 0, 0}, {0.04f, 0, 0}, {0.135f, 0, 0}};
  const DbscanResult r = dbscan(pts, DbscanConfig{0.1, 5});
  ASSERT_EQ(r.clusters, 1);
  EXPECT_EQ(r.core[5], 0);
  EXPECT_EQ(r.labels[5], 0);
  EXPECT_EQ(r.core[4], 1);
}

TEST(Dbscan, IgnoresNonFinitePointsAndEmptyInput) {
  EXPECT_EQ(dbscan({}, DbscanConfig{}).clusters, 0);
  std::vector<Vec3f> pts(6, Vec3f(1, 1, 1));
  pts[2] = Vec3f(std::numeric_limits<float>::quiet_NaN(), 0, 0);
  const DbscanResult r = dbscan(pts, DbscanConfig{0.1, 5});
  EXPECT_EQ(r.clusters, 1);
  EXPECT_EQ(r.labels[2], kNoise);
  EXPECT_EQ(std::count(r.labels.begin(), r.labels.end(), 0), 5);
}

TEST(Dbscan, HandlesNegativeCoordinatesAcrossCellBoundaries) {
  // Points straddling 0 on every axis: cell indices go negative.
  std::vector<Vec3f> pts;
  for (int i = -3; i <= 3; ++i) pts.emplace_back(0.02f * i, -0.01f * i, 0.015f * i);
  const DbscanResult r = dbscan(pts, DbscanConfig{0.05, 3});
  EXPECT_EQ(r.clusters, 1);
  EXPECT_EQ(std::count(r.labels.begin(), r.labels.end(), 0), 7);
}

}  // namespace
}  // namespace vantage::mapping
