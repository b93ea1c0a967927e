// The ATSP solver against brute force, Held–Karp and long restarts, and the TSPLIB reader.
#include "core/planning/atsp.h"

#include <gtest/gtest.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "core/planning/rng.h"
#include "core/planning/tsplib.h"

namespace vantage::planning {
namespace {

// Uniform random asymmetric costs in [1, 1000] (integers, like TSPLIB files).
CostMatrix randomMatrix(int n, std::uint64_t seed) {
  Rng rng(seed);
  CostMatrix c(n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) c(a, b) = a == b ? 0.0 : 1.0 + rng.below(1000);
  }
  return c;
}

constexpr double kPi = 3.14159265358979323846;

double turn(double from_rad, double to_rad) {
  return std::abs(std::remainder(to_rad - from_rad, 2 * kPi));
}

// The planner's matrix (§IV-D) on a made-up factory: node 0 is the robot, the others viewpoints
// in 4–9 clusters of 15 m over a 45 × 70 m hall. C_0k is a road-graph travel time (a detour
// factor on the straight line, plus turning from the robot's heading), C_k0 = 0 (the path is
// open) and C_kj = |VP_k − VP_j| / v: asymmetric only through the robot's row and column.
CostMatrix plannerMatrix(int n, std::uint64_t seed) {
  Rng rng(seed);
  const double v_mps = 1.5, w_radps = 1.0;
  const int clusters = 4 + rng.below(6);
  std::vector<double> cx, cy;
  for (int k = 0; k < clusters; ++k) {
    cx.push_back(rng.uniform(0, 45));
    cy.push_back(rng.uniform(0, 70));
  }
  std::vector<double> x = {rng.uniform(0, 45)}, y = {rng.uniform(0, 70)};
  const double yaw = rng.uniform(-kPi, kPi);
  for (int k = 1; k < n; ++k) {
    const int cl = rng.below(clusters);
    x.push_back(cx[static_cast<std::size_t>(cl)] + rng.uniform(-7.5, 7.5));
    y.push_back(cy[static_cast<std::size_t>(cl)] + rng.uniform(-7.5, 7.5));
  }
  CostMatrix c(n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
      const double d = std::hypot(x[ib] - x[ia], y[ib] - y[ia]);
      if (a == b || b == 0) {
        c(a, b) = 0.0;
      } else if (a == 0) {
        c(a, b) = rng.uniform(1.0, 1.6) * d / v_mps +
                  turn(yaw, std::atan2(y[ib] - y[ia], x[ib] - x[ia])) / w_radps;
      } else {
        c(a, b) = d / v_mps;
      }
    }
  }
  return c;
}

// Viewpoints with headings: C_ij = travel time plus turning on the spot at both ends,
// asymmetric everywhere.
CostMatrix headingMatrix(int n, std::uint64_t seed) {
  Rng rng(seed);
  const double v_mps = 1.5, w_radps = 1.0;
  std::vector<double> x, y, h;
  for (int k = 0; k < n; ++k) {
    x.push_back(rng.uniform(0, 45));
    y.push_back(rng.uniform(0, 70));
    h.push_back(rng.uniform(-kPi, kPi));
  }
  CostMatrix c(n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
      const double bearing = std::atan2(y[ib] - y[ia], x[ib] - x[ia]);
      c(a, b) = a == b ? 0.0
                       : std::hypot(x[ib] - x[ia], y[ib] - y[ia]) / v_mps +
                             (turn(h[ia], bearing) + turn(bearing, h[ib])) / w_radps;
    }
  }
  return c;
}

double bruteForceClosed(const CostMatrix& c) {
  std::vector<int> rest(static_cast<std::size_t>(c.size() - 1));
  std::iota(rest.begin(), rest.end(), 1);
  double best = 1e300;
  do {
    std::vector<int> tour = {0};
    tour.insert(tour.end(), rest.begin(), rest.end());
    best = std::min(best, closedTourCost(c, tour));
  } while (std::next_permutation(rest.begin(), rest.end()));
  return best;
}

