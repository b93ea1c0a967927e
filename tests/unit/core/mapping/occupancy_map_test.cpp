// Tests of the occupancy map: OctoMap update semantics, per-scan deduplication, range limits,
// journal, snapshots, queries and .bt export.
#include "core/mapping/occupancy_map.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "tests/unit/core/mapping/occupancy_scene.h"

namespace vantage::mapping {
namespace {

float logOddsOf(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

struct KeyLess {
  bool operator()(const CellKey& a, const CellKey& b) const {
    return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
  }
};

// Rays along +x from the middle of cell (0, 0, 0); end points in the middle of cell (n, 0, 0).
void insertRaysAlongX(OccupancyMap& map, std::initializer_list<int> end_cells) {
  std::vector<Vec3f> origins, points;
  for (int n : end_cells) {
    origins.emplace_back(0.05f, 0.05f, 0.05f);
    points.emplace_back(0.1f * n + 0.05f, 0.05f, 0.05f);
  }
  map.insertScan(origins, points);
}

std::map<CellKey, float, KeyLess> allLogOdds(const OccupancyMap& map) {
  std::map<CellKey, float, KeyLess> out;
  map.forEachKnown([&](const CellKey& k, Occupancy) { out[k] = map.logOdds(k); });
  return out;
}

TEST(OccupancyMap, RayFreesCrossedCellsAndMarksEndOccupied) {
  OccupancyMap map;
  insertRaysAlongX(map, {10});
  for (int x = 0; x < 10; ++x) EXPECT_EQ(map.state(CellKey(x, 0, 0)), Occupancy::Free) << x;
  EXPECT_EQ(map.state(CellKey(10, 0, 0)), Occupancy::Occupied);
  EXPECT_EQ(map.state(CellKey(11, 0, 0)), Occupancy::Unknown);
  EXPECT_EQ(map.state(CellKey(5, 1, 0)), Occupancy::Unknown);
  EXPECT_EQ(map.numFree(), 10u);
  EXPECT_EQ(map.numOccupied(), 1u);
}

TEST(OccupancyMap, HandlesNegativeCoordinates) {
  OccupancyMap map;
  map.insertScan(std::vector<Vec3f>{Vec3f(-0.05f, -0.05f, -0.05f)},
                 std::vector<Vec3f>{Vec3f(-1.05f, -0.05f, -0.05f)});
  for (int x = -1; x >= -10; --x) EXPECT_EQ(map.state(CellKey(x, -1, -1)), Occupancy::Free) << x;
  EXPECT_EQ(map.state(CellKey(-11, -1, -1)), Occupancy::Occupied);
  EXPECT_EQ(map.keyOf(Vec3(-0.05, 0.05, -0.15)), CellKey(-1, 0, -2));
  EXPECT_TRUE(map.centerOf(CellKey(-1, 0, -2)).isApprox(Vec3(-0.05, 0.05, -0.15)));
}

TEST(OccupancyMap, UpdatesUseOctomapDefaultLogOdds) {
  OccupancyMap map;
  insertRaysAlongX(map, {10});
  EXPECT_FLOAT_EQ(map.logOdds(CellKey(10, 0, 0)), logOddsOf(0.7));
  EXPECT_FLOAT_EQ(map.logOdds(CellKey(3, 0, 0)), logOddsOf(0.4));
  EXPECT_FLOAT_EQ(map.logOdds(CellKey(3, 1, 0)), 0.0f);  // unknown
  insertRaysAlongX(map, {10});
  EXPECT_FLOAT_EQ(map.logOdds(CellKey(10, 0, 0)), 2 * logOddsOf(0.7));
  EXPECT_FLOAT_EQ(map.logOdds(CellKey(3, 0, 0)), 2 * logOddsOf(0.4));
}

TEST(OccupancyMap, ClampsLogOddsAtOctomapThresholds) {
  OccupancyMap map;
  for (int i = 0; i < 30; ++i) insertRaysAlongX(map, {10});
  EXPECT_FLOAT_EQ(map.logOdds(CellKey(10, 0, 0)), logOddsOf(0.971));
  EXPECT_FLOAT_EQ(map.logOdds(CellKey(4, 0, 0)), logOddsOf(0.1192));
}

TEST(OccupancyMap, OccupiedCellTurnsFreeAfterEnoughMisses) {
  OccupancyMap map;
  insertRaysAlongX(map, {10});  // cell 10: +0.847
  insertRaysAlongX(map, {20});  // -0.405 → 0.442, still occupied
  EXPECT_EQ(map.state(CellKey(10, 0, 0)), Occupancy::Occupied);
  insertRaysAlongX(map, {20});  // 0.036
  EXPECT_EQ(map.state(CellKey(10, 0, 0)), Occupancy::Occupied);
  insertRaysAlongX(map, {20});  // -0.369
  EXPECT_EQ(map.state(CellKey(10, 0, 0)), Occupancy::Free);
}

TEST(OccupancyMap, RayBeyondMaxRangeClearsUpToRangeAndMarksNothing) {
  OccupancyConfig config;
  config.max_range_m = 2.0;
  OccupancyMap map(config);
  insertRaysAlongX(map, {50});  // 5 m: cut at 0.05 + 2.0 = 2.05 m, in cell 20
  EXPECT_EQ(map.lastScanStats().truncated, 1u);
  for (int x = 0; x < 20; ++x) EXPECT_EQ(map.state(CellKey(x, 0, 0)), Occupancy::Free) << x;
  EXPECT_EQ(map.state(CellKey(20, 0, 0)), Occupancy::Unknown);
  EXPECT_EQ(map.state(CellKey(50, 0, 0)), Occupancy::Unknown);
  EXPECT_EQ(map.numOccupied(), 0u);
  EXPECT_EQ(map.numFree(), 20u);
}

TEST(OccupancyMap, HitWinsOverMissWithinOneScan) {
  OccupancyMap map;
  insertRaysAlongX(map, {20, 10});  // the first ray crosses cell 10, the second ends there
  EXPECT_FLOAT_EQ(map.logOdds(CellKey(10, 0, 0)), logOddsOf(0.7));
  EXPECT_FLOAT_EQ(map.logOdds(CellKey(20, 0, 0)), logOddsOf(0.7));
}

TEST(OccupancyMap, UpdatesEachCellOncePerScan) {
  OccupancyMap map;
  insertRaysAlongX(map, {10, 10, 12});
  EXPECT_FLOAT_EQ(map.logOdds(CellKey(5, 0, 0)), logOddsOf(0.4));
  EXPECT_FLOAT_EQ(map.logOdds(CellKey(10, 0, 0)), logOddsOf(0.7));
  EXPECT_FLOAT_EQ(map.logOdds(CellKey(11, 0, 0)), logOddsOf(0.4));
}

TEST(OccupancyMap, IgnoresReturnsCloserThanMinRange) {
  OccupancyMap map;  // min_range_m = 0.3
  insertRaysAlongX(map, {2});
  EXPECT_EQ(map.numFree() + map.numOccupied(), 0u);
  EXPECT_EQ(map.version(), 1u);
}

TEST(OccupancyMap, SkipsNonFiniteRays) {
  OccupancyMap map;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<Vec3f> origins(4, Vec3f(0.05f, 0.05f, 0.05f));
  std::vector<Vec3f> points = {Vec3f(nan, 0, 0), Vec3f(inf, 0, 0), Vec3f(1.05f, 0.05f, 0.05f),
                               Vec3f(1e30f, 0, 0)};
  origins[3] = Vec3f(1e30f, 0, 0);
  map.insertScan(origins, points);
  EXPECT_EQ(map.numOccupied(), 1u);
  EXPECT_EQ(map.numFree(), 10u);
  EXPECT_EQ(map.lastScanStats().rays, 4u);
  EXPECT_EQ(map.lastScanStats().skipped, 3u);
  EXPECT_EQ(map.lastScanStats().cells_updated, 11u);
  EXPECT_EQ(map.lastScanStats().changes, 11u);
}

TEST(OccupancyMap, RejectsSpansOfDifferentLengths) {
  OccupancyMap map;
  std::vector<Vec3f> origins(2, Vec3f::Zero()), points(3, Vec3f::Ones());
  EXPECT_THROW(map.insertScan(origins, points), std::invalid_argument);
}

TEST(OccupancyMap, RejectsInvalidConfig) {
  OccupancyConfig config;
  config.clamp_min = 0.9;
  config.clamp_max = 0.8;
  EXPECT_THROW(OccupancyMap{config}, std::invalid_argument);
  config = OccupancyConfig{};
  config.resolution_m = 0.0;
  EXPECT_THROW(OccupancyMap{config}, std::invalid_argument);
}

struct EndLess {
  bool operator()(const std::pair<bool, CellKey>& a, const std::pair<bool, CellKey>& b) const {
    if (a.first != b.first) return a.first < b.first;
    return KeyLess{}(a.second, b.second);
  }
};

// The fraction of the cells either map knows that both give the same state.
double agreementWithOctomap(const OccupancyMap& map, const octomap::OcTree& tree) {
  // Union of the cells either map knows; OctoMap's pruned leaves stand for all their cells.
  std::map<CellKey, Occupancy, KeyLess> theirs;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const int span = 1 << (tree.getTreeDepth() - it.getDepth());
    const octomap::OcTreeKey k0 = it.getIndexKey();
    const Occupancy s = tree.isNodeOccupied(*it) ? Occupancy::Occupied : Occupancy::Free;
    for (int dz = 0; dz < span; ++dz)
      for (int dy = 0; dy < span; ++dy)
        for (int dx = 0; dx < span; ++dx)
          theirs[CellKey(k0[0] + dx - 32768, k0[1] + dy - 32768, k0[2] + dz - 32768)] = s;
  }
  std::size_t same = 0, total = theirs.size(), ours_only = 0;
  map.forEachKnown([&](const CellKey& k, Occupancy s) {
    auto it = theirs.find(k);
    if (it == theirs.end()) {
      ++ours_only;
      return;
    }
    same += it->second == s ? 1 : 0;
  });
  total += ours_only;
  const double agreement = static_cast<double>(same) / static_cast<double>(total);
  std::cout << "cells known to either map: " << total << ", same state: " << same << " ("
            << 100.0 * agreement << " %), only ours: " << ours_only << "\n";
  EXPECT_GT(total, 100000u);
  return agreement;
}

// The reference: the same scans into octomap::OcTree::insertPointCloud at the same settings.
// Discretized, the reference gets the rays we keep: per end cell, the one of least draw.
void expectAgreementWithOctomap(bool discretize) {
  const synthetic::RoomScene scene;
  OccupancyConfig config;
  config.discretize = discretize;
  OccupancyMap map(config);
  octomap::OcTree tree(0.1);
  const std::vector<Pose3> poses = synthetic::RoomScene::poses();
  std::size_t rays = 0, merged = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const synthetic::SyntheticScan s = scene.scan(poses[i], 128, 1024, 0.015, Vec3::Zero(), 11 + i);
    map.insertScan(s.origins, s.points);
    rays += map.lastScanStats().rays;
    merged += map.lastScanStats().merged;
    octomap::Pointcloud cloud;
    cloud.reserve(s.points.size());
    const Vec3f& o = s.origins.front();
    // Discretized: per end cell (a ray cut at the range ends at its cut), the least draw.
    std::map<std::pair<bool, CellKey>, std::pair<std::uint32_t, std::size_t>, EndLess> kept;
    for (std::size_t j = 0; j < s.points.size(); ++j) {
      const Vec3f& p = s.points[j];
      if (!discretize) {
        cloud.push_back(p.x(), p.y(), p.z());
        continue;
      }
      const Vec3f d = p - o;
      const float len = d.norm();
      const Vec3f end = len > 8.0f ? Vec3f(o + d / len * 8.0f) : p;
      const octomap::OcTreeKey k = tree.coordToKey(end.x(), end.y(), end.z());
      const std::pair<bool, CellKey> cell{len > 8.0f, CellKey(k[0], k[1], k[2])};
      const std::uint32_t rank = discretizeRank(map.version(), j);
      auto [it, fresh] = kept.try_emplace(cell, rank, j);
      if (!fresh && rank < it->second.first) it->second = {rank, j};
    }
    for (const auto& [cell, ray] : kept) {
      const Vec3f& p = s.points[ray.second];
      cloud.push_back(p.x(), p.y(), p.z());
    }
    tree.insertPointCloud(cloud, octomap::point3d(o.x(), o.y(), o.z()), 8.0);
  }
  std::cout << "rays " << rays << ", merged into another ray's end cell " << merged << "\n";
  if (discretize) {
    EXPECT_GT(merged, rays / 2);
  } else {
    EXPECT_EQ(merged, 0u);
  }
  // Both walk the same cells with the same arithmetic and apply the same float updates; the
  // only intended difference is at ray ends where rounding makes OctoMap's walk step into a
  // corner-adjacent cell and stop by distance, while ours stops stepping along an axis once it
  // reached the end cell's index (see RayWalk in occupancy_map.cpp).
  EXPECT_GE(agreementWithOctomap(map, tree), 0.99);
}

TEST(OccupancyMap, AgreesWithOctomapOnSyntheticRoom) { expectAgreementWithOctomap(false); }

TEST(OccupancyMap, DiscretizedScansAgreeWithOctomapOnTheKeptRays) {
  expectAgreementWithOctomap(true);
}

// Dropping the later rays into a claimed cell keeps every occupied cell and clears only cells
// the full scan clears too.
TEST(OccupancyMap, DiscretizedScanKeepsTheHitsAndClearsASubset) {
  const synthetic::RoomScene scene;
  const synthetic::SyntheticScan s =
      scene.scan(synthetic::RoomScene::poses()[1], 128, 1024, 0.01, Vec3(0.4, 0.1, 0.0));
  OccupancyConfig config;
  config.discretize = true;
  OccupancyMap full, merged(config);
  full.insertScan(s.origins, s.points);
  merged.insertScan(s.origins, s.points);
  std::set<CellKey, KeyLess> full_free, full_occupied;
  full.forEachKnown([&](const CellKey& k, Occupancy o) {
    (o == Occupancy::Free ? full_free : full_occupied).insert(k);
  });
  std::size_t free = 0, occupied = 0;
  merged.forEachKnown([&](const CellKey& k, Occupancy o) {
    if (o == Occupancy::Free) {
      ++free;
      EXPECT_TRUE(full_free.count(k)) << "cleared by the merged scan only: " << k.transpose();
    } else {
      ++occupied;
      EXPECT_TRUE(full_occupied.count(k)) << "occupied in the merged scan only: " << k.transpose();
    }
  });
  EXPECT_EQ(occupied, full_occupied.size());
  EXPECT_GT(static_cast<double>(free), 0.97 * static_cast<double>(full_free.size()));
  EXPECT_GT(merged.lastScanStats().merged, s.points.size() / 2);
  EXPECT_LT(merged.lastScanStats().cells_walked, full.lastScanStats().cells_walked * 3 / 4);
  std::cout << "free cells " << free << " of " << full_free.size() << ", cells walked "
            << merged.lastScanStats().cells_walked << " of " << full.lastScanStats().cells_walked
            << "\n";
  // Standing still, the same sweep again and again: each scan keeps other rays, so the merged
  // map comes to clear what the full one does.
  for (int i = 0; i < 7; ++i) {
    full.insertScan(s.origins, s.points);
    merged.insertScan(s.origins, s.points);
  }
  std::cout << "after 8 sweeps from one place: free cells " << merged.numFree() << " of "
            << full.numFree() << "\n";
  EXPECT_GT(static_cast<double>(merged.numFree()), 0.998 * static_cast<double>(full.numFree()));
}

TEST(OccupancyMap, SplitWindowsGiveTheSameMapAsOneWindow) {
  const synthetic::RoomScene scene;
  const synthetic::SyntheticScan s =
      scene.scan(synthetic::RoomScene::poses()[1], 64, 512, 0.01, Vec3(0.4, 0.1, 0.0));
  OccupancyMap one;
  OccupancyConfig small;
  small.scan_window_cells = 150000;  // forces several windows
  OccupancyMap many(small);
  for (int i = 0; i < 2; ++i) {
    one.insertScan(s.origins, s.points);
    many.insertScan(s.origins, s.points);
  }
  EXPECT_EQ(allLogOdds(one), allLogOdds(many));
  EXPECT_GT(one.numFree(), 10000u);
  EXPECT_EQ(one.lastScanStats().windows, 1u);
  EXPECT_GT(many.lastScanStats().windows, 3u);
}

TEST(OccupancyMap, RaysTooLongForAWindowAreWalkedDirectly) {
  const synthetic::RoomScene scene;
  const synthetic::SyntheticScan s = scene.scan(synthetic::RoomScene::poses()[0], 16, 128, 0.0);
  OccupancyMap windowed;
  OccupancyConfig tiny;
  tiny.scan_window_cells = 512;  // smaller than any ray's box: every ray takes the direct walk
  OccupancyMap direct(tiny);
  windowed.insertScan(s.origins, s.points);
  direct.insertScan(s.origins, s.points);
  EXPECT_EQ(allLogOdds(windowed), allLogOdds(direct));
  EXPECT_GT(direct.numOccupied(), 1000u);
  EXPECT_EQ(direct.lastScanStats().direct_rays, s.points.size());
  EXPECT_EQ(direct.lastScanStats().windows, 0u);
}

TEST(OccupancyMap, PortableAndSimdWalksGiveTheSameMap) {
  const synthetic::RoomScene scene;
  OccupancyConfig portable;
  portable.use_simd = false;
  OccupancyMap a, b(portable);
  for (const Pose3& pose : synthetic::RoomScene::poses()) {
    const synthetic::SyntheticScan s = scene.scan(pose, 64, 512, 0.01, Vec3(0.1, 0.05, 0.0));
    a.insertScan(s.origins, s.points);
    b.insertScan(s.origins, s.points);
  }
  EXPECT_EQ(allLogOdds(a), allLogOdds(b));
  EXPECT_EQ(a.lastScanStats().cells_walked, b.lastScanStats().cells_walked);
  EXPECT_GT(a.numFree(), 50000u);
}

TEST(OccupancyMap, JournalListsStateChangesSinceAVersion) {
  OccupancyMap map;
  EXPECT_EQ(map.version(), 0u);
  insertRaysAlongX(map, {10});
  std::vector<CellChange> changes;
  ASSERT_TRUE(map.changesSince(0, changes));
  ASSERT_EQ(changes.size(), 11u);
  for (const CellChange& c : changes) {
    EXPECT_EQ(c.before, Occupancy::Unknown);
    EXPECT_EQ(c.after, map.state(c.key));
  }
  insertRaysAlongX(map, {20});
  insertRaysAlongX(map, {20});
  insertRaysAlongX(map, {20});  // cell 10 turns free (see OccupiedCellTurnsFreeAfterEnoughMisses)
  EXPECT_EQ(map.version(), 4u);
  changes.clear();
  ASSERT_TRUE(map.changesSince(3, changes));
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].key, CellKey(10, 0, 0));
  EXPECT_EQ(changes[0].before, Occupancy::Occupied);
  EXPECT_EQ(changes[0].after, Occupancy::Free);
  changes.clear();
  ASSERT_TRUE(map.changesSince(1, changes));
  EXPECT_EQ(changes.size(), 11u);  // cells 11..19 free, 20 occupied (scan 2), 10 free (scan 4)
  EXPECT_EQ(changes.back().key, CellKey(10, 0, 0));
  changes.clear();
  EXPECT_TRUE(map.changesSince(map.version(), changes));
  EXPECT_TRUE(changes.empty());
}

