// The planner's rules: frontier and column bookkeeping of the grid, dynamic PRM pruning, A* with
// shortcutting, PDLS (semantic coverage removal, NBV reward order, negligible-reward stop),
// semantic viewpoint removal and re-selection, and whole cycles.
#include "core/planning/planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/planning/pdls.h"
#include "core/planning/planning_grid.h"
#include "core/planning/prm.h"
#include "core/planning/saesm.h"
#include "tests/unit/core/planning/cell_box.h"

namespace vantage::planning {
namespace {

constexpr double kRes = 0.1;

// Changes that set every cell of the box [lo, hi) to `s`.
std::vector<CellChange> box(const Vec3& lo, const Vec3& hi, Occupancy s) {
  return test::cellBox(lo, hi, s, kRes);
}

GridConfig smallGrid() {
  GridConfig g;
  g.bounds = BoundsConfig{-10, -10, -0.5, 10, 10, 3.0};
  return g;
}

GridFootprint huskyFootprint() { return GridFootprint{0.7, 0.4, 0.68, 0.1}; }

RobotProfile husky() {
  RobotProfile r;
  r.length_m = 1.0;
  r.width_m = 0.6;
  r.height_m = 0.7;
  r.linear_speed_max_mps = 2.0;
  r.angular_speed_max_radps = 1.0;
  r.lidar.z_m = 0.7;
  r.camera.z_m = 0.9;
  return r;
}

TEST(PlanningGrid, TracksFrontierCellsFromChanges) {
  PlanningGrid g(smallGrid(), huskyFootprint(), kRes);
  g.apply(box(Vec3(0, 0, 0.1), Vec3(1, 1, 1.0), Occupancy::Free));
  // Every free cell on the box's faces inside the frontier band borders unknown space.
  EXPECT_GT(g.numFrontierCells(), 0u);
  EXPECT_TRUE(g.isFrontier(100, 100, 6));   // x = 0.0 face (grid origin -10 m → index 100)
  EXPECT_FALSE(g.isFrontier(105, 105, 6));  // interior
  const std::size_t before = g.numFrontierCells();
  // Knowing the neighbourhood on the -x side removes that face's frontier.
  g.apply(box(Vec3(-1, 0, 0.1), Vec3(0, 1, 1.0), Occupancy::Occupied));
  EXPECT_FALSE(g.isFrontier(100, 105, 6));
  EXPECT_LT(g.numFrontierCells(), before);
}

TEST(PlanningGrid, InflatesOccupiedColumnsAtTheThreeClearances) {
  PlanningGrid g(smallGrid(), huskyFootprint(), kRes);
  g.apply(box(Vec3(0, 0, 0.1), Vec3(0.1, 0.1, 0.5), Occupancy::Occupied));  // a thin post
  EXPECT_TRUE(g.blockedAt(Vec2(0.05, 0.05), Clearance::Contact));
  EXPECT_TRUE(g.blockedAt(Vec2(0.4, 0.05), Clearance::Body));
  EXPECT_FALSE(g.blockedAt(Vec2(0.62, 0.05), Clearance::Body));
  EXPECT_TRUE(g.blockedAt(Vec2(0.62, 0.05), Clearance::Turn));
  EXPECT_FALSE(g.blockedAt(Vec2(0.87, 0.05), Clearance::Turn));
  // Occupied only in the floor cell (below the obstacle band) blocks nothing.
  g.apply(box(Vec3(3, 3, 0.0), Vec3(3.1, 3.1, 0.1), Occupancy::Occupied));
  EXPECT_FALSE(g.blockedAt(Vec2(3.05, 3.05), Clearance::Contact));
  // Freeing the post unblocks again.
  g.apply(box(Vec3(0, 0, 0.1), Vec3(0.1, 0.1, 0.5), Occupancy::Free));
  EXPECT_FALSE(g.blockedAt(Vec2(0.05, 0.05), Clearance::Contact));
}

// The body box stepped sideways (a legged base) against the columns: it meets what its box
// meets anywhere along the step, held at its heading.
TEST(PlanningGrid, ASweptBodyBoxMeetsEveryColumnItsBoxTouchesAlongTheStep) {
  PlanningGrid g(smallGrid(), huskyFootprint(), kRes);
  g.apply(box(Vec3(-2, -2, 0.1), Vec3(4, 3, 1.0), Occupancy::Free));
  g.apply(box(Vec3(0, 1.0, 0.1), Vec3(3, 1.1, 1.0), Occupancy::Occupied));  // a wall along x
  const Vec2 a(1.5, -0.55), b(1.5, 0.55);
  // Half extents 0.6 × 0.4 (body and safe distance): facing along the wall the box reaches
  // y 0.95 at the end, facing it 1.15.
  EXPECT_TRUE(g.sweptBoxClear(a, b, 0.0, 0.6, 0.4, true));
  EXPECT_TRUE(g.sweptBoxClear(a, b, kPi, 0.6, 0.4, true));
  EXPECT_FALSE(g.sweptBoxClear(a, b, 0.5 * kPi, 0.6, 0.4, false));
  // A post only the box in between passes over (x 2.0–2.1, y 0–0.1; the box reaches x 2.1).
  g.apply(box(Vec3(2.0, 0.0, 0.1), Vec3(2.1, 0.1, 1.0), Occupancy::Occupied));
  EXPECT_TRUE(g.sweptBoxClear(a, a, 0.0, 0.6, 0.4, true));
  EXPECT_TRUE(g.sweptBoxClear(b, b, 0.0, 0.6, 0.4, true));
  EXPECT_FALSE(g.sweptBoxClear(a, b, 0.0, 0.6, 0.4, false));
  // Unknown columns: clear only without known_only.
  EXPECT_FALSE(g.sweptBoxClear(Vec2(5.0, 0.0), Vec2(5.0, 0.5), 0.0, 0.6, 0.4, true));
  EXPECT_TRUE(g.sweptBoxClear(Vec2(5.0, 0.0), Vec2(5.0, 0.5), 0.0, 0.6, 0.4, false));
  // Out of bounds: blocked.
  EXPECT_FALSE(g.sweptBoxClear(Vec2(9.8, 0.0), Vec2(9.8, 0.5), 0.0, 0.6, 0.4, false));
}

TEST(PlanningGrid, ColumnsAreKnownFreeOnlyWithEnoughFreeBandAndNoOccupiedCell) {
  PlanningGrid g(smallGrid(), huskyFootprint(), kRes);
  g.apply(box(Vec3(0, 0, 0.4), Vec3(1, 1, 0.7), Occupancy::Free));  // upper half of the band
  EXPECT_TRUE(g.knownFreeAt(Vec2(0.5, 0.5)));
  g.apply(box(Vec3(2, 0, 0.6), Vec3(3, 1, 0.7), Occupancy::Free));  // one cell of six
  EXPECT_FALSE(g.knownFreeAt(Vec2(2.5, 0.5)));
  g.apply(box(Vec3(0.5, 0.5, 0.2), Vec3(0.6, 0.6, 0.3), Occupancy::Occupied));
  EXPECT_FALSE(g.knownFreeAt(Vec2(0.55, 0.55)));
}

TEST(PlanningGrid, InformationGainCountsVisibleUnknownCellsAndTheFrontierItSees) {
  PlanningGrid g(smallGrid(), huskyFootprint(), kRes);
  g.apply(box(Vec3(-2, -2, 0.1), Vec3(2, 2, 2.0), Occupancy::Free));
  g.apply(box(Vec3(-2, -2, 0.0), Vec3(2, 2, 0.1), Occupancy::Occupied));  // the floor
  const auto rays = PlanningGrid::makeRays(72, 8, 45.0);
  std::vector<int> bins;
  const double open = g.informationGain(Vec3(0, 0, 0.7), rays, 5.0, &bins);
  EXPECT_GT(open, 1000.0);
  EXPECT_FALSE(bins.empty());
  // Walls all round: nothing unknown is visible any more, no frontier is seen.
  g.apply(box(Vec3(-2.1, -2.1, 0.0), Vec3(2.1, -2.0, 3.0), Occupancy::Occupied));
  g.apply(box(Vec3(-2.1, 2.0, 0.0), Vec3(2.1, 2.1, 3.0), Occupancy::Occupied));
  g.apply(box(Vec3(-2.1, -2.0, 0.0), Vec3(-2.0, 2.0, 3.0), Occupancy::Occupied));
  g.apply(box(Vec3(2.0, -2.0, 0.0), Vec3(2.1, 2.0, 3.0), Occupancy::Occupied));
  g.apply(box(Vec3(-2, -2, 2.0), Vec3(2, 2, 2.1), Occupancy::Occupied));
  bins.clear();
  EXPECT_LT(g.informationGain(Vec3(0, 0, 0.7), rays, 5.0, &bins), 0.02 * open);
}

class PrmTest : public ::testing::Test {
 protected:
  PrmTest() : grid_(smallGrid(), huskyFootprint(), kRes), prm_(PrmConfig{}, grid_, true) {}
  PlanningGrid grid_;
  Prm prm_;
  Rng rng_{3};
};

TEST_F(PrmTest, AggressiveSamplingUsesUnknownSpaceAndKeepsSpacing) {
  EXPECT_GT(prm_.sample(grid_, rng_, Vec2(-5, -5), Vec2(5, 5)), 50);
  for (const PrmNode& a : prm_.nodes()) {
    for (const PrmNode& b : prm_.nodes()) {
      if (&a != &b && a.alive && b.alive) {
        ASSERT_GE((a.p - b.p).norm(), PrmConfig{}.node_spacing_m);
      }
    }
  }
  EXPECT_GT(prm_.numEdges(), static_cast<std::size_t>(prm_.numAlive()));
  // Without AGC nothing can be sampled in an unknown world.
  Prm conservative(PrmConfig{}, grid_, false);
  EXPECT_EQ(conservative.sample(grid_, rng_, Vec2(-5, -5), Vec2(5, 5)), 0);
}

TEST_F(PrmTest, PrunesNodesAndEdgesThatBecameOccupiedInsideTheLphOnly) {
  prm_.sample(grid_, rng_, Vec2(-8, -8), Vec2(8, 8));
  const int before = prm_.numAlive();
  // A wall across y at x = 0 (inside the LPH) and one at x = 6 (outside it).
  grid_.apply(box(Vec3(-0.05, -8, 0.1), Vec3(0.05, 8, 1.0), Occupancy::Occupied));
  grid_.apply(box(Vec3(5.95, -8, 0.1), Vec3(6.05, 8, 1.0), Occupancy::Occupied));
  int edges = 0;
  const int removed = prm_.prune(grid_, Vec2(-3, -8), Vec2(3, 8), &edges);
  EXPECT_GT(removed, 0);
  EXPECT_GT(edges, 0);
  EXPECT_EQ(prm_.numAlive(), before - removed);
  bool crossing_at_6 = false;
  for (const PrmNode& n : prm_.nodes()) {
    if (!n.alive) continue;
    if (std::abs(n.p.x()) < 2.5) {
      EXPECT_FALSE(grid_.blockedAt(n.p, Clearance::Turn));
      for (const PrmEdge& e : n.edges) {
        EXPECT_TRUE(grid_.segmentClear(n.p, prm_.node(e.to).p, Clearance::Body, false));
      }
    }
    for (const PrmEdge& e : n.edges) {
      const Vec2 q = prm_.node(e.to).p;
      crossing_at_6 = crossing_at_6 || ((n.p.x() - 6) * (q.x() - 6) < 0);
    }
  }
  EXPECT_TRUE(crossing_at_6) << "edges outside the LPH are left for a later prune";
}

// A corridor 1.4 m wide and 5 m long, the only way between two open halves: the body fits
// (0.4 m), the turning circle (0.68 m) does not, and it is twice as long as the longest edge.
// Corridor nodes carry paths through it, straight; without them nothing crosses.
TEST_F(PrmTest, CorridorNodesCarryPathsStraightThroughAPassageTooNarrowToTurnIn) {
  PrmConfig on;
  on.corridor_nodes = true;
  Prm prm(on, grid_, true);  // (the fixture's has them off, the default)
  grid_.apply(box(Vec3(-2.5, 0.7, 0.1), Vec3(2.5, 10, 1.0), Occupancy::Occupied));
  grid_.apply(box(Vec3(-2.5, -10, 0.1), Vec3(2.5, -0.7, 1.0), Occupancy::Occupied));
  ASSERT_TRUE(grid_.blockedAt(Vec2(0, 0), Clearance::Turn));
  ASSERT_FALSE(grid_.blockedAt(Vec2(0, 0), Clearance::Body));
  EXPECT_TRUE(prm.corridorAt(grid_, Vec2(0, 0)));
  EXPECT_TRUE(prm.corridorAt(grid_, Vec2(-2.0, -0.1)));
  EXPECT_FALSE(prm.corridorAt(grid_, Vec2(-2.6, 0.0)));  // room to turn 0.5 m away
  EXPECT_FALSE(prm.corridorAt(grid_, Vec2(-5, 0)));      // open space
  EXPECT_FALSE(prm.corridorAt(grid_, Vec2(0, 0.3)));     // the body does not fit

  PrmConfig off;
  off.corridor_nodes = false;
  Prm without(off, grid_, true);
  Rng rng_off{3};
  for (int i = 0; i < 20; ++i) {
    prm.sample(grid_, rng_, Vec2(-8, -3), Vec2(8, 3));
    without.sample(grid_, rng_off, Vec2(-8, -3), Vec2(8, 3));
  }
  const auto farSide = [](const Prm& prm, const PrmTree& tree) {
    int best = -1;
    for (int id = 0; id < static_cast<int>(prm.nodes().size()); ++id) {
      if (prm.node(id).alive && tree.reachable(id) && prm.node(id).p.x() > 4.0) best = id;
    }
    return best;
  };
  EXPECT_LT(farSide(without, without.shortestFrom(grid_, Vec2(-5, 0))), 0);
  const PrmTree tree = prm.shortestFrom(grid_, Vec2(-5, 0));
  const int goal = farSide(prm, tree);
  ASSERT_GE(goal, 0);
  const auto path = prm.pathTo(tree, goal);
  int corridor = 0;
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    if (std::abs(path[i].x()) > 2.0) continue;
    ++corridor;
    // Inside the corridor the path keeps to its line within corridor_turn_deg at every node.
    const Vec2 a = (path[i] - path[i - 1]).normalized(), b = (path[i + 1] - path[i]).normalized();
    EXPECT_GE(a.dot(b), std::cos(PrmConfig{}.corridor_turn_deg * kPi / 180.0) - 1e-9);
  }
  EXPECT_GT(corridor, 0);
  // A corridor node lets a path go on straight, not turn off sideways.
  int id = goal;
  while (id >= 0 && !prm.node(id).corridor) id = tree.parent[static_cast<std::size_t>(id)];
  ASSERT_GE(id, 0);
  const int parent = tree.parent[static_cast<std::size_t>(id)];
  const Vec2 from = parent >= 0 ? prm.node(parent).p : tree.root;
  const Vec2 dir = (prm.node(id).p - from).normalized();
  EXPECT_TRUE(prm.passes(tree, id, prm.node(id).p + 0.7 * dir));
  EXPECT_FALSE(prm.passes(tree, id, prm.node(id).p + 0.7 * Vec2(-dir.y(), dir.x())));
}

TEST_F(PrmTest, ShortestPathGoesAroundAWallAndShortcutsKeepClearance) {
  grid_.apply(box(Vec3(-0.05, -3, 0.1), Vec3(0.05, 3, 1.0), Occupancy::Occupied));
  prm_.sample(grid_, rng_, Vec2(-6, -6), Vec2(6, 6));
  const int goal = prm_.addNode(grid_, Vec2(3.0, 0.3));
  const PrmTree tree = prm_.shortestFrom(grid_, Vec2(-3, 0));
  ASSERT_TRUE(tree.reachable(goal >= 0 ? goal : 0));
  const int target = goal >= 0 ? goal : 0;
  const auto path = prm_.pathTo(tree, target);
  ASSERT_GE(path.size(), 3u);
  double ymax = 0;
  for (const Vec2& p : path) ymax = std::max(ymax, std::abs(p.y()));
  EXPECT_GT(ymax, 3.0);  // around the wall's end
  const auto short_path = prm_.shortcut(grid_, path);
  EXPECT_LE(short_path.size(), path.size());
  double len = 0, short_len = 0;
  for (std::size_t i = 1; i < path.size(); ++i) len += (path[i] - path[i - 1]).norm();
  for (std::size_t i = 1; i < short_path.size(); ++i) {
    short_len += (short_path[i] - short_path[i - 1]).norm();
    EXPECT_TRUE(grid_.segmentClear(short_path[i - 1], short_path[i], Clearance::Body, false));
  }
  EXPECT_LE(short_len, len + 1e-9);
}

// A wall with a 1.5 m door: the jambs keep nodes (which need room to turn) 0.8 m away, so a
// crossing edge is longer than most of a dense side's edges. The roadmap still links through.
TEST_F(PrmTest, DenseRoadmapsOnBothSidesOfADoorAreLinkedThroughIt) {
  grid_.apply(box(Vec3(-0.05, -8, 0.1), Vec3(0.05, -0.75, 1.0), Occupancy::Occupied));
  grid_.apply(box(Vec3(-0.05, 0.75, 0.1), Vec3(0.05, 8, 1.0), Occupancy::Occupied));
  for (int i = 0; i < 6; ++i) prm_.sample(grid_, rng_, Vec2(-6, -6), Vec2(6, 6));
  const PrmTree tree = prm_.shortestFrom(grid_, Vec2(-3, 0));
  int far_side = 0, reached = 0;
  for (int id = 0; id < static_cast<int>(prm_.nodes().size()); ++id) {
    const PrmNode& n = prm_.node(id);
    if (!n.alive || n.p.x() < 1.0) continue;
    ++far_side;
    reached += tree.reachable(id);
  }
  ASSERT_GT(far_side, 20);
  EXPECT_EQ(reached, far_side);
}

// An edge pruned while a cell on it was occupied (noise that later clears) comes back when the
// node is re-linked; nodes that already fill the spacing would never be added again to make it.
TEST_F(PrmTest, AnEdgePrunedByACellThatClearsAgainIsLinkedAgain) {
  const int a = prm_.addNode(grid_, Vec2(-1.0, 0.0));
  const int b = prm_.addNode(grid_, Vec2(1.0, 0.0));
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  auto linked = [&] {
    const auto& e = prm_.node(a).edges;
    return std::any_of(e.begin(), e.end(), [&](const PrmEdge& x) { return x.to == b; });
  };
  ASSERT_TRUE(linked());
  grid_.apply(box(Vec3(0.0, -0.1, 0.3), Vec3(0.1, 0.0, 0.4), Occupancy::Occupied));
  prm_.prune(grid_, Vec2(-5, -5), Vec2(5, 5));
  EXPECT_FALSE(linked());
  EXPECT_EQ(prm_.relink(grid_, Vec2(-5, -5), Vec2(5, 5), 10), 0);  // still blocked
  auto cleared = box(Vec3(0.0, -0.1, 0.3), Vec3(0.1, 0.0, 0.4), Occupancy::Free);
  for (auto& c : cleared) c.before = Occupancy::Occupied;
  grid_.apply(cleared);
  EXPECT_EQ(prm_.relink(grid_, Vec2(-5, -5), Vec2(5, 5), 10), 1);
  EXPECT_TRUE(linked());
  EXPECT_EQ(prm_.relink(grid_, Vec2(-5, -5), Vec2(5, 5), 10), 0);  // never twice
}

TEST(Pdls, SemanticViewpointsComeFirstAndRemoveTheFrontierTheyCover) {
  const std::vector<FrontierBin> f = {{1, 50}, {2, 50}, {3, 50}};
  const std::vector<PdlsCandidate> sem = {{0, 0.0, {1, 2}}};
  // Geometric 10 would cover bins 1, 2 (already covered by the semantic one): dropped.
  const std::vector<PdlsCandidate> geo = {{10, 100.0, {1, 2}}, {11, 50.0, {3}}};
  const PdlsResult r = runPdls(f, sem, geo, PdlsConfig{});
  EXPECT_EQ(r.semantic, std::vector<int>{0});
  EXPECT_EQ(r.geometric, std::vector<int>{11});
  ASSERT_EQ(r.steps.size(), 3u);
  EXPECT_TRUE(r.steps[0].semantic);
  EXPECT_EQ(r.steps[1].id, 10);
  EXPECT_FALSE(r.steps[1].accepted);
  EXPECT_EQ(r.steps[1].new_coverage, 0.0);
  EXPECT_EQ(r.uncovered_cells, 0.0);
}

TEST(Pdls, GeometricViewpointsAreSampledInDescendingNbvReward) {
  const std::vector<FrontierBin> f = {{1, 30}, {2, 30}, {3, 30}, {4, 30}};
  const std::vector<PdlsCandidate> geo = {
      {7, 10.0, {1}}, {8, 40.0, {2, 3}}, {9, 25.0, {3, 4}}, {6, 40.0, {1, 2}}};
  const PdlsResult r = runPdls(f, {}, geo, PdlsConfig{});
  ASSERT_EQ(r.steps.size(), 3u);
  // 6 and 8 tie on reward: the lower id first.
  EXPECT_EQ(r.steps[0].id, 6);
  EXPECT_EQ(r.steps[1].id, 8);
  EXPECT_EQ(r.steps[2].id, 9);
  // 8 only adds bin 3 (30 cells ≥ 15) and is kept; 9 then adds bin 4 and the frontier queue
  // is empty, so 7 is never sampled.
  EXPECT_EQ(r.geometric, (std::vector<int>{6, 8, 9}));
  EXPECT_EQ(r.stop, PdlsStop::FrontierQueueEmpty);
}

TEST(Pdls, StopsWhenTheRewardBecomesNegligible) {
  const std::vector<FrontierBin> f = {{1, 30}, {2, 30}, {3, 30}};
  PdlsConfig config;
  config.min_reward = 5.0;
  const std::vector<PdlsCandidate> geo = {{1, 9.0, {1}}, {2, 4.0, {2}}, {3, 1.0, {3}}};
  const PdlsResult r = runPdls(f, {}, geo, config);
  EXPECT_EQ(r.geometric, std::vector<int>{1});
  EXPECT_EQ(r.stop, PdlsStop::NegligibleReward);
  EXPECT_EQ(r.steps.size(), 1u);
  EXPECT_EQ(r.uncovered_cells, 60.0);
}

TEST(Pdls, RejectsInsignificantIncrementalCoverageAndStopsOnAnEmptyFrontierQueue) {
  const std::vector<FrontierBin> f = {{1, 100}, {2, 5}};
  const std::vector<PdlsCandidate> geo = {{1, 9.0, {2}}, {2, 8.0, {1}}, {3, 7.0, {1, 2}}};
  const PdlsResult r = runPdls(f, {}, geo, PdlsConfig{});
  EXPECT_EQ(r.geometric, std::vector<int>{2});  // 1 adds 5 < 15 cells
  EXPECT_EQ(r.uncovered_cells, 5.0);
  const PdlsResult all = runPdls({{1, 100}}, {}, {{1, 9.0, {1}}, {2, 8.0, {1}}}, PdlsConfig{});
  EXPECT_EQ(all.stop, PdlsStop::FrontierQueueEmpty);
  EXPECT_EQ(all.steps.size(), 1u);
}

// A 10 × 6 m room with walls, free inside up to 2 m, unknown elsewhere; a box object inside.
class PlannerTest : public ::testing::Test {
 protected:
  static PlannerConfig config() {
    PlannerConfig c;
    c.grid.bounds = BoundsConfig{-10, -10, -0.5, 10, 10, 3.0};
    c.regions.grid_size_m = 5.0;
    c.regions.lph_half_m = 8.0;
    c.semantic.confirmed_only = false;
    return c;
  }
  PlannerTest() : planner_(config(), husky()) {}
  explicit PlannerTest(const PlannerConfig& c, const RobotProfile& r = husky()) : planner_(c, r) {}