double bruteForceOpen(const CostMatrix& c) {
  std::vector<int> rest(static_cast<std::size_t>(c.size() - 1));
  std::iota(rest.begin(), rest.end(), 1);
  double best = 1e300;
  do {
    std::vector<int> path = {0};
    path.insert(path.end(), rest.begin(), rest.end());
    best = std::min(best, openPathCost(c, path));
  } while (std::next_permutation(rest.begin(), rest.end()));
  return best;
}

bool isPermutationFrom(const std::vector<int>& tour, int n, int start) {
  if (static_cast<int>(tour.size()) != n || tour.empty() || tour[0] != start) return false;
  std::vector<int> s = tour;
  std::sort(s.begin(), s.end());
  for (int i = 0; i < n; ++i) {
    if (s[static_cast<std::size_t>(i)] != i) return false;
  }
  return true;
}

double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

TEST(Atsp, HeldKarpEqualsBruteForceUpToTenNodes) {
  for (int n = 2; n <= 10; ++n) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const CostMatrix c = randomMatrix(n, seed * 100 + static_cast<std::uint64_t>(n));
      const AtspResult r = solveHeldKarp(c);
      ASSERT_TRUE(isPermutationFrom(r.tour, n, 0));
      EXPECT_TRUE(r.exact);
      EXPECT_DOUBLE_EQ(r.cost, closedTourCost(c, r.tour));
      EXPECT_DOUBLE_EQ(r.cost, bruteForceClosed(c)) << "n=" << n << " seed=" << seed;
    }
  }
}

TEST(Atsp, SolverEqualsBruteForceUpToTenNodes) {
  AtspConfig config;
  for (int n = 1; n <= 10; ++n) {
    const CostMatrix c = randomMatrix(n, 7000 + static_cast<std::uint64_t>(n));
    const AtspResult r = solveClosedTour(c, config);
    ASSERT_TRUE(isPermutationFrom(r.tour, n, 0));
    EXPECT_DOUBLE_EQ(r.cost, n == 1 ? 0.0 : bruteForceClosed(c)) << "n=" << n;
  }
}

// Both with the branch and bound (which mostly proves these optimal) and by local search alone.
TEST(Atsp, HeuristicEqualsHeldKarpUpToThirteenNodes) {
  for (const int bnb_nodes : {AtspConfig{}.bnb_nodes, 0}) {
    AtspConfig config;
    config.bnb_nodes = bnb_nodes;
    for (int n = 4; n <= 13; ++n) {
      for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        const CostMatrix c = randomMatrix(n, seed * 1000 + static_cast<std::uint64_t>(n));
        const AtspResult exact = solveHeldKarp(c);
        const AtspResult heur = solveHeuristic(c, config);
        ASSERT_TRUE(isPermutationFrom(heur.tour, n, 0));
        EXPECT_DOUBLE_EQ(heur.cost, exact.cost)
            << "n=" << n << " seed=" << seed << " bnb_nodes=" << bnb_nodes;
        if (bnb_nodes == 0) {
          EXPECT_FALSE(heur.exact);
        }
      }
    }
    // Geometric costs, where the assignment bound is loose.
    for (int n = 8; n <= 13; ++n) {
      const CostMatrix c = headingMatrix(n, 900 + static_cast<std::uint64_t>(n));
      EXPECT_NEAR(solveHeuristic(c, config).cost, solveHeldKarp(c).cost, 1e-9) << "n=" << n;
      const CostMatrix p = plannerMatrix(n, 900 + static_cast<std::uint64_t>(n));
      AtspConfig heuristic = config;
      heuristic.exact_max_nodes = 3;
      EXPECT_NEAR(solveOpenPath(p, heuristic).cost, solveOpenPath(p, AtspConfig{}).cost, 1e-9)
          << "n=" << n;
    }
  }
}