TEST(OccupancyMap, JournalReportsWhenItNoLongerReachesBack) {
  OccupancyConfig config;
  config.journal_capacity = 1024;
  OccupancyMap map(config);
  const synthetic::RoomScene scene;
  const synthetic::SyntheticScan s = scene.scan(synthetic::RoomScene::poses()[0], 32, 256);
  map.insertScan(s.origins, s.points);  // thousands of changes
  insertRaysAlongX(map, {10});
  std::vector<CellChange> changes;
  EXPECT_FALSE(map.changesSince(0, changes));
  EXPECT_GE(map.journalFloor(), 1u);
  EXPECT_TRUE(map.changesSince(map.journalFloor(), changes));
  EXPECT_GE(changes.size(), 0u);
}

TEST(OccupancyMap, SnapshotKeepsItsStateWhileTheMapChanges) {
  OccupancyMap map;
  insertRaysAlongX(map, {10});
  const std::shared_ptr<const OccupancyMap> snap = map.snapshot();
  insertRaysAlongX(map, {20});
  insertRaysAlongX(map, {20});
  insertRaysAlongX(map, {20});
  EXPECT_EQ(map.state(CellKey(10, 0, 0)), Occupancy::Free);
  EXPECT_EQ(snap->state(CellKey(10, 0, 0)), Occupancy::Occupied);
  EXPECT_EQ(snap->state(CellKey(15, 0, 0)), Occupancy::Unknown);
  EXPECT_FLOAT_EQ(snap->logOdds(CellKey(5, 0, 0)), logOddsOf(0.4));
  EXPECT_EQ(snap->version(), 1u);
  EXPECT_EQ(snap->numFree(), 10u);
  // The writer appended to the journal chunk the snapshot shares; the snapshot sees its own.
  std::vector<CellChange> changes;
  ASSERT_TRUE(snap->changesSince(0, changes));
  EXPECT_EQ(changes.size(), 11u);
}