  void openRoom() {
    planner_.applyChanges(box(Vec3(-5, -3, 0.1), Vec3(5, 3, 2.0), Occupancy::Free));
    planner_.applyChanges(box(Vec3(-5, -3, 0.0), Vec3(5, 3, 0.1), Occupancy::Occupied));  // floor
  }
  // A dead-end gap x 0..3, 1.3 m wide, open towards -x: the body fits (0.4 m clearance and a
  // cell each side), its turning circle (0.68 m) does not.
  void deadEndGap() {
    planner_.applyChanges(box(Vec3(0, 0.65, 0.1), Vec3(3, 0.75, 1.0), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(0, -0.75, 0.1), Vec3(3, -0.65, 1.0), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(3, -0.75, 0.1), Vec3(3.1, 0.75, 1.0), Occupancy::Occupied));
  }
  // A corridor room along x, closed but for its +x end: all the frontier is there, in regions
  // outside the LPH of a robot at x = -3 (the LPH reaches x = 5).
  void openEndedCorridor() {
    planner_.applyChanges(box(Vec3(-9.5, -3, 0.1), Vec3(9.5, 3, 2.0), Occupancy::Free));
    planner_.applyChanges(box(Vec3(-9.5, -3, 0.0), Vec3(9.5, 3, 0.1), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(-9.6, -3.1, 0.0), Vec3(9.6, -3.0, 2.1), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(-9.6, 3.0, 0.0), Vec3(9.6, 3.1, 2.1), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(-9.6, -3.0, 0.0), Vec3(-9.5, 3.0, 2.1), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(-9.5, -3, 2.0), Vec3(9.5, 3, 2.1), Occupancy::Occupied));
  }
  void closeRoom() {
    planner_.applyChanges(box(Vec3(-5.1, -3.1, 0.0), Vec3(5.1, -3.0, 3.0), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(-5.1, 3.0, 0.0), Vec3(5.1, 3.1, 3.0), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(-5.1, -3.0, 0.0), Vec3(-5.0, 3.0, 3.0), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(5.0, -3.0, 0.0), Vec3(5.1, 3.0, 3.0), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(-5, -3, 2.0), Vec3(5, 3, 2.1), Occupancy::Occupied));
  }
  static mapping::ObjectSummary object(int id) {
    mapping::ObjectSummary o;
    o.id = id;
    o.label = "crate";
    o.W_box = Aabb3::fromMinMax(Vec3(1.0, -0.4, 0.0), Vec3(1.8, 0.4, 0.8));
    for (double x = 1.05; x < 1.8; x += 0.1) {
      for (double y = -0.35; y < 0.4; y += 0.1) {
        for (double z = 0.05; z < 0.8; z += 0.1) o.W_voxels.emplace_back(x, y, z);
      }
    }
    o.sectors.assign(8, {});
    o.observations = 3;
    o.confirmed = true;
    return o;
  }
  Plan cycle(Pose2 robot, TimeNs t, std::span<const mapping::ObjectSummary> objects = {}) {
    PlanInput in;
    in.robot = robot;
    in.stamp = t;
    in.objects = objects;
    return planner_.plan(in);
  }
  Planner planner_;
};

TEST_F(PlannerTest, TravelTimeAddsHeadingChangeOverOmegaToDistanceOverV) {
  // v = 2 m/s, ω = 1 rad/s (the profile's maxima).
  EXPECT_NEAR(planner_.travelTime({Vec2(0, 0), Vec2(2, 0)}, 0.0), 1.0, 1e-9);
  EXPECT_NEAR(planner_.travelTime({Vec2(0, 0), Vec2(2, 0), Vec2(2, 2)}, 0.0), 2.0 + kPi / 2, 1e-9);
  EXPECT_NEAR(planner_.travelTime({Vec2(0, 0), Vec2(0, 2)}, 0.0), 1.0 + kPi / 2, 1e-9);
  // Moving at 1 m/s along +x, heading back to -x first means stopping (1 m/s²: 1 s).
  EXPECT_NEAR(planner_.travelTime({Vec2(0, 0), Vec2(-2, 0)}, 0.0, 1.0), 1.0 + kPi + 1.0, 1e-9);
}

TEST_F(PlannerTest, PlansAPathToAViewpointWhileFrontierRemains) {
  openRoom();
  Plan p;
  for (int i = 0; i < 3; ++i) p = cycle(Pose2{-3, 0, 0}, i * 100 * kNsPerMs);
  ASSERT_EQ(p.status, PlanStatus::Path) << (p.events.empty() ? "" : p.events.back().reason);
  EXPECT_FALSE(p.exploration_complete);
  ASSERT_GE(p.path.size(), 2u);
  EXPECT_NEAR(p.path.front().p.x(), -3.0, 1e-9);
  EXPECT_FALSE(p.viewpoints.empty());
  EXPECT_EQ(p.order.size(), p.viewpoints.size());
  EXPECT_GT(p.stats.frontier_cells, 0u);
  EXPECT_GT(p.path_length_m, 0.0);
}

TEST_F(PlannerTest, TheInputsLowObstaclesBlockTheMirrorUntilTheLayerFreesThem) {
  openRoom();
  const mapping::LowObstacleSet low(kRes, 0.0, 1, {mapping::ColumnKey{0, 0}.packed()});
  PlanInput in;
  in.robot = Pose2{-3, 0, 0};
  in.low = &low;
  planner_.plan(in);
  EXPECT_TRUE(planner_.grid().blockedAt(Vec2(0.05, 0.05), Clearance::Contact));
  EXPECT_TRUE(planner_.grid().blockedAt(Vec2(0.45, 0.05), Clearance::Body));
  const mapping::LowObstacleSet freed(kRes, 0.0, 2, {});
  in.low = &freed;
  in.stamp = 100 * kNsPerMs;
  planner_.plan(in);
  EXPECT_FALSE(planner_.grid().blockedAt(Vec2(0.05, 0.05), Clearance::Contact));
}

TEST_F(PlannerTest, AViewpointWhosePathsTheSafetyTaskKeepsRefusingIsAbandoned) {
  openRoom();
  Plan p;
  for (int i = 0; i < 3; ++i) p = cycle(Pose2{-3, 0, 0}, i * 100 * kNsPerMs);
  ASSERT_EQ(p.status, PlanStatus::Path);
  const Vec2 goal = p.path.back().p;
  // The SAESM refuses every plan (it sees the path blocked where the roadmap does not).
  bool abandoned = false;
  for (int i = 3; i < 3 + 12 && !abandoned; ++i) {
    PlanInput in;
    in.robot = Pose2{-3, 0, 0};
    in.stamp = i * 100 * kNsPerMs;
    in.refused_plan = p.sequence;
    p = planner_.plan(in);
    for (const auto& e : p.events) {
      abandoned = abandoned || (e.what == "viewpoint_abandoned" &&
                                e.reason.find("refused") != std::string::npos);
    }
  }
  EXPECT_TRUE(abandoned);
  // The next plan heads elsewhere.
  if (p.status == PlanStatus::Path) {
    EXPECT_GT((p.path.back().p - goal).norm(), 0.3);
  }
}

TEST_F(PlannerTest, EveryMethodAndTheNoAgcAblationPlanOnTheSameComponents) {
  for (const std::string method : {"ours", "lgs", "nbv", "frontier"}) {
    for (const bool aggressive : {true, false}) {
      PlannerConfig c = config();
      c.planner = method;
      c.aggressive = aggressive;
      Planner p(c, husky());
      p.applyChanges(box(Vec3(-5, -3, 0.1), Vec3(5, 3, 2.0), Occupancy::Free));
      p.applyChanges(box(Vec3(-5, -3, 0.0), Vec3(5, 3, 0.1), Occupancy::Occupied));
      Plan plan;
      for (int i = 0; i < 3; ++i) {
        PlanInput in;
        in.robot = Pose2{-3, 0, 0};
        in.stamp = i * 100 * kNsPerMs;
        plan = p.plan(in);
      }
      ASSERT_EQ(plan.status, PlanStatus::Path) << method << (aggressive ? "" : " no-AGC");
      EXPECT_GE(plan.path.size(), 2u);
      if (method == "nbv") {
        EXPECT_EQ(plan.order.size(), 1u);  // no tour: one best view
      }
      if (!aggressive) {
        // Without AGC every path runs through known free space only.
        EXPECT_EQ(plan.unknown_length_m, 0.0) << method;
      }
    }
  }
}

TEST_F(PlannerTest, ExplorationIsCompleteInAClosedKnownRoom) {
  openRoom();
  closeRoom();
  Plan p;
  for (int i = 0; i < 3; ++i) p = cycle(Pose2{-3, 0, 0}, i * 100 * kNsPerMs);
  EXPECT_EQ(p.status, PlanStatus::Complete);
  EXPECT_TRUE(p.exploration_complete);
}

TEST_F(PlannerTest, SemanticViewpointsAreRemovedOnceTheirSectorIsObservedAboveTObs) {
  openRoom();
  closeRoom();
  std::vector<mapping::ObjectSummary> objs = {object(4)};
  planner_.applyChanges(box(Vec3(1.0, -0.4, 0.1), Vec3(1.8, 0.4, 0.8), Occupancy::Occupied));
  Plan p = cycle(Pose2{-3, 0, 0}, 0, objs);
  ASSERT_EQ(p.status, PlanStatus::Path);
  int semantic = 0;
  for (const auto& vp : p.viewpoints) semantic += vp.kind == ViewpointKind::Semantic;
  EXPECT_EQ(semantic, 8);  // one per sector, in a closed room with no frontier left
  for (auto& s : objs[0].sectors) {
    s.observed = true;
    s.best_score = 5000;
  }
  p = cycle(Pose2{-3, 0, 0}, 100 * kNsPerMs, objs);
  EXPECT_EQ(p.status, PlanStatus::Complete);
  int removed = 0;
  for (const auto& e : p.events) removed += e.what == "semantic_removed";
  EXPECT_EQ(removed, 8);
}

// A closed 10 × 6 m room with a crate off the 0.5 m registration grid, so that cell centres
// fall near its sectors' edges.
class SectorTargetTest : public PlannerTest {
 protected:
  static PlannerConfig strict(bool on) {
    PlannerConfig c = config();
    c.semantic.centre_in_sector = on;
    c.semantic.goal_tolerance_m = on ? 0.15 : 0.0;
    return c;
  }
  explicit SectorTargetTest(bool on = true) : SectorTargetTest(strict(on)) {}
  explicit SectorTargetTest(const PlannerConfig& c, const RobotProfile& r = husky())
      : PlannerTest(c, r) {
    openRoom();
    closeRoom();
    objs_ = {object(4)};
    objs_[0].W_box = Aabb3::fromMinMax(Vec3(1.3, -0.2, 0.0), Vec3(2.1, 0.6, 0.8));
    for (auto& v : objs_[0].W_voxels) v += Vec3f(0.3f, 0.2f, 0.0f);
    planner_.applyChanges(box(Vec3(1.3, -0.2, 0.1), Vec3(2.1, 0.6, 0.8), Occupancy::Occupied));
  }
  // Every sector of the crate observed but sector 0 (towards +x).
  void onlySectorZeroLeft() {
    for (std::size_t m = 1; m < 8; ++m) {
      objs_[0].sectors[m].observed = true;
      objs_[0].sectors[m].best_score = 5000;
    }
  }
  // Semantic viewpoints of the plan whose target stands outside a sector it is for.
  int outsideTheirSectors(const Plan& p) const {
    const SectorConfig inner = innerSectors(planner_.config().semantic.sectors, kRes);
    int outside = 0;
    for (const auto& vp : p.viewpoints) {
      if (vp.kind != ViewpointKind::Semantic) continue;
      for (const int m : vp.sectors) outside += observationSector(objs_[0].W_box, vp.p, inner) != m;
    }
    return outside;
  }
  std::vector<mapping::ObjectSummary> objs_;
};

class SectorTargetLooseTest : public SectorTargetTest {
 protected:
  SectorTargetLooseTest() : SectorTargetTest(false) {}
};

// By default a registration cell's centre stands in for its viewpoints wherever it is usable;
// with semantic.centre_in_sector only inside each one's observation space (the space the model
// counts a view in).
TEST_F(SectorTargetLooseTest, ACellCentreMayStandOverItsSectorsEdge) {
  const Plan p = cycle(Pose2{-3, 0, 0}, 0, objs_);
  ASSERT_EQ(p.status, PlanStatus::Path);
  EXPECT_EQ(outsideTheirSectors(p), 4);  // what the option is for: half of the eight
}

TEST_F(SectorTargetTest, ACellCentreStandsInOnlyInsideItsViewpointsSectors) {
  const Plan p = cycle(Pose2{-3, 0, 0}, 0, objs_);
  ASSERT_EQ(p.status, PlanStatus::Path);
  int semantic = 0;
  for (const auto& vp : p.viewpoints) semantic += vp.kind == ViewpointKind::Semantic;
  EXPECT_EQ(semantic, 8);
  EXPECT_EQ(outsideTheirSectors(p), 0);
}

// A robot that stopped the SAESM's goal tolerance short of a sector viewpoint, outside the
// sector's observation space, is sent on to within semantic.goal_tolerance_m of it; anywhere
// else a path ends at the SAESM's tolerance (Plan::goal_tolerance_m 0).
TEST_F(SectorTargetTest, ARobotNearASectorViewpointButOutsideItsSectorIsSentCloser) {
  // Only sector 0 (towards +x) is left to observe.
  onlySectorZeroLeft();
  Plan p = cycle(Pose2{-3, 0, 0}, 0, objs_);
  ASSERT_EQ(p.status, PlanStatus::Path);
  EXPECT_EQ(p.goal_tolerance_m, 0.0);  // far from it
  const Vec2 vp = p.path.back().p;
  const SectorConfig inner = innerSectors(planner_.config().semantic.sectors, kRes);
  ASSERT_EQ(observationSector(objs_[0].W_box, vp, inner), 0);
  // 0.25 m short of it towards the crate: too close to count a view in sector 0.
  const Vec2 near = vp - Vec2(0.25, 0.0);
  ASSERT_EQ(observationSector(objs_[0].W_box, near, inner), -1);
  p = cycle(Pose2{near.x(), near.y(), 0}, 100 * kNsPerMs, objs_);
  ASSERT_EQ(p.status, PlanStatus::Path);
  EXPECT_LT((p.path.back().p - vp).norm(), 1e-9);
  EXPECT_DOUBLE_EQ(p.goal_tolerance_m, 0.15);
}

// Two visits near a sector viewpoint, both outside the sector's observation space (0.25 m
// short of it towards the crate), then two inside it. By default the first two give the sector
// up; with semantic.visit_in_space only the last two count.
class SectorVisitTest : public SectorTargetTest {
 protected:
  static PlannerConfig visits(bool on) {
    PlannerConfig c = strict(true);
    c.semantic.visit_in_space = on;
    return c;
  }
  explicit SectorVisitTest(bool on = true) : SectorTargetTest(visits(on)) {}
  // The reasons of the sector's give-ups after each pair of visits (outside, then inside).
  std::vector<std::string> visitTwiceOutsideThenTwiceInside() {
    onlySectorZeroLeft();
    TimeNs t = 0;
    std::vector<std::string> given_up;
    Plan p;
    const auto at = [&](const Vec2& q) {
      p = cycle(Pose2{q.x(), q.y(), 0}, t, objs_);
      t += 500 * kNsPerMs;
      for (const auto& e : p.events) {
        if (e.what == "semantic_given_up") given_up.push_back(e.reason);
      }
    };
    at(Vec2(-3, 0));
    EXPECT_EQ(p.status, PlanStatus::Path);
    const Vec2 vp = p.path.back().p;
    const SectorConfig inner = innerSectors(planner_.config().semantic.sectors, kRes);
    EXPECT_EQ(observationSector(objs_[0].W_box, vp, inner), 0);
    const Vec2 near = vp - Vec2(0.25, 0.0);
    EXPECT_EQ(observationSector(objs_[0].W_box, near, inner), -1);
    std::vector<std::string> out;
    for (const Vec2& q : {near, vp}) {
      for (int visit = 0; visit < 2; ++visit) {
        at(q);
        at(q);
        at(Vec2(-3, 0));
      }
      out.push_back(given_up.empty() ? "" : given_up.back());
      given_up.clear();
    }
    return out;
  }
};

class SectorVisitDefaultTest : public SectorVisitTest {
 protected:
  SectorVisitDefaultTest() : SectorVisitTest(false) {}
};

TEST_F(SectorVisitDefaultTest, EveryVisitWithinReachCounts) {
  const auto why = visitTwiceOutsideThenTwiceInside();
  EXPECT_NE(why[0].find("not observed after 2 visits (0 of them inside its observation space)"),
            std::string::npos)
      << why[0];
  EXPECT_EQ(why[1], "");  // given up already
}

// The last sweep: a sector given up (two visits outside its observation space) is tried once
// more on the lattice when nothing else is left, along a path of held headings into the space;
// without the sweep the plan says exploration is complete.
class SweepTest : public SectorTargetTest {
 protected:
  static PlannerConfig swept(bool on) {
    PlannerConfig c = strict(false);
    c.sweep.enabled = on;
    return c;
  }
  // The sweep on, with one of its settings changed.
  template <class T>
  static PlannerConfig sweptWith(T SweepConfig::*field, T value) {
    PlannerConfig c = swept(true);
    c.sweep.*field = value;
    return c;
  }
  explicit SweepTest(bool on = true) : SectorTargetTest(swept(on)) {}
  explicit SweepTest(const PlannerConfig& c, const RobotProfile& r = husky())
      : SectorTargetTest(c, r) {}
  // Sector 0 (towards +x) left, given up after two visits 0.25 m short of its viewpoint.
  Plan giveUpSectorZero() {
    onlySectorZeroLeft();
    Plan p = at(Vec2(-3, 0));
    const Vec2 near = p.path.back().p - Vec2(0.25, 0.0);
    for (int visit = 0; visit < 2; ++visit) {
      at(near);
      at(near);
      at(Vec2(-3, 0));
    }
    return p;
  }
  // Sector 0 given up and its sweep started by the roadmap; then something turns up where the
  // lattice starts (so the roadmap no longer reaches it), and the robot, 1.5 m on its way, stops
  // there: the plans of the cycle it drives and of the one it stands.
  struct WayThere {
    Vec2 way;
    Plan moving, standing;
  };
  WayThere blockTheLatticesStartOnTheWay() {
    giveUpSectorZero();
    if (count("sweep_started") == 0) at(Vec2(-3, 0));
    EXPECT_EQ(count("sweep_started"), 1);
    EXPECT_FALSE(started_.lattice);  // by the roadmap (the fixture's room)
    const Vec2 entry = started_.path.back().p;
    planner_.applyChanges(box(Vec3(entry.x() - 0.15, entry.y() - 0.15, 0.1),
                              Vec3(entry.x() + 0.15, entry.y() + 0.15, 1.0), Occupancy::Occupied));
    WayThere w;
    w.way = Vec2(-1.5, 0.0);
    w.moving = at(w.way);
    w.standing = at(w.way);
    return w;
  }
  // A cycle with the robot at q (facing yaw), half a second after the one before; the safety
  // task refused the plans up to `refused` (0: none).
  Plan at(const Vec2& q, std::uint64_t refused = 0, double yaw = 0.0) {
    PlanInput in;
    in.robot = Pose2{q.x(), q.y(), yaw};
    in.stamp = t_;
    in.objects = objs_;
    in.refused_plan = refused;
    const Plan p = planner_.plan(in);
    t_ += 500 * kNsPerMs;
    for (const auto& e : p.events) {
      events_.push_back(e.what + ": " + e.reason);
      if (e.what == "sweep_started") started_ = p;
    }
    return p;
  }
  std::string last(const std::string& what) const {
    for (auto it = events_.rbegin(); it != events_.rend(); ++it) {
      if (it->rfind(what + ":", 0) == 0) return *it;
    }
    return "";
  }
  // From the plan the attempt started with: where its lattice path ends, the robot standing
  // where the lattice starts (by the roadmap) for the path, or there when that is a goal already.
  Vec2 whereTheLatticePathEnds() {
    Plan p = started_;
    Vec2 end = p.path.back().p;
    if (!p.lattice) {
      at(end);
      p = at(end);
      if (p.status == PlanStatus::Path) end = p.path.back().p;
    }
    return end;
  }
  Plan started_;  // the plan of the cycle the sweep's attempt started in
  int count(const std::string& what) const {
    return static_cast<int>(std::count_if(events_.begin(), events_.end(), [&](const auto& e) {
      return e.rfind(what + ":", 0) == 0;
    }));
  }
  TimeNs t_ = 0;
  std::vector<std::string> events_;
};

// Each segment of a lattice plan moves the body along its held heading or across it, from where
// the robot stands: a piece at a slant is one the lattice never checked.
void expectHeldSteps(const Plan& p) {
  for (std::size_t i = 1; i < p.path.size(); ++i) {
    const Vec2 d = p.path[i].p - p.path[i - 1].p;
    if (!p.path[i].sideways || d.norm() < 1e-6) continue;
    const Vec2 h(std::cos(p.path[i].yaw), std::sin(p.path[i].yaw));
    const double c = std::abs(d.normalized().dot(h));
    EXPECT_TRUE(c > 1.0 - 1e-6 || c < 1e-6)
        << "segment " << i << " at " << std::acos(std::min(1.0, c)) * 180.0 / kPi
        << "° to its heading, from " << p.path[i - 1].p.transpose();
  }
}

class NoSweepTest : public SweepTest {
 protected:
  NoSweepTest() : SweepTest(false) {}
};

TEST_F(NoSweepTest, AGivenUpSectorLeavesExplorationComplete) {
  giveUpSectorZero();
  EXPECT_EQ(count("semantic_given_up"), 1);
  EXPECT_EQ(at(Vec2(-3, 0)).status, PlanStatus::Complete);
  EXPECT_EQ(count("sweep_started"), 0);
}

TEST_F(SweepTest, AGivenUpSectorIsTriedOnceMoreOnTheLatticeBeforeExplorationEnds) {
  giveUpSectorZero();
  ASSERT_EQ(count("semantic_given_up"), 1);
  if (count("sweep_started") == 0) at(Vec2(-3, 0));
  EXPECT_EQ(count("sweep_started"), 1);
  Plan p = started_;
  ASSERT_EQ(p.status, PlanStatus::Path);
  EXPECT_FALSE(p.exploration_complete);
  Vec2 stand = p.path.front().p;
  if (!p.lattice) {
    // By the roadmap to where the lattice starts; the lattice path once the robot stands there
    // (a path planned while it drives would start where it no longer is).
    stand = p.path.back().p;
    EXPECT_FALSE(at(stand).lattice);
    p = at(stand);
  }
  const SectorConfig inner = innerSectors(planner_.config().semantic.sectors, kRes);
  Vec2 end = stand;
  if (p.status == PlanStatus::Path) {
    EXPECT_TRUE(p.lattice);
    EXPECT_FALSE(p.keep);
    // Every segment holds a heading.
    ASSERT_GE(p.path.size(), 2u);
    for (std::size_t i = 1; i < p.path.size(); ++i) EXPECT_TRUE(p.path[i].sideways);
    end = p.path.back().p;
    EXPECT_DOUBLE_EQ(p.goal_tolerance_m, planner_.config().sweep.tolerance_m);
    expectHeldSteps(p);
    // The same path again while the robot drives it: the SAESM keeps its own.
    const Plan again = at(stand);
    EXPECT_TRUE(again.keep);
    EXPECT_LT((again.path.back().p - end).norm(), 1e-9);
  } else {
    // Where the lattice starts is one of its goals already: the robot stands there.
    EXPECT_EQ(p.status, PlanStatus::Wait);
  }
  // The path ends (or the robot stands) inside sector 0's observation space (the model's,
  // narrowed by a voxel) by the sweep's margin.
  EXPECT_GE(sectorMargin(objs_[0].W_box, end, 0, inner), planner_.config().sweep.margin_m - 1e-9);
  // At its end the robot stands for the view (dwell_s); unobserved, it goes deeper in, sweep.deeper
  // times by deeper_m each (where the space has room), then the attempt ends and, with nothing
  // left to try, exploration is complete.
  EXPECT_EQ(at(end).status, PlanStatus::Wait);
  const SweepConfig& cfg = planner_.config().sweep;
  Vec2 here = end;
  for (int k = 0; k < 40 && count("sweep_ended") == 0; ++k) {
    const int deeper = count("sweep_deeper");
    const Plan q = at(here);
    if (count("sweep_deeper") == deeper) continue;
    ASSERT_EQ(q.status, PlanStatus::Path);
    EXPECT_TRUE(q.lattice);
    EXPECT_LT((q.path.front().p - here).norm(), 1e-9);  // on from where it stood
    here = q.path.back().p;
    EXPECT_GE(sectorMargin(objs_[0].W_box, here, 0, inner),
              cfg.margin_m + count("sweep_deeper") * cfg.deeper_m - 1e-9);
  }
  EXPECT_EQ(count("sweep_deeper"), cfg.deeper);
  EXPECT_EQ(count("sweep_ended"), 1);
  EXPECT_NE(last("sweep_ended").find("not observed after"), std::string::npos)
      << last("sweep_ended");
  Plan final;
  for (int k = 0; k < 3; ++k) final = at(here);
  EXPECT_EQ(final.status, PlanStatus::Complete);
}

// sweep.keep_flickers: columns that turn occupied after the sweep began block its lattice even
// when the map shows them free again by the next solve. Here all about the robot, where it stands
// in vain at the lattice path's end, flicker occupied and free: with the option the lattice has
// no way deeper in from there, without it the tries deeper in go on. (Reading the map only when
// it solves, a cell that flickered in between had the safety task refuse chair 12's sector 0 in
// the office, seed 1, three times over.)
class SweepFlickerTest : public SweepTest {
 protected:
  explicit SweepFlickerTest(bool keep = true)
      : SweepTest(sweptWith(&SweepConfig::keep_flickers, keep)) {}
  // The robot at the end of the attempt's lattice path, where all about it flickers occupied and
  // free; then it stands there till the attempt ends or goes deeper in.
  void flickerAboutTheLatticePathsEnd() {
    giveUpSectorZero();
    if (count("sweep_started") == 0) at(Vec2(-3, 0));
    ASSERT_EQ(count("sweep_started"), 1);
    const Vec2 end = whereTheLatticePathEnds();
    at(end);
    const Vec3 lo(end.x() - 2.0, end.y() - 2.0, 0.1), hi(end.x() + 2.0, end.y() + 2.0, 0.5);
    planner_.applyChanges(box(lo, hi, Occupancy::Occupied));
    planner_.applyChanges(box(lo, hi, Occupancy::Free));
    for (int k = 0; k < 40 && count("sweep_ended") == 0 && count("sweep_deeper") == 0; ++k) at(end);
  }
};

class SweepNoFlickerTest : public SweepFlickerTest {
 protected:
  SweepNoFlickerTest() : SweepFlickerTest(false) {}
};

TEST_F(SweepNoFlickerTest, ByDefaultOnlyColumnsOccupiedWhenItSolvesBlockTheLattice) {
  flickerAboutTheLatticePathsEnd();
  EXPECT_EQ(count("sweep_deeper"), 1);
  EXPECT_EQ(count("sweep_ended"), 0) << last("sweep_ended");
}

TEST_F(SweepFlickerTest, ColumnsSeenOccupiedBetweenTwoSolvesBlockTheNext) {
  flickerAboutTheLatticePathsEnd();
  EXPECT_EQ(count("sweep_deeper"), 0) << last("sweep_deeper");
  EXPECT_NE(last("sweep_ended").find("not observed after"), std::string::npos)
      << last("sweep_ended");
}

TEST_F(SweepTest, ASectorObservedOnTheWayEndsItsAttempt) {
  giveUpSectorZero();
  ASSERT_EQ(at(Vec2(-3, 0)).status, PlanStatus::Path);
  ASSERT_EQ(count("sweep_started"), 1);
  objs_[0].sectors[0].observed = true;
  objs_[0].sectors[0].best_score = 5000;
  EXPECT_EQ(at(Vec2(-2, 0)).status, PlanStatus::Complete);
  ASSERT_EQ(count("sweep_ended"), 1);
  EXPECT_NE(last("sweep_ended").find(": observed"), std::string::npos) << last("sweep_ended");
}

// On the way by the roadmap to where the lattice starts, something turns up there: the roadmap
// no longer reaches it. The robot stops (the first builds ended the attempt there), and standing,
// it gets the lattice path from where it is.
TEST_F(SweepTest, WhereTheRoadmapNoLongerReachesTheLatticesStartTheRobotStopsAndGoesOn) {
  const auto [way, moving, standing] = blockTheLatticesStartOnTheWay();
  EXPECT_EQ(moving.status, PlanStatus::Wait);  // driving: 1.5 m on since the cycle before
  EXPECT_EQ(count("sweep_ended"), 0) << last("sweep_ended");
  ASSERT_EQ(count("sweep_lattice"), 1);
  ASSERT_EQ(standing.status, PlanStatus::Path);
  EXPECT_TRUE(standing.lattice);
  EXPECT_LT((standing.path.front().p - way).norm(), 1e-9);
  expectHeldSteps(standing);
}

// The safety task refusing the way there by the roadmap (the map changed ahead) three times does
// not end the attempt: that way is planned again each cycle. (In the office, seed 1, chair 12's
// sector 0 was given up so, without a lattice path ever planned.)
TEST_F(SweepTest, RefusalsOfTheWayThereByTheRoadmapDoNotEndTheAttempt) {
  giveUpSectorZero();
  if (count("sweep_started") == 0) at(Vec2(-3, 0));
  ASSERT_EQ(count("sweep_started"), 1);
  ASSERT_FALSE(started_.lattice);  // by the roadmap (the fixture's room)
  const Vec2 entry = started_.path.back().p;
  Plan p = started_;
  Vec2 q = Vec2(-3, 0);
  for (int k = 0; k < 4; ++k) {
    q = q + 0.3 * (entry - q).normalized();  // on its way, the plan before refused
    p = at(q, p.sequence);
    ASSERT_EQ(count("sweep_ended"), 0) << last("sweep_ended");
    ASSERT_EQ(count("sweep_replanned"), k + 1);
    ASSERT_EQ(p.status, PlanStatus::Path);
    EXPECT_FALSE(p.lattice);
  }
  // Where the lattice starts, the lattice path (or the stand there) goes on with the attempt.
  at(entry);
  at(entry);
  EXPECT_EQ(count("sweep_ended"), 0) << last("sweep_ended");
  EXPECT_EQ(count("sweep_lattice"), 1);
}

// sweep.budget_s counts the time the sweep holds the plan: while exploration takes over (something
// new to see turned up) its clock stands still. (The first builds counted from the sweep's start:
// in the warehouse, seed 1, exploration took 545 of its 800 s, and forklift 2's sectors 3 and 4
// were never tried.)
class SweepBudgetTest : public SweepTest {
 protected:
  SweepBudgetTest() : SweepTest(sweptWith(&SweepConfig::budget_s, 5.0)) {}
};

TEST_F(SweepBudgetTest, TheSweepsBudgetCountsOnlyTheTimeItHoldsThePlan) {
  giveUpSectorZero();
  if (count("sweep_started") == 0) at(Vec2(-3, 0));
  ASSERT_EQ(count("sweep_started"), 1);
  const TimeNs began = t_ - 500 * kNsPerMs;
  // A minute of exploration's cycles (the planner does not ask the sweep then).
  t_ += 60 * kNsPerSec;
  const Plan p = at(Vec2(-3, 0));
  EXPECT_EQ(count("sweep_ended"), 0) << last("sweep_ended");
  EXPECT_NE(p.status, PlanStatus::Complete);
  // Its own cycles use the budget up: the attempt ends with the sweep's time, 5 s of them on.
  for (int k = 0; k < 40 && count("sweep_ended") == 0; ++k) at(Vec2(-3, 0));
  ASSERT_EQ(count("sweep_ended"), 1);
  EXPECT_NE(last("sweep_ended").find("the sweep's time is over"), std::string::npos)
      << last("sweep_ended");
  const double held = toSec(t_ - began) - 60.0 - 0.5;
  EXPECT_GE(held, planner_.config().sweep.budget_s);
  EXPECT_LE(held, planner_.config().sweep.budget_s + 1.0);
}

// A low wall before the crate's sector 0 hides the crate's lower part from every place in the
// space, more than semantic.max_occluded_fraction of it, so that exploration has no viewpoint
// for the sector and leaves it to the sweep; the sweep skips it too, unless
// sweep.fallback_occluded_fraction lets goals hide that much (in the office, seed 1, chair 3's
// sector 0 was seen only between a desk's panels, and never tried).
class SweepFallbackTest : public SweepTest {
 protected:
  explicit SweepFallbackTest(double f = 0.8)
      : SweepTest(sweptWith(&SweepConfig::fallback_occluded_fraction, f)) {}
  void wallBeforeSectorZero() {
    planner_.applyChanges(box(Vec3(2.25, -0.5, 0.1), Vec3(2.35, 0.9, 0.55), Occupancy::Occupied));
  }
};

class SweepNoFallbackTest : public SweepFallbackTest {
 protected:
  SweepNoFallbackTest() : SweepFallbackTest(0.0) {}
};

TEST_F(SweepNoFallbackTest, ASectorSeenOnlyPartlyHiddenIsSkipped) {
  onlySectorZeroLeft();
  wallBeforeSectorZero();
  for (int k = 0; k < 3 && count("sweep_skipped") == 0; ++k) at(Vec2(-3, 0));
  EXPECT_EQ(count("sweep_started"), 0) << last("sweep_started");
  EXPECT_NE(last("sweep_skipped")
                .find("object 4 sector 0: no place in its observation space "
                      "sees the model"),
            std::string::npos)
      << last("sweep_skipped");
}

TEST_F(SweepFallbackTest, ASectorSeenOnlyPartlyHiddenIsTriedWithTheFallbacksGoals) {
  onlySectorZeroLeft();
  wallBeforeSectorZero();
  for (int k = 0; k < 3 && count("sweep_started") == 0; ++k) at(Vec2(-3, 0));
  ASSERT_EQ(count("sweep_started"), 1) << last("sweep_skipped");
  EXPECT_NE(last("sweep_started").find("its goals hide up to 80 % of it"), std::string::npos)
      << last("sweep_started");
  // Its goal stands in sector 0's space, where the wall hides more of the crate than the
  // semantic limit and no more than the fallback's.
  const Vec2 end = whereTheLatticePathEnds();
  const SectorConfig inner = innerSectors(planner_.config().semantic.sectors, kRes);
  EXPECT_GE(sectorMargin(objs_[0].W_box, end, 0, inner), planner_.config().sweep.margin_m - 1e-9);
}

// The map changes under an attempt begun with the model in clear view: as the robot comes to
// where the lattice starts, the low wall turns up, and no place of the sector keeps the model
// in clear view now. The attempt goes on to the fallback's goals, as one does that starts so;
// without the fallback it ends, saying why. (In the office, seed 1, chair 8's sector 1 ended
// so, "fits there; no way leads on to a goal", when the meeting table's edge turned up at the
// LiDAR's height.)
class SweepFallbackUnderWayTest : public SweepFallbackTest {
 protected:
  explicit SweepFallbackUnderWayTest(double f = 0.8) : SweepFallbackTest(f) {}
  // The attempt by the roadmap to where the lattice starts; the robot comes there, the wall
  // turns up, and the robot stands: the plan of that cycle.
  Plan wallOnArriving() {
    giveUpSectorZero();
    if (count("sweep_started") == 0) at(Vec2(-3, 0));
    EXPECT_EQ(count("sweep_started"), 1);
    EXPECT_EQ(last("sweep_started").find("hide up to"), std::string::npos) << last("sweep_started");
    EXPECT_FALSE(started_.lattice);  // by the roadmap (the fixture's room)
    const Vec2 entry = started_.path.back().p;
    at(entry);
    wallBeforeSectorZero();
    Plan p = at(entry);
    for (int k = 0; k < 20 && count("sweep_fallback") + count("sweep_ended") == 0; ++k)
      p = at(entry);
    return p;
  }
};

class SweepNoFallbackUnderWayTest : public SweepFallbackUnderWayTest {
 protected:
  SweepNoFallbackUnderWayTest() : SweepFallbackUnderWayTest(0.0) {}
};

TEST_F(SweepFallbackUnderWayTest, AnAttemptWhoseClearViewsAreGoneGoesOnWithTheFallbacksGoals) {
  const Plan p = wallOnArriving();
  EXPECT_EQ(count("sweep_ended"), 0) << last("sweep_ended");
  ASSERT_EQ(count("sweep_fallback"), 1);
  EXPECT_NE(last("sweep_fallback").find("to a place hiding up to 80 % of it"), std::string::npos)
      << last("sweep_fallback");
  // Its lattice path ends in sector 0's space (or the robot stands at its end already, for the
  // view).
  const SectorConfig inner = innerSectors(planner_.config().semantic.sectors, kRes);
  Vec2 end = started_.path.back().p;
  if (p.status == PlanStatus::Path) {
    EXPECT_TRUE(p.lattice);
    end = p.path.back().p;
  } else {
    EXPECT_EQ(p.status, PlanStatus::Wait);
  }
  EXPECT_GE(sectorMargin(objs_[0].W_box, end, 0, inner), planner_.config().sweep.margin_m - 1e-9);
}

TEST_F(SweepNoFallbackUnderWayTest, WithoutTheFallbackItEndsSayingNoPlaceSeesTheModel) {
  wallOnArriving();
  EXPECT_EQ(count("sweep_fallback"), 0) << last("sweep_fallback");
  ASSERT_EQ(count("sweep_ended"), 1);
  EXPECT_NE(last("sweep_ended")
                .find("fits there; no place in its observation space sees the "
                      "model on the map as it is now"),
            std::string::npos)
      << last("sweep_ended");
}

// The lattice's points lie at multiples of its resolution from where the robot stands: where the
// body fits into the observation space only along a strip narrower than that, they may all miss
// it. Here the robot is the Husky's 0.67 m across (0.77 m with the margin), and sector 0's space
// walled off (low, so that the view stays clear) but for a corridor along x, 0.8 m wide, where
// the box fits only with its centre within 1.5 cm of the corridor's middle (y = 1.3). Facing +y
// at y = 1.25, the robot had a lattice path into the space, and the walls turn up: the safety
// task refuses it, and no point of the robot's lattice lies in the strip; from 5 cm along its
// heading, one does. (In the office, seed 1, chair 5's sector 3 ended so: "fits there; no way
// leads on to any of its 123 goal places", between a desk's edge and the space's bound.)
class SweepWideTest : public SweepTest {
 protected:
  static RobotProfile wide() {
    RobotProfile r = husky();
    r.width_m = 0.67;
    return r;
  }
  explicit SweepWideTest(const PlannerConfig& c = swept(true)) : SweepTest(c, wide()) {}
  // Sector 0's space walled off (0.1-0.3 m high) but for a corridor along x, y 0.9-1.7.
  void corridor() {
    planner_.applyChanges(box(Vec3(2.6, 0.2, 0.1), Vec3(4.6, 0.9, 0.3), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(2.6, 1.7, 0.1), Vec3(4.6, 2.9, 0.3), Occupancy::Occupied));
  }
};

TEST_F(SweepWideTest, WhereTheLatticeFromTheRobotMissesANarrowStripAShiftedOneIsTried) {
  giveUpSectorZero();
  if (count("sweep_started") == 0) at(Vec2(-3, 0));
  ASSERT_EQ(count("sweep_started"), 1);
  const Vec2 stand(1.0, 1.25);
  const double up = 0.5 * kPi;
  at(stand, 0, up);
  const Plan before = at(stand, 0, up);
  ASSERT_EQ(count("sweep_lattice"), 1) << last("sweep_ended");
  ASSERT_TRUE(before.lattice);
  corridor();
  Plan p = at(stand, before.sequence, up);
  ASSERT_EQ(count("sweep_replanned"), 1);
  for (int k = 0; k < 20 && count("sweep_shifted") + count("sweep_ended") == 0; ++k)
    p = at(stand, 0, up);
  EXPECT_EQ(count("sweep_ended"), 0) << last("sweep_ended");
  ASSERT_EQ(count("sweep_shifted"), 1);
  EXPECT_NE(last("sweep_shifted").find("from 5.0 cm along its heading"), std::string::npos)
      << last("sweep_shifted");
  // Straight along its heading to the shifted lattice's origin, then on that lattice into the
  // corridor, held headings all the way, to a goal in sector 0's space.
  ASSERT_EQ(p.status, PlanStatus::Path);
  ASSERT_TRUE(p.lattice);
  ASSERT_GE(p.path.size(), 3u);
  EXPECT_LT((p.path[0].p - stand).norm(), 1e-9);
  EXPECT_LT((p.path[1].p - Vec2(1.0, 1.3)).norm(), 1e-9);
  expectHeldSteps(p);
  const Vec2 end = p.path.back().p;
  EXPECT_NEAR(end.y(), 1.3, 1e-9);
  const SectorConfig inner = innerSectors(planner_.config().semantic.sectors, kRes);
  EXPECT_GE(sectorMargin(objs_[0].W_box, end, 0, inner), planner_.config().sweep.margin_m - 1e-9);
}

// sweep.entry_shift: the same corridor, there before the sweep begins, and the robot at
// y = 0.05 when it does: the lattice from it has no point in the corridor's strip, and so reaches
// none of the sector's goal places; the one half a cell over does, from where the roadmap goes.
// (In the office, seed 1, chair 13's sector 2 was skipped so: "the nearest fit … meets 0
// occupied columns, 1 free on the map but seen occupied since the sweep began".)
class SweepWideShiftTest : public SweepWideTest {
 protected:
  explicit SweepWideShiftTest(bool on = true)
      : SweepWideTest(sweptWith(&SweepConfig::entry_shift, on)) {}
  void corridorAtTheSweepsStart() {
    onlySectorZeroLeft();
    corridor();
    const Vec2 from(-3, 0.05);
    for (int k = 0; k < 40 && count("sweep_started") + count("sweep_skipped") == 0; ++k) at(from);
  }
};

class SweepWideNoShiftTest : public SweepWideShiftTest {
 protected:
  SweepWideNoShiftTest() : SweepWideShiftTest(false) {}
};

TEST_F(SweepWideNoShiftTest, ByDefaultTheSectorIsSkipped) {
  corridorAtTheSweepsStart();
  EXPECT_EQ(count("sweep_started"), 0) << last("sweep_started");
  EXPECT_NE(last("sweep_skipped").find("object 4 sector 0: the lattice reaches none of its"),
            std::string::npos)
      << last("sweep_skipped");
}

TEST_F(SweepWideShiftTest, TheLatticeHalfACellOverStartsIt) {
  corridorAtTheSweepsStart();
  ASSERT_EQ(count("sweep_started"), 1) << last("sweep_skipped");
  EXPECT_NE(last("sweep_started").find("(on a lattice half a cell over from the robot's)"),
            std::string::npos)
      << last("sweep_started");
  // By the roadmap to where the lattice starts; standing there, the lattice path into the
  // corridor's strip.
  ASSERT_FALSE(started_.lattice);
  const Vec2 entry = started_.path.back().p;
  at(entry);
  const Plan p = at(entry);
  Vec2 end = entry;
  if (p.status == PlanStatus::Path) {
    EXPECT_TRUE(p.lattice);
    expectHeldSteps(p);
    end = p.path.back().p;
  } else {
    EXPECT_EQ(p.status, PlanStatus::Wait);
  }
  EXPECT_NEAR(end.y(), 1.3, 0.016);
  const SectorConfig inner = innerSectors(planner_.config().semantic.sectors, kRes);
  EXPECT_GE(sectorMargin(objs_[0].W_box, end, 0, inner), planner_.config().sweep.margin_m - 1e-9);
}

// A lattice path the safety task refuses is planned again from where the robot stands; a
// recovery may take it back some way first. That way back to where it stood has stall_s of its
// own. (The first builds kept the clock of the way to where the lattice started: in the office,
// seed 1, chair 5's sector 3 and chair 8's sector 1 ended so, "got no shorter in 15 s", the moment
// the robot moved.)
TEST_F(SweepTest, AfterARefusedLatticePathTheWayBackHasItsOwnStallTime) {
  giveUpSectorZero();
  if (count("sweep_started") == 0) at(Vec2(-3, 0));
  ASSERT_EQ(count("sweep_started"), 1);
  ASSERT_FALSE(started_.lattice);  // by the roadmap (the fixture's room)
  const Vec2 entry = started_.path.back().p;
  // Along the roadmap's way to where the lattice starts (one of its goals, in the fixture's
  // room), 0.23 m a cycle: its way there got shorter last on arriving.
  const Vec2 from(-3, 0);
  for (int k = 1; k <= 30; ++k) at(from + (entry - from) * (k / 30.0));
  const TimeNs arrived = t_;
  // Standing there in vain, a lattice path deeper in, which it does not take (a stand-in for one
  // it takes slowly), till stall_s after it arrived.
  const SweepConfig& cfg = planner_.config().sweep;
  Plan p;
  while (toSec(t_ - arrived) < cfg.stall_s + 1.0) {
    p = at(entry);
    ASSERT_EQ(count("sweep_ended"), 0) << last("sweep_ended");
  }
  ASSERT_GE(count("sweep_deeper"), 1);
  ASSERT_TRUE(p.lattice);
  // A recovery takes the robot back, driving, and the safety task refuses the path meanwhile.
  const Vec2 away = (from - entry).normalized();
  at(entry + 0.15 * away, p.sequence);
  ASSERT_EQ(count("sweep_replanned"), 1);
  for (double d : {0.3, 0.45, 0.6}) {
    at(entry + d * away);
    ASSERT_EQ(count("sweep_ended"), 0) << last("sweep_ended") << " " << d << " m back";
  }
  // Standing, the lattice path from there.
  at(entry + 0.6 * away);
  at(entry + 0.6 * away);
  EXPECT_EQ(count("sweep_ended"), 0) << last("sweep_ended");
  EXPECT_EQ(count("sweep_lattice"), 2);
}

// sweep.timeout_s bounds an attempt's way to where the lattice starts; a lattice path has the
// lattice's time for it, half as long again, and the dwell at its end. (The first builds counted
// timeout_s from the attempt's start only: in the factory a 9.2 m lattice path backing out at the
// Husky's slow speed ran out of its 60 s with the robot still on it.)
class SweepTimeoutTest : public SweepTest {
 protected:
  SweepTimeoutTest() : SweepTest(sweptWith(&SweepConfig::timeout_s, 2.0)) {}
};

TEST_F(SweepTimeoutTest, ALatticePathHasTheLatticesTimeForIt) {
  // Where the lattice starts is a goal already; blocked, the robot stopping on its way gets a
  // lattice path from where it stands, 4 m or so.
  const auto [stand, moving, p] = blockTheLatticesStartOnTheWay();
  ASSERT_EQ(p.status, PlanStatus::Path);
  ASSERT_TRUE(p.lattice);
  ASSERT_EQ(count("sweep_lattice"), 1);
  const TimeNs lattice_at = t_ - 500 * kNsPerMs;
  double length = 0.0;
  for (std::size_t i = 1; i < p.path.size(); ++i) length += (p.path[i].p - p.path[i - 1].p).norm();
  // The lattice's time for it is at least its length at the profile's slow speed.
  const double least =
      1.5 * length / husky().linear_speed_min_mps + planner_.config().semantic.dwell_s;
  ASSERT_GT(least, planner_.config().sweep.timeout_s + 1.0);
  // The robot stands where the path starts (a stand-in for one that drives it slowly): the attempt
  // goes on past timeout_s, and ends once the path's time is up.
  for (int k = 0; k < 400 && count("sweep_ended") == 0; ++k) at(stand);
  ASSERT_EQ(count("sweep_ended"), 1);
  EXPECT_NE(last("sweep_ended").find("not observed in"), std::string::npos) << last("sweep_ended");
  EXPECT_GE(toSec(t_ - lattice_at), least) << last("sweep_ended");
}

// Past that, the attempt goes on for as long as the robot keeps getting on along the path: the
// safety task holds a backing Husky to 0.15 m/s where the space behind it is not verified free
// (the factory's arm 2, sector 1: 9.2 m, ended at 70 s with the robot still backing along it).
TEST_F(SweepTimeoutTest, ARobotStillGettingOnAlongItsLatticePathIsNotTimedOut) {
  const Plan p = blockTheLatticesStartOnTheWay().standing;
  ASSERT_TRUE(p.lattice);
  const TimeNs lattice_at = t_ - 500 * kNsPerMs;
  // Along it at 5 cm a cycle (0.1 m/s), to its end.
  std::vector<Vec2> way;
  for (std::size_t i = 1; i < p.path.size(); ++i) {
    const Vec2 a = p.path[i - 1].p, b = p.path[i].p;
    const int n = static_cast<int>(std::ceil((b - a).norm() / 0.05));
    for (int k = 1; k <= n; ++k) way.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  for (const Vec2& q : way) {
    at(q);
    ASSERT_EQ(count("sweep_ended"), 0) << last("sweep_ended") << " at " << q.transpose();
  }
  // Slower than the lattice's time for it, and than timeout_s, by far.
  EXPECT_GT(toSec(t_ - lattice_at), 40.0);
  // At its end it stands for the view, in vain, and goes deeper in.
  for (int k = 0; k < 20 && count("sweep_deeper") == 0; ++k) at(way.back());
  EXPECT_EQ(count("sweep_ended"), 0) << last("sweep_ended");
  EXPECT_EQ(count("sweep_deeper"), 1);
}

// sweep.edge_m: a sector the model counts observed only from a place near its space's edge (a
// voxel more or less of the model's box decides) is tried too, for a goal that much deeper in; a
// view from there ends the attempt. Off, the same objects leave exploration complete.
class SweepEdgeTest : public SweepTest {
 protected:
  explicit SweepEdgeTest(double edge_m = 0.0)
      : SweepTest(sweptWith(&SweepConfig::edge_m, edge_m)) {}
  // Every sector observed, each from deep inside its space but sector 0, from 3 cm inside its
  // bounding ray along +x.
  void observeAllSectorZeroAtItsEdge() {
    onlySectorZeroLeft();
    objs_[0].sectors[0].observed = true;
    objs_[0].sectors[0].best_score = 5000;
    const Vec3 c = objs_[0].W_box.center();
    for (int m = 1; m < 8; ++m) {
      const Vec2 q = c.head<2>() + 2.0 * sectorDirection(m, 8);
      objs_[0].W_observed_from.push_back(Vec3(q.x(), q.y(), 0.6));
    }
    objs_[0].W_observed_from.push_back(Vec3(3.2, c.y() + 0.03, 0.6));
  }
  double edgeMargin(const Vec2& p) const {
    return sectorMargin(objs_[0].W_box, p, 0,
                        innerSectors(planner_.config().semantic.sectors, kRes));
  }
};

TEST_F(SweepEdgeTest, ASectorObservedOnlyAtItsSpacesEdgeCountsWithoutEdgeM) {
  observeAllSectorZeroAtItsEdge();
  ASSERT_NEAR(edgeMargin(Vec2(3.2, objs_[0].W_box.center().y() + 0.03)), 0.03, 1e-9);
  EXPECT_EQ(at(Vec2(-3, 0)).status, PlanStatus::Complete);  // edge_m 0: as observed
  EXPECT_EQ(count("sweep_started"), 0);
}

class SweepEdgeOnTest : public SweepEdgeTest {
 protected:
  SweepEdgeOnTest() : SweepEdgeTest(0.1) {}
};

TEST_F(SweepEdgeOnTest, ASectorObservedOnlyAtItsSpacesEdgeIsTriedDeeperIn) {
  observeAllSectorZeroAtItsEdge();
  Plan p = at(Vec2(-3, 0));
  ASSERT_EQ(count("sweep_started"), 1);
  EXPECT_NE(last("sweep_started").find("sector 0"), std::string::npos) << last("sweep_started");
  ASSERT_EQ(p.status, PlanStatus::Path);
  EXPECT_FALSE(p.exploration_complete);
  Vec2 stand = p.path.front().p;
  if (!p.lattice) {
    stand = p.path.back().p;
    at(stand);
    p = at(stand);
  }
  const Vec2 end = p.status == PlanStatus::Path ? p.path.back().p : stand;
  const SweepConfig& cfg = planner_.config().sweep;
  EXPECT_GE(edgeMargin(end), cfg.margin_m + cfg.edge_m - 1e-9) << end.transpose();
  // A view from there: the model counts the sector observed from inside it, and the attempt ends.
  objs_[0].W_observed_from.push_back(Vec3(end.x(), end.y(), 0.6));
  at(end);
  ASSERT_EQ(count("sweep_ended"), 1);
  EXPECT_NE(last("sweep_ended").find(": observed"), std::string::npos) << last("sweep_ended");
  Plan final;
  for (int k = 0; k < 3; ++k) final = at(end);
  EXPECT_EQ(final.status, PlanStatus::Complete);
}

TEST_F(SectorVisitTest, OnlyVisitsInsideTheObservationSpaceCount) {
  const auto why = visitTwiceOutsideThenTwiceInside();
  EXPECT_EQ(why[0], "");
  EXPECT_NE(why[1].find("not observed after 2 visits (2 of them inside its observation space)"),
            std::string::npos)
      << why[1];
}

TEST_F(PlannerTest, AViewpointWhoseCellBecomesOccupiedIsReselected) {
  openRoom();
  closeRoom();
  std::vector<mapping::ObjectSummary> objs = {object(4)};
  planner_.applyChanges(box(Vec3(1.0, -0.4, 0.1), Vec3(1.8, 0.4, 0.8), Occupancy::Occupied));
  Plan p = cycle(Pose2{-3, 0, 0}, 0, objs);
  // The viewpoint of sector 0 (towards +x) lies on the +x side of the crate.
  Vec2 vp0(0, 0);
  for (const auto& vp : p.viewpoints) {
    for (std::size_t i = 0; i < vp.sectors.size(); ++i) {
      if (vp.sectors[i] == 0) vp0 = vp.p;
    }
  }
  ASSERT_GT(vp0.x(), 1.8);
  // Something appears right there.
  planner_.applyChanges(box(Vec3(vp0.x() - 0.1, vp0.y() - 0.1, 0.1),
                            Vec3(vp0.x() + 0.1, vp0.y() + 0.1, 1.0), Occupancy::Occupied));
  p = cycle(Pose2{-3, 0, 0}, 100 * kNsPerMs, objs);
  bool reselected = false;
  for (const auto& e : p.events) reselected = reselected || e.what == "semantic_reselected";
  EXPECT_TRUE(reselected);
  for (const auto& vp : p.viewpoints) {
    for (std::size_t i = 0; i < vp.sectors.size(); ++i) {
      if (vp.sectors[i] == 0) {
        EXPECT_GT((vp.p - vp0).norm(), 0.2);
        // Where the body fits (global.narrow_viewpoints: it need not turn there).
        EXPECT_FALSE(planner_.grid().blockedAt(vp.p, Clearance::Body));
      }
    }
  }
}

// A crate in a closed room, the robot west of it at (-3, 0). The safety task refuses the
// paths to the first viewpoint until it is abandoned; every other sector is then observed, so
// nothing is left but the abandoned sectors.
class RevivalTest : public PlannerTest {
 protected:
  static PlannerConfig withWait(double wait_s) {
    PlannerConfig c = config();
    c.global.revive_wait_s = wait_s;
    return c;
  }
  explicit RevivalTest(double wait_s = 60.0) : PlannerTest(withWait(wait_s)) {
    openRoom();
    closeRoom();
    objs_ = {object(4)};
    planner_.applyChanges(box(Vec3(1.0, -0.4, 0.1), Vec3(1.8, 0.4, 0.8), Occupancy::Occupied));
  }
  Plan next(std::uint64_t refused = 0) {
    PlanInput in;
    in.robot = Pose2{-3, 0, 0};
    in.stamp = (t_ += 100 * kNsPerMs);
    in.objects = objs_;
    in.refused_plan = refused;
    return planner_.plan(in);
  }
  static long count(const Plan& p, const char* what) {
    return std::count_if(p.events.begin(), p.events.end(),
                         [&](const PlanEvent& e) { return e.what == what; });
  }
  // The sectors the path's viewpoint serves.
  static std::vector<int> sectorsOf(const Plan& p) {
    std::vector<int> out;
    for (const auto& vp : p.viewpoints) {
      if (vp.kind == ViewpointKind::Semantic && (vp.p - p.path.back().p).norm() < 0.3)
        out.insert(out.end(), vp.sectors.begin(), vp.sectors.end());
    }
    return out;
  }
  // The safety task refuses every path until its viewpoint is abandoned.
  bool refuseUntilAbandoned(Plan p) {
    for (int i = 0; i < 12 && !count(p, "viewpoint_abandoned"); ++i) p = next(p.sequence);
    return count(p, "viewpoint_abandoned") > 0;
  }
  // Abandons the first viewpoint's sectors and observes all the others; returns the former.
  std::vector<int> abandonFirstObserveRest() {
    Plan p = next();
    EXPECT_EQ(p.status, PlanStatus::Path);
    const std::vector<int> first = p.status == PlanStatus::Path ? sectorsOf(p) : std::vector<int>{};
    EXPECT_FALSE(first.empty());
    EXPECT_TRUE(refuseUntilAbandoned(p));
    for (int m = 0; m < 8; ++m) {
      if (std::find(first.begin(), first.end(), m) != first.end()) continue;
      objs_[0].sectors[static_cast<std::size_t>(m)].observed = true;
      objs_[0].sectors[static_cast<std::size_t>(m)].best_score = 5000;
    }
    return first;
  }
  // A fence around the robot at (-3, 0), 1.6 m square: the roadmap reaches nothing from inside.
  void fence(Occupancy what) {
    planner_.applyChanges(box(Vec3(-3.9, -0.9, 0.1), Vec3(-2.1, -0.8, 1.0), what));
    planner_.applyChanges(box(Vec3(-3.9, 0.8, 0.1), Vec3(-2.1, 0.9, 1.0), what));
    planner_.applyChanges(box(Vec3(-3.9, -0.8, 0.1), Vec3(-3.8, 0.8, 1.0), what));
    planner_.applyChanges(box(Vec3(-2.2, -0.8, 0.1), Vec3(-2.1, 0.8, 1.0), what));
  }
  std::vector<mapping::ObjectSummary> objs_;
  TimeNs t_ = 0;
};

TEST_F(RevivalTest, AnAbandonedSectorIsTriedAgainOnceBeforeExplorationIsComplete) {
  ASSERT_EQ(planner_.config().global.revive_abandoned, 1);
  const std::vector<int> first = abandonFirstObserveRest();
  ASSERT_FALSE(first.empty());
  // Instead of completing, the planner tries the abandoned sectors again …
  Plan p = next();
  EXPECT_EQ(p.status, PlanStatus::Wait);
  EXPECT_EQ(count(p, "semantic_revived"), static_cast<long>(first.size()));
  EXPECT_FALSE(p.exploration_complete);
  p = next();
  ASSERT_EQ(p.status, PlanStatus::Path);
  EXPECT_EQ(sectorsOf(p), first);
  // … once: abandoned again, they stay abandoned and exploration is complete.
  ASSERT_TRUE(refuseUntilAbandoned(p));
  p = next();
  EXPECT_EQ(count(p, "semantic_revived"), 0);
  EXPECT_EQ(p.status, PlanStatus::Complete);
}

// Tried again from a boxed-in robot, every abandoned sector would find no viewpoint the roadmap
// reaches and be given up at once (the factory, after 60 s boxed in). They wait instead, the
// plan asking the SAESM to recover, and are tried again once the robot is free.
TEST_F(RevivalTest, AbandonedSectorsWaitWhileTheRobotIsBoxedIn) {
  const std::vector<int> first = abandonFirstObserveRest();
  ASSERT_FALSE(first.empty());
  fence(Occupancy::Occupied);
  Plan p = next();
  EXPECT_EQ(p.status, PlanStatus::NoPath);
  EXPECT_EQ(count(p, "revive_waiting"), 1);
  EXPECT_EQ(count(p, "semantic_revived"), 0);
  long waiting = 0;
  for (int i = 0; i < 50; ++i) {
    p = next();
    waiting += count(p, "revive_waiting");
    EXPECT_EQ(p.status, PlanStatus::NoPath);
    EXPECT_EQ(count(p, "semantic_revived"), 0);
    EXPECT_EQ(count(p, "semantic_given_up"), 0);
  }
  EXPECT_EQ(waiting, 0);  // said once
  // Free again: the sectors are tried again, and the path goes to their viewpoint.
  fence(Occupancy::Free);
  long revived = 0, given_up = 0;
  for (int i = 0; i < 40 && p.status != PlanStatus::Path; ++i) {
    p = next();
    revived += count(p, "semantic_revived");
    given_up += count(p, "semantic_given_up");
  }
  EXPECT_EQ(revived, static_cast<long>(first.size()));
  EXPECT_EQ(given_up, 0);
  ASSERT_EQ(p.status, PlanStatus::Path);
  EXPECT_EQ(sectorsOf(p), first);
}

class RevivalShortWaitTest : public RevivalTest {
 protected:
  RevivalShortWaitTest() : RevivalTest(2.0) {}
};

// The wait has an end: a robot that stays boxed in tries them from where it is.
TEST_F(RevivalShortWaitTest, AbandonedSectorsAreTriedAgainAfterTheWaitEvenIfStillBoxedIn) {
  const std::vector<int> first = abandonFirstObserveRest();
  ASSERT_FALSE(first.empty());
  fence(Occupancy::Occupied);
  Plan p = next();
  ASSERT_EQ(p.status, PlanStatus::NoPath);
  int cycles = 1;
  long revived = 0;
  for (; cycles < 100 && !revived; ++cycles) {
    p = next();
    revived = count(p, "semantic_revived");
  }
  EXPECT_EQ(revived, static_cast<long>(first.size()));
  EXPECT_NEAR(cycles * 0.1, 2.0, 0.15);
  // From inside the fence they are given up, and exploration ends.
  for (int i = 0; i < 100 && p.status != PlanStatus::Complete; ++i) p = next();
  EXPECT_EQ(p.status, PlanStatus::Complete);
}

// Outside the LPH a region keeps its selection from when it was last sampled; a viewpoint
// abandoned since leaves it (it used to stay, planned and abandoned again every
// unreachable_cycles until the robot came by). The region then waits until nothing else is
// left (by default) or gets a stand-in at once (global.reroute_abandoned_regions).
class FarRegionTest : public PlannerTest {
 protected:
  static PlannerConfig withReroute(bool reroute) {
    PlannerConfig c = config();
    c.global.reroute_abandoned_regions = reroute;
    return c;
  }
  explicit FarRegionTest(bool reroute = false) : PlannerTest(withReroute(reroute)) {
    // A closed corridor room along x (no frontier) with a crate at its +x end.
    planner_.applyChanges(box(Vec3(-9.5, -3, 0.1), Vec3(9.5, 3, 2.0), Occupancy::Free));
    planner_.applyChanges(box(Vec3(-9.5, -3, 0.0), Vec3(9.5, 3, 0.1), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(-9.6, -3.1, 0.0), Vec3(9.6, -3.0, 2.1), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(-9.6, 3.0, 0.0), Vec3(9.6, 3.1, 2.1), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(-9.6, -3.0, 0.0), Vec3(-9.5, 3.0, 2.1), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(9.5, -3.0, 0.0), Vec3(9.6, 3.0, 2.1), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(-9.5, -3, 2.0), Vec3(9.5, 3, 2.1), Occupancy::Occupied));
    objs_ = {object(4)};
    objs_[0].W_box = Aabb3::fromMinMax(Vec3(6.0, -0.4, 0.0), Vec3(6.8, 0.4, 0.8));
    for (auto& v : objs_[0].W_voxels) v.x() += 5.0f;
    planner_.applyChanges(box(Vec3(6.0, -0.4, 0.1), Vec3(6.8, 0.4, 0.8), Occupancy::Occupied));
  }
  Plan next(double x, std::uint64_t refused = 0) {
    PlanInput in;
    in.robot = Pose2{x, 0, M_PI};
    in.stamp = (t_ += 100 * kNsPerMs);
    in.objects = objs_;
    in.refused_plan = refused;
    return planner_.plan(in);
  }
  // Samples the crate's sectors with the robot beside it, then walks it to the far end, where
  // the crate's regions are outside the LPH (which reaches 8 m from the robot).
  Plan walkAway() {
    Plan p = next(4.0);
    EXPECT_EQ(p.status, PlanStatus::Path);
    for (double x = 3.0; x > -8.5; x -= 0.5) p = next(x);
    return next(-8.5);
  }
  // The safety task refuses every path: each viewpoint is given up, the sectors are tried once
  // more (semantic_revived), given up again, and exploration is complete. Returns how often
  // each viewpoint was abandoned.
  std::map<std::pair<long, long>, int> refuseEverything() {
    Plan p = walkAway();
    EXPECT_EQ(p.status, PlanStatus::Path);
    std::map<std::pair<long, long>, int> abandoned;
    int cycles = 0;
    for (; cycles < 2000 && p.status != PlanStatus::Complete; ++cycles) {
      p = next(-8.5, p.sequence);
      for (const auto& e : p.events) {
        if (e.what == "regions_revisited") ++revisits_;
        if (e.what != "viewpoint_abandoned") continue;
        double x = 0, y = 0;
        EXPECT_EQ(std::sscanf(e.reason.c_str(), "viewpoint (%lf, %lf)", &x, &y), 2) << e.reason;
        ++abandoned[{std::lround(x * 10), std::lround(y * 10)}];
      }
    }
    EXPECT_EQ(p.status, PlanStatus::Complete) << "after " << cycles << " cycles";
    EXPECT_FALSE(abandoned.empty());
    return abandoned;
  }
  int revisits_ = 0;
  std::vector<mapping::ObjectSummary> objs_;
  TimeNs t_ = 0;
};

class FarRegionRerouteTest : public FarRegionTest {
 protected:
  FarRegionRerouteTest() : FarRegionTest(true) {}
};

TEST_F(FarRegionTest, AViewpointAbandonedOutsideTheLphIsNotAbandonedOverAndOver) {
  for (const auto& [where, n] : refuseEverything()) {
    EXPECT_LE(n, 2) << "viewpoint (" << where.first / 10.0 << ", " << where.second / 10.0 << ")";
  }
  // The crate's regions waited, with nothing else left they got their stand-ins.
  EXPECT_GE(revisits_, 1);
}

TEST_F(FarRegionRerouteTest, AViewpointAbandonedOutsideTheLphIsNotAbandonedOverAndOver) {
  for (const auto& [where, n] : refuseEverything()) {
    EXPECT_LE(n, 2) << "viewpoint (" << where.first / 10.0 << ", " << where.second / 10.0 << ")";
  }
  EXPECT_EQ(revisits_, 0);  // rerouted at once: no region waits
}

// A region's stand-in whose path stops getting shorter (the robot held still: a braking loop,
// a body pressed against something) is abandoned after chase_timeout_s, but its region keeps
// its frontier and waits: with nothing else left it gets a stand-in again, and only that one,
// abandoned in turn, gives the frontier up. (It used to be given up at the first stall, which
// lost whole rooms.)
TEST_F(PlannerTest, AStallOnAFarRegionsStandInDoesNotGiveItsFrontierUp) {
  openEndedCorridor();
  const double timeout = planner_.config().global.chase_timeout_s;
  ASSERT_GT(timeout, 0.0);
  std::vector<std::string> abandoned;
  int revisits = 0;
  Plan p;
  TimeNs t = 0;
  for (int i = 0; i < 1000 && p.status != PlanStatus::Complete; ++i, t += 500 * kNsPerMs) {
    p = cycle(Pose2{-3, 0, 0}, t);
    for (const auto& e : p.events) {
      if (e.what == "regions_revisited") ++revisits;
      if (e.what == "viewpoint_abandoned") abandoned.push_back(e.reason);
    }
    if (abandoned.empty()) {
      ASSERT_EQ(p.status, PlanStatus::Path) << "at " << toSec(t) << " s";
      EXPECT_GT(p.path.back().p.x(), 3.0);
    }
  }
  ASSERT_EQ(p.status, PlanStatus::Complete);
  // The frontier spans two regions (y < 0 and y > 0): each stand-in stalls twice, first
  // keeping its frontier, then, after the regions were revisited, giving it up.
  std::map<int, std::vector<std::string>> by_region;
  for (const auto& a : abandoned) {
    EXPECT_NE(a.find("no shorter"), std::string::npos) << a;
    const auto at = a.find("stood for region ");
    ASSERT_NE(at, std::string::npos) << a;
    by_region[std::atoi(a.c_str() + at + 17)].push_back(a);
  }
  EXPECT_EQ(by_region.size(), 2u);
  for (const auto& [region, why] : by_region) {
    ASSERT_EQ(why.size(), 2u) << "region " << region;
    EXPECT_NE(why[0].find("wait to be tried again"), std::string::npos) << why[0];
    EXPECT_NE(why[1].find("given up"), std::string::npos) << why[1];
  }
  EXPECT_EQ(revisits, 1);
  // Two chases of chase_timeout_s each, not one.
  EXPECT_GE(toSec(t), 2.0 * timeout);
}

// Only a region's first stall keeps its frontier: a region the robot passes by is sampled
// afresh (and forgets that it waited), and its next stand-in, stalled on again, gives the
// frontier up. (Before, each such stand-in kept it, and a mission went round in circles.)
TEST_F(PlannerTest, OnlyARegionsFirstStallKeepsItsFrontier) {
  openEndedCorridor();
  std::vector<std::string> abandoned;
  Plan p;
  TimeNs t = 0;
  const auto step = [&](double x) {
    p = cycle(Pose2{x, 0, 0}, t);
    t += 500 * kNsPerMs;
    for (const auto& e : p.events) {
      if (e.what == "viewpoint_abandoned") abandoned.push_back(e.reason);
    }
  };
  while (abandoned.empty() && t < fromSec(200)) step(-3.0);
  ASSERT_EQ(abandoned.size(), 1u);
  ASSERT_NE(abandoned[0].find("wait to be tried again"), std::string::npos) << abandoned[0];
  // The robot passes by: the far regions are inside its LPH (which reaches x = 5.1) and
  // sampled afresh.
  for (int i = 0; i < 3; ++i) step(-2.9);
  do {
    step(-3.0);
  } while (p.status != PlanStatus::Complete && t < fromSec(600));
  ASSERT_EQ(p.status, PlanStatus::Complete);
  // Per region (two): one stall keeps the frontier, whatever happened in between.
  std::map<int, int> kept;
  for (const auto& a : abandoned) {
    const auto at = a.find("stood for region ");
    ASSERT_NE(at, std::string::npos) << a;
    kept[std::atoi(a.c_str() + at + 17)] += a.find("wait to be tried again") != std::string::npos;
  }
  EXPECT_EQ(kept.size(), 2u);
  for (const auto& [region, n] : kept) EXPECT_EQ(n, 1) << "region " << region;
}

TEST_F(PlannerTest, NoPathWhenTheRobotIsWalledIn) {
  openRoom();
  // A tight box of walls around the robot's position, viewpoints outside.
  planner_.applyChanges(box(Vec3(-3.8, -0.8, 0.1), Vec3(-2.2, -0.7, 1.0), Occupancy::Occupied));
  planner_.applyChanges(box(Vec3(-3.8, 0.7, 0.1), Vec3(-2.2, 0.8, 1.0), Occupancy::Occupied));
  planner_.applyChanges(box(Vec3(-3.8, -0.8, 0.1), Vec3(-3.7, 0.8, 1.0), Occupancy::Occupied));
  planner_.applyChanges(box(Vec3(-2.3, -0.8, 0.1), Vec3(-2.2, 0.8, 1.0), Occupancy::Occupied));
  Plan p;
  for (int i = 0; i < 2; ++i) p = cycle(Pose2{-3, 0, 0}, i * 100 * kNsPerMs);
  EXPECT_EQ(p.status, PlanStatus::NoPath);
  ASSERT_FALSE(p.events.empty());
  EXPECT_EQ(p.events.back().what, "no_path");
}

// The exits and approaches below are what a robot has where the roadmap has no corridor nodes
// (prm.corridor_nodes off, or a gap with room to turn close by): tested without them.
class NoCorridorTest : public PlannerTest {
 protected:
  static PlannerConfig noCorridor() {
    PlannerConfig c = config();
    c.prm.corridor_nodes = false;
    return c;
  }
  NoCorridorTest() : PlannerTest(noCorridor()) {}
};

// A dead-end gap 1.3 m wide: the body fits (0.4 m clearance and a cell each side), its turning
// circle (0.68 m) does not. A robot standing in it drives straight out, the shorter way.
TEST_F(NoCorridorTest, ARobotThatCannotTurnWhereItStandsDrivesStraightOutOfTheGap) {
  openRoom();
  deadEndGap();
  ASSERT_TRUE(planner_.grid().blockedAt(Vec2(2.0, 0.0), Clearance::Turn));
  ASSERT_FALSE(planner_.grid().blockedAt(Vec2(2.0, 0.0), Clearance::Body));
  // Facing the dead end: backwards out of it.
  Plan p = cycle(Pose2{2.0, 0.0, 0.0}, 0);
  ASSERT_EQ(p.status, PlanStatus::Path);
  EXPECT_TRUE(p.exit);
  EXPECT_TRUE(p.reverse);
  ASSERT_GE(p.path.size(), 2u);
  const Vec2 end = p.path.back().p;
  EXPECT_FALSE(planner_.grid().blockedAt(end, Clearance::Turn));
  EXPECT_LT(end.x(), 0.0);
  EXPECT_NEAR(end.y(), 0.0, 1e-6);
  EXPECT_GE(p.path_length_m, planner_.config().global.exit_min_m);
  EXPECT_LE(p.path_length_m, planner_.config().global.exit_max_m + 1e-9);
  ASSERT_FALSE(p.events.empty());
  EXPECT_EQ(p.events.back().what, "exit");
  // Said once for consecutive exits.
  p = cycle(Pose2{2.0, 0.0, 0.0}, 100 * kNsPerMs);
  ASSERT_TRUE(p.exit);
  EXPECT_TRUE(std::none_of(p.events.begin(), p.events.end(),
                           [](const PlanEvent& e) { return e.what == "exit"; }));
  // Facing out it leaves forwards (straight to the mouth when the path would turn it first).
  p = cycle(Pose2{1.0, 0.0, kPi}, 150 * kNsPerMs);
  ASSERT_EQ(p.status, PlanStatus::Path);
  EXPECT_FALSE(p.reverse);
  ASSERT_GE(p.path.size(), 2u);
  EXPECT_LT(p.path[1].p.x(), 1.0);
  EXPECT_NEAR(p.path[1].p.y(), 0.0, 0.2);
  // Moving, the robot is driving a path through the gap: no exit.
  PlanInput in;
  in.robot = Pose2{2.0, 0.0, 0.0};
  in.speed_mps = 1.0;
  in.stamp = 200 * kNsPerMs;
  EXPECT_FALSE(planner_.plan(in).exit);
  // Where it can turn, there is no exit either.
  EXPECT_FALSE(cycle(Pose2{-3.0, 0.0, 0.0}, 300 * kNsPerMs).exit);
}

class ReverseTest : public PlannerTest {
 protected:
  static PlannerConfig reverse() {
    PlannerConfig c = config();
    c.global.reverse_along_path = true;
    return c;
  }
  ReverseTest() : PlannerTest(reverse()) {}
};

// In the same gap but near its mouth, standing a little askew and facing the dead end, the robot
// has a path out: it drives that path backwards (steered along it) rather than straight along
// its heading, which askew would meet a side of the gap. Moving or not.
TEST_F(ReverseTest, ARobotThatCannotTurnDrivesItsPathBackwardsWhenItLeadsOffBehind) {
  openRoom();
  deadEndGap();
  const Pose2 askew{1.0, 0.05, 0.2};
  ASSERT_TRUE(planner_.grid().blockedAt(Vec2(askew.x, askew.y), Clearance::Turn));
  Plan p = cycle(askew, 0);
  ASSERT_EQ(p.status, PlanStatus::Path);
  EXPECT_FALSE(p.exit);
  EXPECT_TRUE(p.reverse);
  ASSERT_GE(p.path.size(), 2u);
  EXPECT_LT(p.path[1].p.x(), askew.x);  // out of the gap
  EXPECT_EQ(std::count_if(p.events.begin(), p.events.end(),
                          [](const PlanEvent& e) { return e.what == "reverse"; }),
            1);
  // Said once while it keeps reversing; moving makes no difference.
  PlanInput in;
  in.robot = Pose2{0.8, 0.05, 0.2};
  in.speed_mps = -0.5;
  in.stamp = 100 * kNsPerMs;
  p = planner_.plan(in);
  ASSERT_EQ(p.status, PlanStatus::Path);
  EXPECT_TRUE(p.reverse);
  EXPECT_FALSE(p.exit);
  EXPECT_TRUE(std::none_of(p.events.begin(), p.events.end(),
                           [](const PlanEvent& e) { return e.what == "reverse"; }));
  // Facing out it drives forwards; where it can turn it turns.
  EXPECT_FALSE(cycle(Pose2{1.0, 0.0, kPi}, 200 * kNsPerMs).reverse);
  EXPECT_FALSE(cycle(Pose2{-3.0, 0.0, 0.0}, 300 * kNsPerMs).reverse);
}

TEST(PlanPath, PointAlongInterpolatesWithinTheSegmentItFallsIn) {
  // 0.5 m out, then back past the start: 0.6 m along is 0.1 m back from the turn, not the end.
  const std::vector<PathPoint> path = {{Vec2(0, 0)}, {Vec2(0.5, 0)}, {Vec2(-2, 0)}};
  EXPECT_NEAR((pointAlong(path, 0.6) - Vec2(0.4, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((pointAlong(path, 0.25) - Vec2(0.25, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((pointAlong(path, 10.0) - Vec2(-2, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((pointAlong({{Vec2(1, 2)}}, 0.6) - Vec2(1, 2)).norm(), 0.0, 1e-12);
}

// Without reverse_along_path (the default) the same robot drives straight along its heading
// (an exit).
TEST_F(PlannerTest, ARobotThatCannotTurnLeavesByAnExitAlongItsHeading) {
  openRoom();
  deadEndGap();
  const Plan p = cycle(Pose2{1.0, 0.0, 0.0}, 0);
  ASSERT_EQ(p.status, PlanStatus::Path);
  EXPECT_TRUE(p.exit);
  EXPECT_TRUE(p.reverse);
  ASSERT_EQ(p.path.size(), 2u);
  EXPECT_NEAR(p.path.back().p.y(), 0.0, 1e-6);  // straight back along the heading
}

// A sector seen only from inside a dead-end gap narrower than the turning circle, between a
// long crate and a wall, deeper than a viewpoint's link to any node: abandoned as unreachable,
// then tried again before completion, the robot drives to the gap's mouth, where it can turn,
// and straight in from there.
TEST_F(NoCorridorTest, ARevivedNarrowViewpointIsApproachedStraightFromWhereTheRobotCanTurn) {
  openRoom();
  closeRoom();
  mapping::ObjectSummary crate = object(4);
  crate.W_box = Aabb3::fromMinMax(Vec3(1.0, 0.65, 0.0), Vec3(3.5, 1.45, 0.8));
  crate.W_voxels.clear();
  for (double x = 1.05; x < 3.5; x += 0.1) {
    for (double y = 0.7; y < 1.45; y += 0.1) {
      for (double z = 0.05; z < 0.8; z += 0.1) crate.W_voxels.emplace_back(x, y, z);
    }
  }
  planner_.applyChanges(box(Vec3(1.0, 0.65, 0.1), Vec3(3.5, 1.45, 0.8), Occupancy::Occupied));
  planner_.applyChanges(box(Vec3(-0.5, 0.65, 0.1), Vec3(1.0, 0.75, 1.0), Occupancy::Occupied));
  planner_.applyChanges(box(Vec3(-0.5, -0.75, 0.1), Vec3(3.6, -0.65, 1.0), Occupancy::Occupied));
  planner_.applyChanges(box(Vec3(3.5, -0.75, 0.1), Vec3(3.6, 0.65, 1.0), Occupancy::Occupied));
  // Only sector 5 (225°–270°, inside the gap) is left.
  for (int m = 0; m < 8; ++m) {
    if (m == 5) continue;
    crate.sectors[static_cast<std::size_t>(m)].observed = true;
    crate.sectors[static_cast<std::size_t>(m)].best_score = 5000;
  }
  const std::vector<mapping::ObjectSummary> objs = {crate};
  const auto has = [](const Plan& p, const char* what) {
    return std::any_of(p.events.begin(), p.events.end(),
                       [&](const PlanEvent& e) { return e.what == what; });
  };
  Plan p;
  int i = 0;
  for (; i < 60 && !has(p, "viewpoint_abandoned"); ++i) {
    p = cycle(Pose2{-3, 0, 0}, i * 100 * kNsPerMs, objs);
    ASSERT_NE(p.status, PlanStatus::Complete);
  }
  ASSERT_TRUE(has(p, "viewpoint_abandoned"));
  for (int k = 0; k < 4 && p.status != PlanStatus::Path; ++k, ++i) {
    p = cycle(Pose2{-3, 0, 0}, i * 100 * kNsPerMs, objs);
  }
  ASSERT_EQ(p.status, PlanStatus::Path);
  ASSERT_GE(p.path.size(), 3u);
  const Vec2 vp = p.path.back().p;
  const Vec2 mouth = p.path[p.path.size() - 2].p;
  const PlanningGrid& g = planner_.grid();
  EXPECT_EQ(observationSector(crate.W_box, vp, planner_.config().semantic.sectors), 5);
  EXPECT_TRUE(g.blockedAt(vp, Clearance::Turn));  // in the gap
  EXPECT_FALSE(g.blockedAt(mouth, Clearance::Turn));
  EXPECT_LT(mouth.x(), -0.5);            // outside it
  EXPECT_NEAR(mouth.y(), vp.y(), 0.35);  // … and in line with the viewpoint
  EXPECT_TRUE(g.segmentClear(mouth, vp, Clearance::Body, false));
  EXPECT_LE((vp - mouth).norm(), planner_.config().global.exit_max_m + 1e-9);
  // No roadmap node is close enough to link the viewpoint directly.
  std::vector<int> near;
  planner_.prm().nodesNear(vp, planner_.config().global.semantic_link_m, near);
  EXPECT_TRUE(std::none_of(near.begin(), near.end(), [&](int id) {
    return g.segmentClear(planner_.prm().node(id).p, vp, Clearance::Body, false);
  }));
}

// A base that steps sideways (Spot), with global.sidestep.
class SidestepTest : public PlannerTest {
 protected:
  static PlannerConfig sidestep() {
    PlannerConfig c = config();
    c.prm.corridor_nodes = false;
    c.global.sidestep = true;
    return c;
  }
  static RobotProfile legged() {
    RobotProfile r = husky();
    r.lateral_speed_max_mps = 0.5;
    return r;
  }
  SidestepTest() : PlannerTest(sidestep(), legged()) {}
  // A crate (x 0–1, y 0–0.8) with a wall 0.3 m above it running east to the room's wall
  // (y 1.1–1.2, x -0.5–5), like a window frame beside a stack of material. The crate's sector 0
  // (0°–45° about its centre (0.5, 0.4)) is the strip between the crate's centre line and the
  // wall, 0.7 m deep: the body (1.0 × 0.6 m and 0.1 m each side) fits there only facing along
  // it, cannot turn in it, and a straight drive in from the open south puts its front into the
  // wall. From above the wall the crate is hidden.
  mapping::ObjectSummary stripBesideCrate() {
    openRoom();
    closeRoom();
    const auto wall = [&](Vec3 lo, Vec3 hi) {
      planner_.applyChanges(box(lo, hi, Occupancy::Occupied));
    };
    wall(Vec3(0.0, 0.0, 0.1), Vec3(1.0, 0.8, 0.8));   // the crate
    wall(Vec3(-0.5, 1.1, 0.1), Vec3(5.0, 1.2, 1.5));  // the wall
    mapping::ObjectSummary crate = object(4);
    crate.W_box = Aabb3::fromMinMax(Vec3(0.0, 0.0, 0.0), Vec3(1.0, 0.8, 0.8));
    crate.W_voxels.clear();
    for (double x = 0.05; x < 1.0; x += 0.1) {
      for (double y = 0.05; y < 0.8; y += 0.1) {
        for (double z = 0.05; z < 0.8; z += 0.1) crate.W_voxels.emplace_back(x, y, z);
      }
    }
    for (int m = 1; m < 8; ++m) {  // only sector 0 is left
      crate.sectors[static_cast<std::size_t>(m)].observed = true;
      crate.sectors[static_cast<std::size_t>(m)].best_score = 5000;
    }
    return crate;
  }
};

// The robot drives to below the strip, turns to face along it and steps in sideways: the
// plan's last segment is a step whose swept body box the map clears, from a place where the
// robot can turn; and it leaves the same way.
TEST_F(SidestepTest, AViewpointInAStripTheBodyFitsOnlyLengthwiseIsSteppedIntoSideways) {
  const std::vector<mapping::ObjectSummary> objs = {stripBesideCrate()};
  Plan p;
  int i = 0;
  for (; i < 100 && (p.status != PlanStatus::Path || !p.path.back().sideways); ++i) {
    p = cycle(Pose2{3, -1.5, 0}, i * 100 * kNsPerMs, objs);
  }
  ASSERT_EQ(p.status, PlanStatus::Path);
  ASSERT_GE(p.path.size(), 3u);
  const PathPoint& end = p.path.back();
  ASSERT_TRUE(end.sideways) << "ends at (" << end.p.x() << ", " << end.p.y() << ")";
  const Vec2 q = p.path[p.path.size() - 2].p;
  const PlanningGrid& g = planner_.grid();
  EXPECT_EQ(observationSector(objs[0].W_box, end.p, planner_.config().semantic.sectors), 0);
  EXPECT_GT(end.p.y(), 0.4);  // in the strip
  EXPECT_TRUE(g.blockedAt(end.p, Clearance::Turn));
  EXPECT_FALSE(g.blockedAt(q, Clearance::Turn));  // turns where the step starts
  EXPECT_TRUE(g.sweptBoxClear(q, end.p, end.yaw, 0.6, 0.4, false));
  EXPECT_LE((end.p - q).norm(), planner_.config().global.exit_max_m + 1e-9);
  // Facing along the strip (east or west); the rest of the path driven along.
  EXPECT_LT(std::abs(std::sin(end.yaw)), 0.4);
  for (std::size_t k = 0; k + 1 < p.path.size(); ++k) EXPECT_FALSE(p.path[k].sideways) << k;
  EXPECT_DOUBLE_EQ(p.goal_tolerance_m, planner_.config().global.sidestep_tolerance_m);
  // Standing there it cannot turn: it steps out, holding its heading, to where it can.
  const Plan out = cycle(Pose2{end.p.x(), end.p.y(), end.yaw}, (i + 1) * 100 * kNsPerMs, objs);
  ASSERT_EQ(out.status, PlanStatus::Path);
  ASSERT_TRUE(out.exit);
  ASSERT_TRUE(out.path.back().sideways);
  EXPECT_DOUBLE_EQ(out.path.back().yaw, end.yaw);
  EXPECT_FALSE(g.blockedAt(out.path.back().p, Clearance::Turn));
  EXPECT_TRUE(g.sweptBoxClear(end.p, out.path.back().p, end.yaw, 0.6, 0.4, false));
}

// Without global.sidestep, or for a base that cannot step sideways, no path ends in the strip.
TEST_F(SidestepTest, WithoutSidestepNoPathEndsInTheStrip) {
  for (const bool lateral : {true, false}) {
    PlannerConfig c = sidestep();
    RobotProfile r = legged();
    if (lateral) {
      c.global.sidestep = false;
    } else {
      r.lateral_speed_max_mps = 0.0;
    }
    Planner planner(c, r);
    std::swap(planner_, planner);
    const std::vector<mapping::ObjectSummary> objs = {stripBesideCrate()};
    for (int i = 0; i < 100; ++i) {
      const Plan p = cycle(Pose2{3, -1.5, 0}, i * 100 * kNsPerMs, objs);
      if (p.status != PlanStatus::Path) continue;
      EXPECT_FALSE(p.path.back().sideways);
      EXPECT_NE(
          observationSector(objs[0].W_box, p.path.back().p, planner_.config().semantic.sectors), 0)
          << "lateral " << lateral << " at (" << p.path.back().p.x() << ", " << p.path.back().p.y()
          << ")";
    }
    std::swap(planner_, planner);
  }
}

// A crate (x 1.0–1.8, y −0.4–0.4) with a table edge north of it (x 0.6–2.2, y 1.7–1.8), like a
// robot arm and its work table in a factory cell. Sector 2 (90°–135°) is, near the crate, the
// 1.3 m gap between the two: the Husky's body fits there (0.43 m each side) but not its turning
// circle (0.7 m), and the gap is closed at its ends only by the sector's edges. Farther out, west
// of the table's end, the sector has room to turn.
class TurnRoomTest : public PlannerTest {
 protected:
  static PlannerConfig prefer(bool on) {
    PlannerConfig c = config();
    c.prm.corridor_nodes = false;
    c.semantic.prefer_turn_room = on;
    return c;
  }
  explicit TurnRoomTest(bool on = true) : PlannerTest(prefer(on)) {
    openRoom();
    closeRoom();
    planner_.applyChanges(box(Vec3(1.0, -0.4, 0.1), Vec3(1.8, 0.4, 0.8), Occupancy::Occupied));
    planner_.applyChanges(box(Vec3(0.6, 1.7, 0.1), Vec3(2.2, 1.8, 0.9), Occupancy::Occupied));
    objs_ = {object(4)};
    for (int m = 0; m < 8; ++m) {  // only sector 2 is left
      if (m == 2) continue;
      objs_[0].sectors[static_cast<std::size_t>(m)].observed = true;
      objs_[0].sectors[static_cast<std::size_t>(m)].best_score = 5000;
    }
  }
  // The sector-2 viewpoint of the first plan with a path (and the plan).
  std::optional<Vec2> sectorViewpoint(Plan* plan) {
    for (int i = 0; i < 20; ++i) {
      *plan = cycle(Pose2{-3, 0, 0}, i * 100 * kNsPerMs, objs_);
      for (const auto& vp : plan->viewpoints) {
        if (vp.kind == ViewpointKind::Semantic && plan->status == PlanStatus::Path) return vp.p;
      }
    }
    return std::nullopt;
  }
  std::vector<mapping::ObjectSummary> objs_;
};

class TurnRoomOffTest : public TurnRoomTest {
 protected:
  TurnRoomOffTest() : TurnRoomTest(false) {}
};

// With semantic.prefer_turn_room the sector's viewpoint is where the robot can turn (and the
// roadmap reaches it): west of the table, not in the gap.
TEST_F(TurnRoomTest, ASectorViewpointIsWhereTheRobotCanTurnWhenTheSectorHasSuchAPlace) {
  Plan p;
  const std::optional<Vec2> vp = sectorViewpoint(&p);
  ASSERT_TRUE(vp);
  const PlanningGrid& g = planner_.grid();
  EXPECT_FALSE(g.blockedAt(*vp, Clearance::Turn)) << "(" << vp->x() << ", " << vp->y() << ")";
  EXPECT_EQ(observationSector(objs_[0].W_box, *vp, planner_.config().semantic.sectors), 2);
  EXPECT_LT(vp->x(), 0.6);  // beyond the table's end
  EXPECT_LT((p.path.back().p - *vp).norm(), 1e-9);
}

// Without it the best-scoring candidate is kept: the nearest, in the gap where the robot
// cannot turn.
TEST_F(TurnRoomOffTest, ASectorViewpointIsTheNearestUsableCandidateEvenWhereTheRobotCannotTurn) {
  Plan p;
  const std::optional<Vec2> vp = sectorViewpoint(&p);
  ASSERT_TRUE(vp);
  const PlanningGrid& g = planner_.grid();
  EXPECT_TRUE(g.blockedAt(*vp, Clearance::Turn)) << "(" << vp->x() << ", " << vp->y() << ")";
  EXPECT_FALSE(g.blockedAt(*vp, Clearance::Body));
  EXPECT_EQ(observationSector(objs_[0].W_box, *vp, planner_.config().semantic.sectors), 2);
  EXPECT_GT(vp->y(), 0.4);  // between the crate and the table
  EXPECT_LT(vp->y(), 1.7);
  EXPECT_GT(vp->x(), 0.6);
}

// Boxed in, the robot leaves a corridor too narrow to turn in by the shorter way; brought
// back to where it started (a retrace), it takes the other way out: the first led into a dead
// end. (Without that, exit and retrace take turns until the mission's time runs out.)
TEST_F(NoCorridorTest, AnExitThatLedIntoADeadEndIsNotTakenAgain) {
  openRoom();
  const auto wall = [&](Vec3 lo, Vec3 hi) {
    planner_.applyChanges(box(lo, hi, Occupancy::Occupied));
  };
  // Corridor x 0..2, 1.3 m wide, between two closed chambers x -2.5..0 and 2..4.5.
  wall(Vec3(0, 0.65, 0.1), Vec3(2, 0.75, 1.0));
  wall(Vec3(0, -0.75, 0.1), Vec3(2, -0.65, 1.0));
  wall(Vec3(-2.6, 1.5, 0.1), Vec3(4.6, 1.6, 1.0));
  wall(Vec3(-2.6, -1.6, 0.1), Vec3(4.6, -1.5, 1.0));
  wall(Vec3(-2.6, -1.5, 0.1), Vec3(-2.5, 1.5, 1.0));
  wall(Vec3(4.5, -1.5, 0.1), Vec3(4.6, 1.5, 1.0));
  wall(Vec3(-0.1, 0.75, 0.1), Vec3(0.0, 1.5, 1.0));
  wall(Vec3(-0.1, -1.5, 0.1), Vec3(0.0, -0.75, 1.0));
  wall(Vec3(2.0, 0.75, 0.1), Vec3(2.1, 1.5, 1.0));
  wall(Vec3(2.0, -1.5, 0.1), Vec3(2.1, -0.75, 1.0));
  const Pose2 start{1.3, 0.0, 0.0};
  ASSERT_TRUE(planner_.grid().blockedAt(Vec2(start.x, start.y), Clearance::Turn));
  Plan p = cycle(start, 0);
  ASSERT_EQ(p.status, PlanStatus::Path);
  ASSERT_TRUE(p.exit);
  EXPECT_FALSE(p.reverse);  // forwards is shorter
  EXPECT_GT(p.path.back().p.x(), 2.0);
  // At its end it can turn: no exit.
  p = cycle(Pose2{p.path.back().p.x(), 0.0, 0.0}, 500 * kNsPerMs);
  EXPECT_FALSE(p.exit);
  // Retraced to the start, boxed in again (no path from the corridor): out the other way.
  p = cycle(start, 1000 * kNsPerMs);
  ASSERT_TRUE(std::any_of(p.events.begin(), p.events.end(),
                          [](const PlanEvent& e) { return e.what == "no_path"; }));
  ASSERT_TRUE(p.exit);
  EXPECT_TRUE(p.reverse);
  EXPECT_LT(p.path.back().p.x(), 0.0);
}

// Boxed in for stuck_abandon_s, through recoveries that mend nothing, the robot gives up what
// it cannot reach, and only then.
TEST_F(PlannerTest, ARobotBoxedInForAMinuteAbandonsWhatItCannotReach) {
  openRoom();
  planner_.applyChanges(box(Vec3(-3.8, -0.8, 0.1), Vec3(-2.2, -0.7, 1.0), Occupancy::Occupied));
  planner_.applyChanges(box(Vec3(-3.8, 0.7, 0.1), Vec3(-2.2, 0.8, 1.0), Occupancy::Occupied));
  planner_.applyChanges(box(Vec3(-3.8, -0.8, 0.1), Vec3(-3.7, 0.8, 1.0), Occupancy::Occupied));
  planner_.applyChanges(box(Vec3(-2.3, -0.8, 0.1), Vec3(-2.2, 0.8, 1.0), Occupancy::Occupied));
  const double limit = planner_.config().global.stuck_abandon_s;
  ASSERT_GT(limit, 0.0);
  const auto abandoned = [](const Plan& p) {
    return std::count_if(p.events.begin(), p.events.end(), [](const PlanEvent& e) {
      return e.what == "viewpoint_abandoned" && e.reason.find("recoveries") != std::string::npos;
    });
  };
  int before = 0, at = 0;
  for (int i = 0;; ++i) {
    const TimeNs t = i * 500 * kNsPerMs;
    const Plan p = cycle(Pose2{-3, 0, 0}, t);
    if (t < fromSec(limit)) {
      before += static_cast<int>(abandoned(p));
      EXPECT_EQ(p.status, PlanStatus::NoPath);
    } else {
      at = static_cast<int>(abandoned(p));
      break;
    }
  }
  EXPECT_EQ(before, 0);
  EXPECT_GT(at, 0);
}

TEST_F(PlannerTest, IsDeterministicForTheSameSeedAndInput) {
  openRoom();
  Planner other(config(), husky());
  other.applyChanges(box(Vec3(-5, -3, 0.1), Vec3(5, 3, 2.0), Occupancy::Free));
  other.applyChanges(box(Vec3(-5, -3, 0.0), Vec3(5, 3, 0.1), Occupancy::Occupied));
  for (int i = 0; i < 3; ++i) {
    PlanInput in;
    in.robot = Pose2{-3, 0, 0};
    in.stamp = i * 100 * kNsPerMs;
    const Plan a = planner_.plan(in);
    const Plan b = other.plan(in);
    ASSERT_EQ(a.path.size(), b.path.size());
    for (std::size_t k = 0; k < a.path.size(); ++k) EXPECT_EQ(a.path[k].p, b.path[k].p);
    EXPECT_EQ(a.order, b.order);
  }
}

}  // namespace
}  // namespace vantage::planning

namespace vantage::planning {
namespace {

// Collects the dotted keys a config struct declares through visit().
struct KeyCollector {
  std::vector<std::string> keys;
  std::string prefix;
  template <class T>
  void field(const char* key, T&, const char*, cfg::Range = {}, const char* = "") {
    keys.push_back(prefix + key);
  }
  void field(const char* key, std::string&, const char*, const cfg::Choices& = {}) {
    keys.push_back(prefix + key);
  }
  template <class S>
  void section(const char* key, S& sub) {
    const std::string saved = prefix;
    prefix += std::string(key) + ".";
    sub.visit(*this);
    prefix = saved;
  }
};

TEST(PlannerConfig, DeclaresEveryKeyWithItsSectionAndValidatesTheHorizon) {
  PlannerConfig c;
  KeyCollector k;
  c.visit(k);
  auto has = [&](const std::string& key) {
    return std::find(k.keys.begin(), k.keys.end(), key) != k.keys.end();
  };
  EXPECT_TRUE(has("planner"));
  EXPECT_TRUE(has("regions.grid_size_m"));
  EXPECT_TRUE(has("semantic.sectors.count"));
  EXPECT_TRUE(has("global.atsp.max_kicks"));
  EXPECT_TRUE(has("grid.bounds.max_x_m"));
  EXPECT_TRUE(has("safe_distance_m"));
  EXPECT_EQ(c.validate(), "");
  c.regions.lph_half_m = 5.0;  // smaller than the 8 m sensor range
  EXPECT_NE(c.validate().find("lph_half_m"), std::string::npos);
  SaesmConfig s;
  KeyCollector ks;
  s.visit(ks);
  EXPECT_NE(std::find(ks.keys.begin(), ks.keys.end(), "t_back_m"), ks.keys.end());
}

}  // namespace
}  // namespace vantage::planning

namespace vantage::planning {
namespace {

mapping::ObjectSummary crate() {
  mapping::ObjectSummary o;
  o.id = 1;
  o.W_box = Aabb3::fromMinMax(Vec3(1.0, -0.4, 0.0), Vec3(1.8, 0.4, 0.8));
  for (double x = 1.05; x < 1.8; x += 0.1) {
    for (double y = -0.35; y < 0.4; y += 0.1) {
      for (double z = 0.05; z < 0.8; z += 0.1) o.W_voxels.emplace_back(x, y, z);
    }
  }
  o.sectors.assign(8, {});
  return o;
}

TEST(SemanticViewpoints, ScoreIsTheProjectedMaskAreaAndGrowsCloser) {
  PlanningGrid g(smallGrid(), huskyFootprint(), kRes);
  const PanoramaModel pano;
  const SemanticConfig sc;
  const auto o = crate();
  const ObservationScore near = observationScore(o, Vec3(3.0, 0, 0.9), g, pano, sc);
  const ObservationScore far = observationScore(o, Vec3(4.5, 0, 0.9), g, pano, sc);
  EXPECT_GT(near.area_px, far.area_px);
  EXPECT_GT(far.area_px, 0.0);
  EXPECT_EQ(near.occluded_fraction, 0.0);
  EXPECT_EQ(near.incomplete_fraction, 0.0);
}

TEST(SemanticViewpoints, DiscardsOccludedCandidatesAndKeepsTheBestOnTheCentreline) {
  PlanningGrid g(smallGrid(), huskyFootprint(), kRes);
  const PanoramaModel pano;
  SemanticConfig sc;
  const auto o = crate();
  auto usable = [](const Vec2&) { return true; };
  // Sector 0 points to +x; unobstructed, the nearest usable candidate sees the largest mask.
  const auto best = sampleSector(o, 0, 0.9, g, pano, sc, usable);
  ASSERT_TRUE(best);
  // (Within the space narrowed by a cell, where the model counts the view.)
  const SectorConfig inner = innerSectors(sc.sectors, kRes);
  EXPECT_GT(best->p.x(), 1.8 + inner.min_radius_m - 1e-9);
  EXPECT_LT(best->p.x(), 1.8 + inner.min_radius_m + sc.candidate_step_m + 1e-9);
  // A wall between the crate and the first 2 m of the centreline: those views are occluded,
  // and the candidate kept is beyond the wall.
  g.apply(box(Vec3(2.0, -1.5, 0.0), Vec3(2.1, 1.5, 2.0), Occupancy::Occupied));
  const ObservationScore blocked = observationScore(o, Vec3(3.0, 0, 0.9), g, pano, sc);
  EXPECT_GT(blocked.occluded_fraction, 0.9);
  const auto none = sampleSector(o, 0, 0.9, g, pano, sc, usable);
  EXPECT_FALSE(none.has_value());  // every candidate out to r is behind the wall
}

TEST(SemanticViewpoints, SectorMarginIsTheDistanceToTheSpacesNearestEdge) {
  const Aabb3 b = Aabb3::fromMinMax(Vec3(0, 0, 0), Vec3(1, 1, 1));
  SectorConfig s;
  s.count = 8;
  s.radius_m = 2.0;
  s.min_radius_m = 0.5;
  // (2.0, 0.7): 1.0 m off the footprint (0.5 m to the near radius, 1.0 m to the far one), 0.2 m
  // above the 0° ray from the centre (0.5, 0.5), 0.92 m below the 45° one.
  EXPECT_NEAR(sectorMargin(b, Vec2(2.0, 0.7), 0, s), 0.2, 1e-12);
  // (2.3, 1.2): 1.36 m off the corner (1, 1), so 0.64 m to the far radius; 0.78 m from the 0°
  // ray and 0.78 m from the 45° one.
  EXPECT_NEAR(sectorMargin(b, Vec2(2.3, 1.2), 0, s), 2.0 - std::hypot(1.3, 0.2), 1e-12);
  EXPECT_LT(sectorMargin(b, Vec2(2.0, 0.3), 0, s), 0.0);  // in sector 7
  EXPECT_LT(sectorMargin(b, Vec2(1.2, 0.6), 0, s), 0.0);  // too close
  EXPECT_LT(sectorMargin(b, Vec2(3.5, 0.6), 0, s), 0.0);  // too far
}

TEST(SemanticViewpoints, WithAnEdgeMarginTheViewpointStandsThatFarInsideItsSpace) {
  PlanningGrid g(smallGrid(), huskyFootprint(), kRes);
  const PanoramaModel pano;
  SemanticConfig sc;
  const auto o = crate();
  auto usable = [](const Vec2&) { return true; };
  const SectorConfig inner = innerSectors(sc.sectors, kRes);
  const auto nearest = sampleSector(o, 0, 0.9, g, pano, sc, usable);
  ASSERT_TRUE(nearest);
  // The best view is the nearest, a step or less off the too-close ring.
  EXPECT_LT(sectorMargin(o.W_box, nearest->p, 0, inner), sc.candidate_step_m);
  sc.edge_margin_m = 0.3;
  const auto inside = sampleSector(o, 0, 0.9, g, pano, sc, usable);
  ASSERT_TRUE(inside);
  EXPECT_GE(sectorMargin(o.W_box, inside->p, 0, inner), 0.3);
  EXPECT_LT(inside->score_px, nearest->score_px);  // farther away: a smaller mask
  // Where no candidate is that far inside, the best of the rest.
  sc.edge_margin_m = 5.0;
  const auto fallback = sampleSector(o, 0, 0.9, g, pano, sc, usable);
  ASSERT_TRUE(fallback);
  EXPECT_TRUE(fallback->p.isApprox(nearest->p));
}

TEST(SemanticViewpoints, RegistersViewpointsOnTheGridCentres) {
  std::vector<SemanticViewpoint> vps = {
      {1, 0, Vec2(0.12, 0.13), 5.0}, {2, 4, Vec2(0.31, 0.41), 9.0}, {1, 2, Vec2(1.2, 0.1), 1.0}};
  const auto targets = registerOnGrid(vps, 0.5, [](const Vec2&, const auto&) { return true; });
  ASSERT_EQ(targets.size(), 2u);
  EXPECT_EQ(targets[0].p, Vec2(0.25, 0.25));
  EXPECT_EQ(targets[0].members.size(), 2u);
  EXPECT_EQ(targets[1].p, Vec2(1.25, 0.25));
  // An unusable centre falls back to the best member's own position.
  const auto fallback =
      registerOnGrid(vps, 0.5, [](const Vec2& p, const auto&) { return p.x() > 1.0; });
  EXPECT_EQ(fallback[0].p, Vec2(0.31, 0.41));
}

// semantic.link_members: a cell whose centre the roadmap does not link is targeted at its
// best-scoring member that it does link; where it links none, at nothing.
TEST(SemanticViewpoints, ACellTheRoadmapDoesNotLinkIsTargetedAtTheBestMemberItLinks) {
  SemanticTarget t;
  t.p = Vec2(0.25, 0.25);
  t.members = {
      {1, 0, Vec2(0.12, 0.13), 5.0}, {2, 4, Vec2(0.31, 0.41), 9.0}, {3, 1, Vec2(0.40, 0.05), 9.0}};
  std::vector<Vec2> asked;
  const auto links_left = [&](const Vec2& p) {
    asked.push_back(p);
    return p.x() < 0.2;
  };
  EXPECT_EQ(linkedMember(t, links_left), Vec2(0.12, 0.13));
  // Best score first, ties in the members' order, the centre not asked again.
  EXPECT_EQ(asked, (std::vector<Vec2>{Vec2(0.31, 0.41), Vec2(0.40, 0.05), Vec2(0.12, 0.13)}));
  EXPECT_EQ(linkedMember(t, [](const Vec2&) { return true; }), Vec2(0.31, 0.41));
  EXPECT_FALSE(linkedMember(t, [](const Vec2&) { return false; }));
  // A member standing at the centre (the centre was not linked) is not asked either.
  t.members = {{1, 0, Vec2(0.25, 0.25), 5.0}};
  EXPECT_FALSE(linkedMember(t, [](const Vec2&) { return true; }));
}

}  // namespace
}  // namespace vantage::planning