TEST(Atsp, BranchAndBoundProvesUnstructuredInstancesOptimal) {
  const CostMatrix c = randomMatrix(50, 77);
  const AtspResult r = solveHeuristic(c, AtspConfig{});
  ASSERT_TRUE(isPermutationFrom(r.tour, 50, 0));
  EXPECT_TRUE(r.exact);
  EXPECT_EQ(r.kicks, 0);
  AtspConfig local_only;
  local_only.bnb_nodes = 0;
  local_only.max_kicks = 20'000;
  EXPECT_LE(r.cost, solveHeuristic(c, local_only).cost);
}

TEST(Atsp, ToursStartAtTheRequestedNode) {
  const CostMatrix c = randomMatrix(20, 5);
  AtspConfig config;
  const AtspResult r = solveClosedTour(c, config, 7);
  EXPECT_TRUE(isPermutationFrom(r.tour, 20, 7));
  const AtspResult hk = solveHeldKarp(randomMatrix(9, 5), 4);
  EXPECT_TRUE(isPermutationFrom(hk.tour, 9, 4));
}

TEST(Atsp, OpenPathEqualsBruteForceAndIgnoresTheReturnEdge) {
  AtspConfig config;
  for (int n = 2; n <= 9; ++n) {
    const CostMatrix c = randomMatrix(n, 300 + static_cast<std::uint64_t>(n));
    const AtspResult r = solveOpenPath(c, config);
    ASSERT_TRUE(isPermutationFrom(r.tour, n, 0));
    EXPECT_DOUBLE_EQ(r.cost, openPathCost(c, r.tour));
    EXPECT_DOUBLE_EQ(r.cost, bruteForceOpen(c)) << "n=" << n;
  }
  // Above the exact size the heuristic path is used; it must still be a valid open path and
  // no worse than nearest neighbour from the start.
  const CostMatrix big = randomMatrix(30, 11);
  const AtspResult r = solveOpenPath(big, config);
  ASSERT_TRUE(isPermutationFrom(r.tour, 30, 0));
  EXPECT_DOUBLE_EQ(r.cost, openPathCost(big, r.tour));
}

TEST(Atsp, SameSeedGivesTheSameTour) {
  const CostMatrix c = headingMatrix(60, 42);
  AtspConfig config;
  config.max_kicks = 500;
  const AtspResult a = solveHeuristic(c, config);
  const AtspResult b = solveHeuristic(c, config);
  EXPECT_EQ(a.tour, b.tour);
  EXPECT_EQ(a.kicks, 500);
  EXPECT_FALSE(a.exact);
}

TEST(Atsp, StopPredicateEndsTheSearch) {
  const CostMatrix c = randomMatrix(40, 3);
  AtspConfig config;
  config.max_kicks = 1'000'000;
  config.bnb_nodes = 0;
  int polls = 0;
  const AtspResult r = solveHeuristic(c, config, 0, [&] { return ++polls > 25; });
  EXPECT_EQ(r.kicks, 25);
  EXPECT_TRUE(isPermutationFrom(r.tour, 40, 0));
}

TEST(Atsp, StopPredicateEndsTheBranchAndBound) {
  const CostMatrix c = headingMatrix(40, 3);
  AtspConfig config;
  config.bnb_nodes = 1'000'000;
  int polls = 0;
  const AtspResult r = solveHeuristic(c, config, 0, [&] { return ++polls > 5; });
  EXPECT_EQ(polls, 7);  // the 6th ends the branch and bound, the 7th the local search
  EXPECT_EQ(r.kicks, 0);
  EXPECT_FALSE(r.exact);
  EXPECT_TRUE(isPermutationFrom(r.tour, 40, 0));
}

// Acceptance (issue 6): 50-node instances within 1 % of the best of 100 long restarts, in at
// most 10 ms of thread CPU time (other processes on the machine do not count).
struct Family {
  const char* name;
  CostMatrix (*make)(int, std::uint64_t);
  bool open_path;  // solved as the planner does, else as a closed tour
};
const Family kFamilies[] = {{"random", randomMatrix, false},
                            {"planner", plannerMatrix, true},
                            {"heading", headingMatrix, false}};