// The mapping task inserts scans and publishes snapshots; another thread reads them meanwhile.
// Each snapshot must stay internally consistent while the writer copies-on-write (run under
// VANTAGE_SANITIZE=thread to check for races).
TEST(OccupancyMap, SnapshotsStayConsistentWhileAnotherThreadMaps) {
  const synthetic::RoomScene scene;
  std::vector<synthetic::SyntheticScan> scans;
  for (int i = 0; i < 12; ++i) {
    const Pose3 pose = poseFromXyzRpy(-3.0 + 0.8 * i, 0.3 * (i % 3), 0.8, 0, 0, 0.4 * i);
    scans.push_back(scene.scan(pose, 32, 256, 0.01, Vec3::Zero(), i));
  }
  OccupancyMap map;
  std::mutex mutex;
  std::shared_ptr<const OccupancyMap> latest = map.snapshot();
  bool done = false;
  std::thread writer([&] {
    for (const synthetic::SyntheticScan& s : scans) {
      map.insertScan(s.origins, s.points);
      auto snap = map.snapshot();
      std::lock_guard<std::mutex> lock(mutex);
      latest = std::move(snap);
    }
    std::lock_guard<std::mutex> lock(mutex);
    done = true;
  });
  std::size_t checked = 0;
  for (bool finished = false; !finished;) {
    std::shared_ptr<const OccupancyMap> snap;
    {
      std::lock_guard<std::mutex> lock(mutex);
      snap = latest;
      finished = done;
    }
    std::size_t free = 0, occupied = 0;
    snap->forEachKnown(
        [&](const CellKey&, Occupancy s) { (s == Occupancy::Free ? free : occupied) += 1; });
    ASSERT_EQ(free, snap->numFree());
    ASSERT_EQ(occupied, snap->numOccupied());
    std::vector<CellChange> changes;
    ASSERT_TRUE(snap->changesSince(0, changes));
    std::size_t known_from_journal = 0;
    for (const CellChange& c : changes) {
      known_from_journal += (c.before == Occupancy::Unknown) - (c.after == Occupancy::Unknown);
    }
    ASSERT_EQ(known_from_journal, free + occupied);
    ++checked;
  }
  writer.join();
  EXPECT_GT(checked, 0u);
  EXPECT_EQ(latest->version(), scans.size());
}

