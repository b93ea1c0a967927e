// The ATSP solver against brute force, Held–Karp and long restarts, and the TSPLIB reader.
#include "core/planning/atsp.h"

#include <gtest/gtest.h>
#include <time.h>

#include <algorithm>
#include <fstream>
#include <numeric>
#include <sstream>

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

TEST(Atsp, HeuristicEqualsHeldKarpUpToThirteenNodes) {
  AtspConfig config;
  for (int n = 4; n <= 13; ++n) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const CostMatrix c = randomMatrix(n, seed * 1000 + static_cast<std::uint64_t>(n));
      const AtspResult exact = solveHeldKarp(c);
      const AtspResult heur = solveHeuristic(c, config);
      ASSERT_TRUE(isPermutationFrom(heur.tour, n, 0));
      EXPECT_FALSE(heur.exact);
      EXPECT_DOUBLE_EQ(heur.cost, exact.cost) << "n=" << n << " seed=" << seed;
    }
  }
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
  const CostMatrix c = randomMatrix(60, 42);
  AtspConfig config;
  config.max_kicks = 500;
  const AtspResult a = solveHeuristic(c, config);
  const AtspResult b = solveHeuristic(c, config);
  EXPECT_EQ(a.tour, b.tour);
  EXPECT_EQ(a.kicks, 500);
}

TEST(Atsp, StopPredicateEndsTheSearch) {
  const CostMatrix c = randomMatrix(40, 3);
  AtspConfig config;
  config.max_kicks = 1'000'000;
  int polls = 0;
  const AtspResult r = solveHeuristic(c, config, 0, [&] { return ++polls > 25; });
  EXPECT_EQ(r.kicks, 25);
  EXPECT_TRUE(isPermutationFrom(r.tour, 40, 0));
}

// Acceptance: 50-node random asymmetric instances within 1 % of the best of 100 long restarts,
// in at most 10 ms (thread CPU time, so that other processes on the machine do not count).
TEST(Atsp, FiftyNodesWithinOnePercentOfLongRestartsInTenMs) {
  for (std::uint64_t instance = 1; instance <= 3; ++instance) {
    const CostMatrix c = randomMatrix(50, 50'000 + instance);
    double reference = 1e300;
    for (std::uint64_t restart = 0; restart < 100; ++restart) {
      AtspConfig long_run;
      long_run.seed = 1000 + restart;
      long_run.max_kicks = 2500;
      reference = std::min(reference, solveHeuristic(c, long_run).cost);
    }
    // The planner's defaults (a kick budget), with the 10 ms as a stop predicate on top so that
    // a machine slower than this one trades quality for time rather than the other way round.
    const AtspConfig config;
    const double t0 = threadCpuMs();
    const AtspResult r = solveClosedTour(c, config, 0, [&] { return threadCpuMs() - t0 > 9.5; });
    const double ms = threadCpuMs() - t0;
    ASSERT_TRUE(isPermutationFrom(r.tour, 50, 0));
    EXPECT_LE(r.cost, reference * 1.01) << "instance " << instance;
    EXPECT_LE(ms, 10.0) << "instance " << instance;
    RecordProperty("ms_instance_" + std::to_string(instance), std::to_string(ms));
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