AtspResult solveAs(const Family& f, const CostMatrix& c, const AtspConfig& config,
                   const std::function<bool()>& stop = {}) {
  return f.open_path ? solveOpenPath(c, config, 0, stop) : solveClosedTour(c, config, 0, stop);
}

// Best of 100 restarts of 2500 kicks each, by local search alone; the branch and bound's own
// optimum where it proves one (it does for the random family, in far less time).
double reference(const Family& f, const CostMatrix& c) {
  AtspConfig proof;
  proof.bnb_nodes = 100'000;
  proof.max_kicks = 0;
  const AtspResult proven = solveAs(f, c, proof);
  if (proven.exact) return proven.cost;
  double best = proven.cost;
  for (std::uint64_t restart = 0; restart < 100; ++restart) {
    AtspConfig long_run;
    long_run.seed = 1000 + restart;
    long_run.max_kicks = 2500;
    long_run.bnb_nodes = 0;
    best = std::min(best, solveAs(f, c, long_run).cost);
  }
  return best;
}

struct Gap {
  double pct;  // above the reference
  double ms;   // thread CPU time of the solve
};

// The planner's defaults with a stop predicate at 8.5 ms on top (the last kick and a busy
// machine's jitter fit in the rest of the 10 ms), so that a machine slower than this one trades
// quality for time rather than the other way round. The clock is read at every 8th poll only:
// reading the thread CPU clock is a system call, about 1 µs.
//
// The time is then measured on that same work, replayed: the stop fires at the same poll, which
// gives the same tour (checked), and the best of three replays counts. On a virtual machine the
// thread CPU clock also counts time the host took the core away (once 2.8 ms in one solve in
// CI, with 8 kicks of about 7 µs between two readings), which one sample cannot tell from work.
Gap solveTimed(const Family& f, const CostMatrix& c, double ref) {
  const AtspConfig config;
  int polls = 0;
  int fired_at = std::numeric_limits<int>::max();
  const double t0 = threadCpuMs();
  const AtspResult r = solveAs(f, c, config, [&] {
    if (++polls % 8 != 0 || threadCpuMs() - t0 <= 8.5) return false;
    fired_at = polls;
    return true;
  });
  EXPECT_TRUE(isPermutationFrom(r.tour, c.size(), 0));
  double ms = std::numeric_limits<double>::infinity();
  for (int replay = 0; replay < 3; ++replay) {
    int replay_polls = 0;
    const double start = threadCpuMs();
    const AtspResult again = solveAs(f, c, config, [&] {
      if (++replay_polls % 8 != 0) return false;
      (void)threadCpuMs();  // the same clock readings as the timed solve
      return replay_polls >= fired_at;
    });
    ms = std::min(ms, threadCpuMs() - start);
    EXPECT_EQ(again.tour, r.tour) << "the replay did different work";
  }
  return {(r.cost / ref - 1.0) * 100.0, ms};
}