TEST(OccupancyMap, CopyIsIndependentOfTheOriginal) {
  OccupancyMap map;
  insertRaysAlongX(map, {10});
  OccupancyMap copy(map);
  insertRaysAlongX(copy, {20});
  insertRaysAlongX(map, {5});
  EXPECT_EQ(map.state(CellKey(20, 0, 0)), Occupancy::Unknown);
  EXPECT_EQ(copy.state(CellKey(20, 0, 0)), Occupancy::Occupied);
  EXPECT_EQ(copy.state(CellKey(5, 0, 0)), Occupancy::Free);
  std::vector<CellChange> a, b;
  ASSERT_TRUE(map.changesSince(1, a));
  ASSERT_TRUE(copy.changesSince(1, b));
  ASSERT_EQ(a.size(), 1u);  // cell 5: free → occupied
  EXPECT_EQ(a[0].key, CellKey(5, 0, 0));
  EXPECT_EQ(b.size(), 10u);  // cells 11..19 free, 20 occupied
  OccupancyMap assigned;
  assigned = copy;
  EXPECT_EQ(allLogOdds(assigned), allLogOdds(copy));
}

TEST(OccupancyMap, FirstAlongReturnsTheFirstCellInTheStopMask) {
  OccupancyMap map;
  insertRaysAlongX(map, {10});
  const Vec3 a(0.05, 0.05, 0.05), b(2.05, 0.05, 0.05);
  const unsigned occupied = 1u << static_cast<unsigned>(Occupancy::Occupied);
  const unsigned unknown = 1u << static_cast<unsigned>(Occupancy::Unknown);
  const unsigned free = 1u << static_cast<unsigned>(Occupancy::Free);
  EXPECT_EQ(map.firstAlong(a, b, occupied), CellKey(10, 0, 0));
  EXPECT_EQ(map.firstAlong(a, b, unknown), CellKey(11, 0, 0));
  EXPECT_EQ(map.firstAlong(a, b, free), CellKey(0, 0, 0));
  EXPECT_EQ(map.firstAlong(a, Vec3(0.95, 0.05, 0.05), occupied | unknown), std::nullopt);
  EXPECT_EQ(map.firstAlong(b, a, occupied | free), CellKey(10, 0, 0));
}

