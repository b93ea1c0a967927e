// Our asymmetric travelling-salesman solver (§IV-D): the global planner orders the viewpoints
// of the active regions with it, and vantage-atsp runs it on TSPLIB files.
//
// Exact Held–Karp dynamic programming up to `exact_max_nodes` nodes; above, a truncated branch
// and bound on the assignment relaxation (it proves the optimum quickly when costs are
// unstructured, and its patched tours are good starts otherwise), then nearest-neighbour starts
// improved by iterated local search: Or-opt segment moves and segment insertion, and the
// orientation-keeping 3-opt move (segment exchange, "or3opt"), restarted from random kicks that
// reorder segments or, now and then, reverse a stretch (every changed edge is recosted, so
// asymmetric costs stay exact). Core reads no clock: the caller bounds the search by a kick and
// a node count and may inject a stop predicate.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/common/config_fields.h"

namespace vantage::planning {

// A dense n × n cost matrix, row = from, column = to. The diagonal is never read.
class CostMatrix {
 public:
  CostMatrix() = default;
  explicit CostMatrix(int n, double fill = 0.0)
      : n_(n), c_(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), fill) {}

  int size() const { return n_; }
  double operator()(int from, int to) const { return c_[index(from, to)]; }
  double& operator()(int from, int to) { return c_[index(from, to)]; }
  const double* row(int from) const { return &c_[index(from, 0)]; }

 private:
  std::size_t index(int from, int to) const {
    return static_cast<std::size_t>(from) * static_cast<std::size_t>(n_) +
           static_cast<std::size_t>(to);
  }
  int n_ = 0;
  std::vector<double> c_;
};

struct AtspConfig {
  int exact_max_nodes = 13;        // Held–Karp up to this many nodes (2^(n-1)·(n-1) states)
  int max_kicks = 2000;            // iterated-local-search perturbations above that, in total
  int searches = 4;                // independent searches sharing the kicks in turn
  int neighbours = 10;             // candidate successors per node examined by 3-opt
  int kick_max_segment = 0;        // longest segment a kick moves; 0 = n / 4 (at least 2)
  int restart_kicks = 0;           // a search restarts (a stronger kick) after this many kicks
                                   // without improvement; 0 = max(30, 2n)
  int restart_strength = 4;        // kicks applied at once at a restart
  std::uint64_t seed = 1;          // kicks are pseudo-random but reproducible
  int reversal_kick_percent = 20;  // share of kicks that reverse a stretch instead
  int bnb_nodes = 100;  // assignment branch-and-bound nodes before the local search; 0 = none

  template <class V>
  void visit(V& v) {
    v.field("exact_max_nodes", exact_max_nodes, "exact Held-Karp up to this many nodes",
            cfg::Range{2, 20}, "nodes");
    v.field("max_kicks", max_kicks, "iterated local search perturbations", cfg::Range{0, 1e7},
            "kicks");
    v.field("searches", searches, "independent searches sharing the kicks", cfg::Range{1, 64}, "");
    v.field("neighbours", neighbours, "candidate successors per node in 3-opt", cfg::Range{2, 100},
            "nodes");
    v.field("kick_max_segment", kick_max_segment, "longest segment a kick moves (0 = n/4)",
            cfg::Range{0, 1e6}, "nodes");
    v.field("restart_kicks", restart_kicks, "kicks without improvement before a restart (0 = auto)",
            cfg::Range{0, 1e7}, "kicks");
    v.field("restart_strength", restart_strength, "kicks applied at once at a restart",
            cfg::Range{1, 100}, "kicks");
    v.field("seed", seed, "seed of the kicks", cfg::Range{0, 1e18}, "");
    v.field("reversal_kick_percent", reversal_kick_percent,
            "share of kicks that reverse a stretch of the tour", cfg::Range{0, 100}, "%");
    v.field("bnb_nodes", bnb_nodes, "assignment branch-and-bound nodes before the local search",
            cfg::Range{0, 1e7}, "nodes");
  }
};

struct AtspResult {
  std::vector<int> tour;  // closed: every node once, tour[0] == start; the return edge is implied
  double cost = 0.0;      // including the return edge tour.back() → tour[0]
  bool exact = false;     // proven optimal (Held–Karp, n ≤ 3 or a finished branch and bound)
  int kicks = 0;          // perturbations performed
};

// Cost of the closed tour (including the edge back to tour[0]).
double closedTourCost(const CostMatrix& c, const std::vector<int>& tour);
// Cost of the open path tour[0] → … → tour.back().
double openPathCost(const CostMatrix& c, const std::vector<int>& path);

// Optimal closed tour by Held–Karp. Requires 1 ≤ n ≤ 24 (memory grows as 2^n · n).
AtspResult solveHeldKarp(const CostMatrix& c, int start = 0);

// Branch and bound, then local search; `stop` (optional) is polled at each branch-and-bound node
// and between kicks, e.g. a time budget owned by the caller. Exact when the branch and bound
// finished (then no kick is made).
AtspResult solveHeuristic(const CostMatrix& c, const AtspConfig& config, int start = 0,
                          const std::function<bool()>& stop = {});

// Held–Karp when n ≤ exact_max_nodes, the heuristic above.
AtspResult solveClosedTour(const CostMatrix& c, const AtspConfig& config, int start = 0,
                           const std::function<bool()>& stop = {});

// Open path from a fixed start through every node, ending anywhere: the closed tour of the matrix
// with every edge into `start` made free. The result's cost is the open path's cost.
AtspResult solveOpenPath(const CostMatrix& c, const AtspConfig& config, int start = 0,
                         const std::function<bool()>& stop = {});

}  // namespace vantage::planning
