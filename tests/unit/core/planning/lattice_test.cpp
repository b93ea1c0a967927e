// The (x, y, heading) lattice for the last metres into tight places: paths that keep the body box
// clear at every state, driven in straight and backed out, turned only where the box fits, and
// stepped sideways only by a base that can.
#include "core/planning/lattice.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "tests/unit/core/planning/cell_box.h"

namespace vantage::planning {
namespace {

constexpr double kRes = 0.1;

void setBox(PlanningGrid& g, const Vec3& lo, const Vec3& hi, Occupancy s) {
  test::setBox(g, lo, hi, s, kRes);
}

// An open room x, y in [-5, 5], floor and free air up to 2 m.
PlanningGrid room() {
  GridConfig c;
  c.bounds = BoundsConfig{-6, -6, -0.5, 6, 6, 3.0};
  PlanningGrid g(c, GridFootprint{0.7, 0.4, 0.68, 0.1}, kRes);
  setBox(g, Vec3(-5, -5, 0.1), Vec3(5, 5, 2.0), Occupancy::Free);
  setBox(g, Vec3(-5, -5, 0.0), Vec3(5, 5, 0.1), Occupancy::Occupied);
  return g;
}

void wall(PlanningGrid& g, double x0, double y0, double x1, double y1) {
  setBox(g, Vec3(x0, y0, 0.1), Vec3(x1, y1, 1.0), Occupancy::Occupied);
}

LatticeBody huskyBody() {
  LatticeBody b;
  b.half_length_m = 0.6;  // 1.0 m × 0.6 m and 0.1 m all round
  b.half_width_m = 0.4;
  b.speed_mps = 0.5;
  b.turn_rate_radps = 0.5;
  return b;
}

// Every state along the path (its points and the turns between its steps) keeps the body box
// clear, and a body that cannot step sideways only ever moves along its heading.
void expectDrivable(Lattice& lat, const LatticePath& path, bool sideways) {
  Vec2 from = path.start;
  for (const LatticeStep& s : path.steps) {
    const Vec2 d = s.p - from;
    const Vec2 h(std::cos(s.yaw), std::sin(s.yaw));
    if (!sideways && d.norm() > 1e-9) {
      EXPECT_NEAR(std::abs(d.normalized().dot(h)), 1.0, 1e-9) << "a step off its heading";
    }
    const int k = Lattice::nearestHeading(s.yaw);
    for (int n = 0; n <= 20; ++n) {
      const auto c = lat.cellOf(from + d * (n / 20.0));
      ASSERT_TRUE(c.has_value());
      EXPECT_TRUE(lat.free((*c)[0], (*c)[1], k))
          << "body box blocked at " << (from + d * (n / 20.0)).transpose();
    }
    from = s.p;
  }
}

TEST(Lattice, HeadingsAreGridDirectionsOverHalfATurn) {
  EXPECT_NEAR(Lattice::headingAngle(0), 0.0, 1e-12);
  EXPECT_NEAR(Lattice::headingAngle(4), kPi / 4, 1e-12);
  EXPECT_NEAR(Lattice::headingAngle(8), kPi / 2, 1e-12);
  for (int k = 1; k < Lattice::kHeadings; ++k) {
    const double gap = Lattice::headingAngle(k) - Lattice::headingAngle(k - 1);
    EXPECT_GT(gap, 0.0);
    EXPECT_LT(gap, 18.5 * kPi / 180.0);
  }
  EXPECT_EQ(Lattice::nearestHeading(kPi), 0);  // the box is the same turned by 180°
  EXPECT_EQ(Lattice::nearestHeading(-kPi / 2), 8);
}

TEST(Lattice, DrivesStraightIntoAGapNarrowerThanItsTurningCircleAndTurnsOutside) {
  PlanningGrid g = room();
  // A dead-end gap x 0..3, 1.0 m clear between its walls (body 0.8 m with its margins).
  wall(g, 0, 0.5, 3, 0.6);
  wall(g, 0, -0.6, 3, -0.5);
  wall(g, 3, -0.6, 3.1, 0.6);
  const Vec2 start(-2.0, 0.0);
  Lattice lat(g, huskyBody(), Vec2(-4, -3), Vec2(4, 3), start);
  const int goals = lat.solve([](const Vec2& p) { return p.x() >= 1.8 && std::abs(p.y()) < 0.5; });
  EXPECT_GT(goals, 0);
  // Facing +y, it turns in the open and drives in along x.
  const auto path = lat.pathFrom(start, kPi / 2, true);
  ASSERT_TRUE(path.has_value());
  expectDrivable(lat, *path, false);
  EXPECT_GE(path->steps.back().p.x(), 1.8 - 1e-9);
  for (const LatticeStep& s : path->steps) {
    if (s.p.x() > 0.0) {
      EXPECT_NEAR(std::sin(s.yaw), 0.0, 1e-9) << "turned inside the gap";
    }
  }
  // In the gap the body cannot turn: at 45° it does not fit.
  const auto c = lat.cellOf(Vec2(1.5, 0.0));
  ASSERT_TRUE(c.has_value());
  EXPECT_TRUE(lat.free((*c)[0], (*c)[1], 0));
  EXPECT_FALSE(lat.free((*c)[0], (*c)[1], 4));
}

// With a clearance cost a path keeps off a wall where the room allows; without one it runs as
// close as the body box fits.
TEST(Lattice, AClearanceCostKeepsThePathOffAWallWhereThereIsRoom) {
  PlanningGrid g = room();
  wall(g, -3, 0.5, 3, 0.6);  // a wall along the robot's way, 0.1 m beside its box at y = 0
  const Vec2 start(-3.5, 0.0);
  // The largest y of the path's points with x in [-2.5, 2.5] (its steps sampled every 5 cm).
  auto nearestToTheWall = [&](const LatticePath& path) {
    double y_max = -std::numeric_limits<double>::infinity();
    Vec2 from = path.start;
    for (const LatticeStep& st : path.steps) {
      for (int n = 0; n <= 200; ++n) {
        const Vec2 q = from + (st.p - from) * (n / 200.0);
        if (std::abs(q.x()) <= 2.5) y_max = std::max(y_max, q.y());
      }
      from = st.p;
    }
    return y_max;
  };
  for (const double cost : {0.0, 1.0}) {
    LatticeBody body = huskyBody();
    body.clearance_m = 0.1;
    body.clearance_cost = cost;
    Lattice lat(g, body, Vec2(-4.5, -2), Vec2(4.5, 2), start);
    lat.solve([](const Vec2& p) { return p.x() >= 3.8; });
    const auto path = lat.pathFrom(start, 0.0, false);
    ASSERT_TRUE(path.has_value()) << "cost " << cost;
    expectDrivable(lat, *path, false);
    if (cost == 0.0) {
      EXPECT_NEAR(nearestToTheWall(*path), 0.0, 1e-9) << "straight on along y = 0";
    } else {
      // The grown box (0.5 m across its half width) keeps off the wall's cells at y 0.5.
      EXPECT_LE(nearestToTheWall(*path), -0.1 + 1e-9);
    }
  }
}

TEST(Lattice, BacksOutOfAGapToReachAPlaceBehindIt) {
  PlanningGrid g = room();
  // A corridor x -3..3, 1.0 m clear, open at both ends; the robot stands in it facing +x, and
  // the goal is behind it beyond the corridor's -x end. It cannot turn in the corridor.
  wall(g, -3, 0.5, 3, 0.6);
  wall(g, -3, -0.6, 3, -0.5);
  const Vec2 start(1.0, 0.0);
  Lattice lat(g, huskyBody(), Vec2(-4.5, -2), Vec2(4.5, 2), start);
  lat.solve([](const Vec2& p) { return p.x() <= -3.8; });
  const auto path = lat.pathFrom(start, 0.0, false);
  ASSERT_TRUE(path.has_value());
  expectDrivable(lat, *path, false);
  ASSERT_FALSE(path->steps.empty());
  // Its first step backs it along its heading (yaw 0, moving towards -x): no turn first.
  const LatticeStep& first = path->steps.front();
  EXPECT_NEAR(std::sin(first.yaw), 0.0, 1e-9);
  EXPECT_LT(first.p.x(), start.x() - 3.0);
  EXPECT_LE(path->steps.back().p.x(), -3.8 + 1e-9);
}

TEST(Lattice, FindsNoPathIntoASealedPocketOrFromABlockedStart) {
  PlanningGrid g = room();
  wall(g, 1, -1, 3, -0.9);  // a closed box x 1..3, y -1..1
  wall(g, 1, 0.9, 3, 1);
  wall(g, 1, -1, 1.1, 1);
  wall(g, 2.9, -1, 3, 1);
  const Vec2 start(-2.0, 0.0);
  Lattice lat(g, huskyBody(), Vec2(-4, -3), Vec2(4, 3), start);
  const int goals = lat.solve([](const Vec2& p) { return (p - Vec2(2.0, 0.0)).norm() < 0.2; });
  EXPECT_GT(goals, 0);  // the goal's own cells are free inside the box …
  EXPECT_FALSE(lat.pathFrom(start, 0.0, true).has_value());  // … but nothing leads there
  // A start whose body box meets a wall has no path either.
  Lattice lat2(g, huskyBody(), Vec2(-4, -3), Vec2(4, 3), Vec2(0.6, 0.0));
  lat2.solve([](const Vec2& p) { return p.x() < -3.0; });
  EXPECT_FALSE(lat2.pathFrom(Vec2(0.6, 0.0), 0.0, false).has_value());
  // misfitAt says which: the sealed pocket's start has room, the second start's box meets the
  // pocket's west wall, and a place off the window is off it.
  const auto at = lat.misfitAt(start, 0.0);
  ASSERT_TRUE(at.has_value());
  EXPECT_EQ(at->fits, 1);
  const auto at2 = lat2.misfitAt(Vec2(0.6, 0.0), 0.0);
  ASSERT_TRUE(at2.has_value());
  EXPECT_EQ(at2->fits, 0);
  EXPECT_GT(at2->occupied, 0);
  EXPECT_EQ(at2->blocked + at2->unknown, 0);
  EXPECT_NEAR(at2->yaw, 0.0, 1e-12);
  EXPECT_FALSE(lat.misfitAt(Vec2(10.0, 0.0), 0.0).has_value());
}

TEST(Lattice, StepsSidewaysIntoANicheOnlyABaseThatCanStepSidewaysReaches) {
  PlanningGrid g = room();
  // A wall along y = 0 with a niche x -0.8..0.8, 0.8 m deep, open towards -y. A Spot-sized body
  // (1.1 × 0.5 m and 0.1 m all round) fits in it lengthwise along x, but cannot turn there nor
  // drive in along x.
  wall(g, -5, 0.0, -0.8, 0.1);
  wall(g, 0.8, 0.0, 5, 0.1);
  wall(g, -0.9, 0.1, -0.8, 1.0);
  wall(g, 0.8, 0.1, 0.9, 1.0);
  wall(g, -0.9, 0.9, 0.9, 1.0);
  LatticeBody spot;
  spot.half_length_m = 0.65;
  spot.half_width_m = 0.35;
  spot.speed_mps = 0.7;
  spot.turn_rate_radps = 0.4;
  const Vec2 start(0.0, -2.0);
  auto goal = [](const Vec2& p) { return p.y() >= 0.45 && std::abs(p.x()) < 0.3; };
  {
    Lattice lat(g, spot, Vec2(-3, -3), Vec2(3, 1.5), start);
    EXPECT_GT(lat.solve(goal), 0);
    EXPECT_FALSE(lat.pathFrom(start, 0.0, true).has_value());
  }
  spot.sideways = true;
  spot.lateral_speed_mps = 0.5;
  Lattice lat(g, spot, Vec2(-3, -3), Vec2(3, 1.5), start);
  lat.solve(goal);
  const auto path = lat.pathFrom(start, 0.0, true);
  ASSERT_TRUE(path.has_value());
  expectDrivable(lat, *path, true);
  const LatticeStep& last = path->steps.back();
  EXPECT_GE(last.p.y(), 0.45 - 1e-9);
  EXPECT_NEAR(std::sin(last.yaw), 0.0, 1e-9);  // lengthwise along the niche, stepping in across
}

TEST(Lattice, SeededGoalsLeadOnToABetterGoalWhereItIsWorthTheWayAndStopAtAPlainOne) {
  PlanningGrid g = room();
  const Vec2 start(-3.0, 0.0);
  // Goals along x >= 0, each seeded with what it falls short of x = 2 (4 s per metre): a
  // metre of driving costs 2 s, so the path goes on to the best goal.
  {
    Lattice lat(g, huskyBody(), Vec2(-4, -2), Vec2(4, 2), start);
    const int goals = lat.solve([](const Vec2& p) {
      return p.x() < -1e-9 ? std::numeric_limits<double>::infinity()
                           : 4.0 * std::max(0.0, 2.0 - p.x());
    });
    EXPECT_GT(goals, 0);
    const auto path = lat.pathFrom(start, 0.0, false);
    ASSERT_TRUE(path.has_value());
    expectDrivable(lat, *path, false);
    EXPECT_NEAR(path->steps.back().p.x(), 2.0, 0.051);
    EXPECT_NEAR(path->cost_s, 5.0 / 0.5, 0.11);  // driven all the way, nothing short
  }
  // Worth 1 s per metre (less than the way): it stops at the first goal.
  {
    Lattice lat(g, huskyBody(), Vec2(-4, -2), Vec2(4, 2), start);
    lat.solve(
        [](const Vec2& p) { return p.x() < -1e-9 ? -1.0 : 1.0 * std::max(0.0, 2.0 - p.x()); });
    const auto path = lat.pathFrom(start, 0.0, false);
    ASSERT_TRUE(path.has_value());
    EXPECT_NEAR(path->steps.back().p.x(), 0.0, 0.051);
    EXPECT_NEAR(path->cost_s, 3.0 / 0.5 + 2.0, 0.11);  // the way there and its seed
  }
}

TEST(Lattice, ATurnIsRefusedWhereABoxCornerSweepsAColumnBetweenTwoHeadings) {
  PlanningGrid g = room();
  // Spot's box with the lattice's margin (1.2 × 0.6 m): turning from heading 2 (26.6°) to 3
  // (33.7°) its corner sweeps the column centred 0.729 m ahead and 0.003 m to the right of it,
  // which neither end box meets (a construction-site refusal, seed 2).
  LatticeBody spot;
  spot.half_length_m = 0.6;
  spot.half_width_m = 0.3;
  spot.sideways = true;
  spot.lateral_speed_mps = 0.5;
  const Vec2 v(0.121, 0.053);
  wall(g, 0.8, 0.0, 0.9, 0.1);  // the column centred (0.85, 0.05)
  Lattice lat(g, spot, Vec2(-2, -2), Vec2(2, 2), v);
  const auto c = lat.cellOf(v);
  ASSERT_TRUE(c.has_value());
  const int i = (*c)[0], j = (*c)[1];
  EXPECT_TRUE(lat.free(i, j, 2));
  EXPECT_TRUE(lat.free(i, j, 3));
  EXPECT_FALSE(lat.turnFree(i, j, 2, 3));
  EXPECT_FALSE(lat.turnFree(i, j, 3, 2));  // the same sweep backwards
  EXPECT_TRUE(lat.turnFree(i, j, 0, 1));   // nowhere near it
  EXPECT_TRUE(lat.turnFree(i, j, 0, 15));  // and on round through 180°
  // So no path from there at heading 2 turns on to heading 3 on the spot.
  lat.solve([&](const Vec2& p) { return (p - v).norm() > 1.5; });
  const auto path = lat.pathFrom(v, Lattice::headingAngle(2), false);
  ASSERT_TRUE(path.has_value());
  expectDrivable(lat, *path, true);
  EXPECT_NE(Lattice::nearestHeading(path->steps.front().yaw), 3);
}

TEST(Lattice, ColumnsBlockedFromOutsideTheMapKeepTheBoxAwayFromThem) {
  PlanningGrid g = room();
  const Vec2 start(0.0, 0.0);
  Lattice lat(g, huskyBody(), Vec2(-3, -3), Vec2(3, 3), start);
  // The map says free all round; an object model's thin brace stands 0.75 m ahead.
  const Vec2 at(0.75, 0.05);
  const auto brace = g.columnOf(at);
  lat.block({brace});
  const auto c = lat.cellOf(start);
  ASSERT_TRUE(c.has_value());
  EXPECT_FALSE(lat.free((*c)[0] + 2, (*c)[1], 0));  // 0.2 m on: the box with its margin meets it
  EXPECT_TRUE(lat.free((*c)[0] - 1, (*c)[1], 0));
  // The way to a goal beyond it goes round.
  lat.solve([](const Vec2& p) { return p.x() > 2.0 && std::abs(p.y()) < 0.1; });
  const auto path = lat.pathFrom(start, 0.0, true);
  ASSERT_TRUE(path.has_value());
  Vec2 from = path->start;
  for (const LatticeStep& st : path->steps) {
    for (int n = 0; n <= 20; ++n) {
      const Vec2 q = from + (st.p - from) * (n / 20.0);
      const Vec2 d = at - q;
      const Vec2 h(std::cos(st.yaw), std::sin(st.yaw));
      const double along = std::abs(d.dot(h)), across = std::abs(h.x() * d.y() - h.y() * d.x());
      EXPECT_FALSE(along <= 0.6 && across <= 0.4) << "the box holds the brace at " << q.transpose();
    }
    from = st.p;
  }
}

// Where the body stands at no goal point, misfit() says what the nearest fit meets: the map's
// occupied columns, columns not known free, or columns block() added (the sweep's skipped
// sectors name it).
TEST(Lattice, SaysWhatKeepsTheBodyFromEveryGoal) {
  auto near = [](const Vec2& c) { return [c](const Vec2& p) { return (p - c).norm() < 0.15; }; };
  {
    PlanningGrid g = room();
    const Vec2 start(-2.0, 0.0);
    Lattice lat(g, huskyBody(), Vec2(-4, -3), Vec2(4, 3), start);
    ASSERT_GT(lat.solve(near(Vec2(2.0, 0.0))), 0);
    EXPECT_GT(lat.misfit().fits, 0);  // the open room: it stands there
  }
  {
    // A corridor 0.7 m wide along x; the box with its margin is 0.8 m across.
    PlanningGrid g = room();
    wall(g, 1, 0.35, 3, 0.45);
    wall(g, 1, -0.45, 3, -0.35);
    Lattice lat(g, huskyBody(), Vec2(-4, -3), Vec2(4, 3), Vec2(-2.0, 0.0));
    ASSERT_GT(lat.solve(near(Vec2(2.0, 0.0))), 0);
    const Lattice::Misfit f = lat.misfit();
    EXPECT_EQ(f.fits, 0);
    EXPECT_GT(f.occupied, 0);
    EXPECT_EQ(f.unknown, 0);
    EXPECT_EQ(f.blocked, 0);
    EXPECT_LT((f.p - Vec2(2.0, 0.0)).norm(), 0.2);
  }
  {
    // The map unknown on one side, and a column blocked from outside it on the other.
    PlanningGrid g = room();
    setBox(g, Vec3(1.5, 0.2, 0.1), Vec3(2.5, 0.5, 2.0), Occupancy::Unknown);
    Lattice lat(g, huskyBody(), Vec2(-4, -3), Vec2(4, 3), Vec2(-2.0, 0.0));
    lat.block({g.columnOf(Vec2(2.05, -0.25))});
    ASSERT_GT(lat.solve(near(Vec2(2.0, 0.0))), 0);
    const Lattice::Misfit f = lat.misfit();
    EXPECT_EQ(f.fits, 0);
    EXPECT_EQ(f.occupied, 0);
    EXPECT_GT(f.unknown + f.blocked, 0);
  }
}

}  // namespace
}  // namespace vantage::planning