TEST(OccupancyMap, FrontierCellsAreFreeCellsNextToUnknown) {
  OccupancyMap map;
  insertRaysAlongX(map, {10});
  EXPECT_TRUE(map.isFrontier(CellKey(4, 0, 0)));
  EXPECT_FALSE(map.isFrontier(CellKey(10, 0, 0)));  // occupied
  EXPECT_FALSE(map.isFrontier(CellKey(4, 1, 0)));   // unknown
  EXPECT_EQ(map.frontierCells().size(), 10u);

  const synthetic::RoomScene scene;
  OccupancyMap room;
  for (const Pose3& pose : synthetic::RoomScene::poses()) {
    const synthetic::SyntheticScan s = scene.scan(pose, 64, 512);
    room.insertScan(s.origins, s.points);
  }
  std::set<CellKey, KeyLess> expected;
  std::size_t interior_free = 0;
  room.forEachKnown([&](const CellKey& k, Occupancy s) {
    if (room.isFrontier(k)) expected.insert(k);
    if (s == Occupancy::Free && !room.isFrontier(k)) ++interior_free;
  });
  const std::vector<CellKey> all = room.frontierCells();
  const std::set<CellKey, KeyLess> got(all.begin(), all.end());
  EXPECT_EQ(got.size(), all.size());
  EXPECT_TRUE(got == expected);
  EXPECT_GT(expected.size(), 100u);
  EXPECT_GT(interior_free, 10000u);
  const Aabb3 box = Aabb3::fromMinMax(Vec3(0, 0, 0), Vec3(3, 3, 3));
  std::size_t in_box = 0;
  for (const CellKey& k : expected) in_box += box.contains(room.centerOf(k)) ? 1 : 0;
  EXPECT_EQ(room.frontierCells(box).size(), in_box);
}