TEST(Atsp, FiftyNodesWithinOnePercentOfLongRestartsInTenMs) {
  for (const Family& f : kFamilies) {
    const std::string name = f.name;
    const std::uint64_t instances = name == "random" ? 20 : name == "planner" ? 7 : 3;
    for (std::uint64_t instance = 1; instance <= instances; ++instance) {
      const CostMatrix c = f.make(50, 50'000 + instance);
      const Gap g = solveTimed(f, c, reference(f, c));
      EXPECT_LE(g.pct, 1.0) << f.name << " instance " << instance;
      EXPECT_LE(g.ms, 10.0) << f.name << " instance " << instance;
    }
  }
}

// The sweep behind the acceptance, too slow for every run (about 3 s per geometric instance):
//   build/bin/test_core --gtest_also_run_disabled_tests --gtest_filter='*Sweep*'
TEST(Atsp, DISABLED_SweepOfAHundredInstancesPerFamily) {
  for (const Family& f : kFamilies) {
    double worst = -1e9, sum = 0.0;
    std::vector<double> ms;
    for (std::uint64_t instance = 1; instance <= 100; ++instance) {
      const CostMatrix c = f.make(50, 50'000 + instance);
      const Gap g = solveTimed(f, c, reference(f, c));
      worst = std::max(worst, g.pct);
      sum += g.pct;
      ms.push_back(g.ms);
      EXPECT_LE(g.pct, 1.0) << f.name << " instance " << instance;
      EXPECT_LE(g.ms, 10.0) << f.name << " instance " << instance;
    }
    std::sort(ms.begin(), ms.end());
    std::printf("%s: gap worst %.3f %% mean %.3f %%, ms p50 %.2f max %.2f\n", f.name, worst,
                sum / 100.0, ms[50], ms.back());
  }
}

TEST(Tsplib, ReadsAWrappedFullMatrixAndIgnoresTheDiagonalMarker) {
  std::istringstream in(
      "NAME: tiny\nTYPE: ATSP\nCOMMENT: made up\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
      "EDGE_WEIGHT_FORMAT: FULL_MATRIX\nEDGE_WEIGHT_SECTION\n9999 1 2 3\n9999 4\n5 6 9999\nEOF\n");
  const TsplibParse p = parseTsplibAtsp(in);
  ASSERT_TRUE(p.problem) << p.error;
  EXPECT_EQ(p.problem->name, "tiny");
  const CostMatrix& c = p.problem->costs;
  ASSERT_EQ(c.size(), 3);
  EXPECT_EQ(c(0, 1), 1);
  EXPECT_EQ(c(0, 2), 2);
  EXPECT_EQ(c(1, 0), 3);
  EXPECT_EQ(c(1, 2), 4);
  EXPECT_EQ(c(2, 0), 5);
  EXPECT_EQ(c(2, 1), 6);
  EXPECT_EQ(c(1, 1), 0);
  EXPECT_EQ(solveClosedTour(c, AtspConfig{}).cost, 1 + 4 + 5);
}

TEST(Tsplib, SolvesTheToolsSampleFile) {
  std::ifstream in(std::string(VANTAGE_SOURCE_DIR) + "/tools/atsp/testdata/tiny5.atsp");
  ASSERT_TRUE(in) << "tools/atsp/testdata/tiny5.atsp is missing";
  const TsplibParse p = parseTsplibAtsp(in);
  ASSERT_TRUE(p.problem) << p.error;
  const AtspResult r = solveClosedTour(p.problem->costs, AtspConfig{});
  EXPECT_EQ(r.cost, 9.0);
  EXPECT_EQ(r.tour, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(Tsplib, RejectsAShortWeightSectionNamingTheLine) {
  std::istringstream in(
      "TYPE: ATSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n"
      "EDGE_WEIGHT_SECTION\n0 1 2\n3 0 4\nEOF\n");
  const TsplibParse p = parseTsplibAtsp(in);
  EXPECT_FALSE(p.problem);
  EXPECT_NE(p.error.find("line 8"), std::string::npos) << p.error;
  EXPECT_NE(p.error.find("6 of 9"), std::string::npos) << p.error;
}

TEST(Tsplib, RejectsOtherWeightFormats) {
  std::istringstream in(
      "TYPE: ATSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: UPPER_ROW\n"
      "EDGE_WEIGHT_SECTION\n1 2 3\nEOF\n");
  const TsplibParse p = parseTsplibAtsp(in);
  EXPECT_FALSE(p.problem);
  EXPECT_NE(p.error.find("FULL_MATRIX"), std::string::npos) << p.error;
}

TEST(Tsplib, RejectsANonNumber) {
  std::istringstream in(
      "TYPE: ATSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n"
      "EDGE_WEIGHT_SECTION\n0 x\n1 0\nEOF\n");
  const TsplibParse p = parseTsplibAtsp(in);
  EXPECT_FALSE(p.problem);
  EXPECT_NE(p.error.find("line 6"), std::string::npos) << p.error;
  EXPECT_NE(p.error.find("'x'"), std::string::npos) << p.error;
}

}  // namespace
}  // namespace vantage::planning