TEST(OccupancyMap, AccessorAndBatchQueriesMatchState) {
  const synthetic::RoomScene scene;
  OccupancyMap map;
  const synthetic::SyntheticScan s = scene.scan(synthetic::RoomScene::poses()[0], 64, 512);
  map.insertScan(s.origins, s.points);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> x(-70, 110), y(-60, 60), z(-5, 35);
  std::vector<CellKey> keys;
  for (int i = 0; i < 20000; ++i) keys.emplace_back(x(rng), y(rng), z(rng));
  std::vector<Occupancy> batch(keys.size());
  map.states(keys, batch);
  OccupancyMap::Accessor acc = map.accessor();
  std::size_t known = 0;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    ASSERT_EQ(acc.state(keys[i]), map.state(keys[i]));
    ASSERT_EQ(batch[i], map.state(keys[i]));
    known += batch[i] != Occupancy::Unknown ? 1 : 0;
  }
  EXPECT_GT(known, 1000u);
}

TEST(OccupancyMap, CountsAndBoundsMatchTheKnownCells) {
  const synthetic::RoomScene scene;
  OccupancyMap map;
  for (const Pose3& pose : synthetic::RoomScene::poses()) {
    const synthetic::SyntheticScan s = scene.scan(pose, 32, 256, 0.01);
    map.insertScan(s.origins, s.points);
  }
  std::size_t free = 0, occupied = 0;
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(1 << 30), hi = -lo;
  map.forEachKnown([&](const CellKey& k, Occupancy s) {
    (s == Occupancy::Free ? free : occupied) += 1;
    lo = lo.cwiseMin(k);
    hi = hi.cwiseMax(k);
  });
  EXPECT_EQ(map.numFree(), free);
  EXPECT_EQ(map.numOccupied(), occupied);
  const Aabb3 bounds = map.knownBounds();
  EXPECT_TRUE(bounds.min.isApprox(lo.cast<double>() * 0.1));
  EXPECT_TRUE(bounds.max.isApprox((hi.cast<double>().array() + 1.0).matrix() * 0.1));
  EXPECT_TRUE(OccupancyMap().knownBounds().empty());
  EXPECT_GT(map.memoryBytes(), map.numBlocks() * 2048);
}

TEST(OccupancyMap, WritesAnOctomapBinaryTreeThatLoadsBack) {
  const synthetic::RoomScene scene;
  OccupancyMap map;
  const synthetic::SyntheticScan s = scene.scan(synthetic::RoomScene::poses()[2], 64, 512, 0.01);
  map.insertScan(s.origins, s.points);
  std::stringstream bt;
  map.writeBinaryOctomap(bt);
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(bt));
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.1);
  std::size_t checked = 0;
  map.forEachKnown([&](const CellKey& k, Occupancy state) {
    const octomap::OcTreeNode* node =
        tree.search(octomap::OcTreeKey(k.x() + 32768, k.y() + 32768, k.z() + 32768));
    ASSERT_NE(node, nullptr);
    EXPECT_EQ(tree.isNodeOccupied(node), state == Occupancy::Occupied);
    ++checked;
  });
  EXPECT_EQ(checked, map.numFree() + map.numOccupied());
  // Nothing more than what we know: the tree's leaves cover exactly our known cells.
  std::size_t cells = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const std::size_t span = std::size_t{1} << (tree.getTreeDepth() - it.getDepth());
    cells += span * span * span;
  }
  EXPECT_EQ(cells, checked);
}

}  // namespace
}  // namespace vantage::mapping
