// Held–Karp and iterated local search for the asymmetric TSP (see atsp.h).
#include "core/planning/atsp.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/planning/rng.h"

namespace vantage::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kImprovement = 1e-9;  // a move must gain more than this to count

// Rotates a closed tour so that it starts at `start`.
void rotateToStart(std::vector<int>& tour, int start) {
  const auto it = std::find(tour.begin(), tour.end(), start);
  std::rotate(tour.begin(), it, tour.end());
}

// The local search state: a closed tour as an array plus each node's position in it, its cost
// kept up to date move by move, and an undo log so that a rejected kick is taken back at the
// cost of the segments it moved rather than of the whole tour.
class Tour {
 public:
  Tour(const CostMatrix& c, std::vector<int> order) : c_(&c), t_(std::move(order)) {
    pos_.resize(t_.size());
    for (int p = 0; p < n(); ++p)
      pos_[static_cast<std::size_t>(t_[static_cast<std::size_t>(p)])] = p;
    cost_ = closedTourCost(c, t_);
  }

  int n() const { return static_cast<int>(t_.size()); }
  int at(int p) const { return t_[static_cast<std::size_t>(mod(p))]; }
  int pos(int node) const { return pos_[static_cast<std::size_t>(node)]; }
  const std::vector<int>& order() const { return t_; }
  double cost(int a, int b) const { return (*c_)(a, b); }
  double total() const { return cost_; }

  // The segment exchange relative to the node at position i: with A = positions i+1 … i+rj and
  // B = i+rj+1 … i+rk, the order a A B C becomes a B A C. Requires 1 ≤ rj < rk ≤ n − 1.
  double exchangeDelta(int i, int rj, int rk) const {
    const int a = at(i), a1 = at(i + 1), j = at(i + rj), j1 = at(i + rj + 1), k = at(i + rk),
              k1 = at(i + rk + 1);
    return cost(a, j1) + cost(k, a1) + cost(j, k1) - cost(a, a1) - cost(j, j1) - cost(k, k1);
  }

  // Applies it and returns the nodes whose neighbours changed. On the cycle, X Y Z → X Z Y is
  // the same whichever two adjacent segments are swapped, so the pair that does not wrap around
  // the array's end (and is shortest) is rotated in place.
  std::array<int, 6> exchange(int i, int rj, int rk) {
    const int nn = n();
    const std::array<int, 6> touched = {at(i),          at(i + 1),  at(i + rj),
                                        at(i + rj + 1), at(i + rk), at(i + rk + 1)};
    cost_ += exchangeDelta(i, rj, rk);
    const int start[3] = {mod(i + 1), mod(i + rj + 1), mod(i + rk + 1)};
    const int len[3] = {rj, rk - rj, nn - rk};
    int best = -1, best_len = 0;
    for (int s = 0; s < 3; ++s) {
      const int span = len[s] + len[(s + 1) % 3];
      if (start[s] + span <= nn && (best < 0 || span < best_len)) {
        best = s;
        best_len = span;
      }
    }
    assert(best >= 0);
    rotate(start[best], best_len, len[best]);
    log_.push_back({start[best], best_len, len[best]});
    return touched;
  }

  // Undo log: mark() remembers the current state, undo() returns to the last mark.
  void mark(double) { log_.clear(); }
  void undo(double cost) {
    for (auto it = log_.rbegin(); it != log_.rend(); ++it)
      rotate(it->start, it->len, it->len - it->shift);
    log_.clear();
    cost_ = cost;
  }

 private:
  struct Rotation {
    int start, len, shift;
  };
  // Positions handed in are within one lap of [0, n) (i + r with r ≤ n): no division needed.
  int mod(int p) const {
    const int nn = n();
    if (p >= nn) return p - nn;
    return p < 0 ? p + nn : p;
  }
  // Rotates t_[start, start + len) left by shift and re-indexes the moved nodes.
  void rotate(int start, int len, int shift) {
    auto first = t_.begin() + start;
    std::rotate(first, first + shift, first + len);
    for (int p = start; p < start + len; ++p)
      pos_[static_cast<std::size_t>(t_[static_cast<std::size_t>(p)])] = p;
  }

  const CostMatrix* c_;
  std::vector<int> t_;
  std::vector<int> pos_;
  std::vector<Rotation> log_;
  double cost_ = 0.0;
};

// For each node, the other nodes in ascending order of the cost of going there.
std::vector<std::vector<int>> candidateSuccessors(const CostMatrix& c, int k) {
  const int n = c.size();
  std::vector<std::vector<int>> out(static_cast<std::size_t>(n));
  std::vector<int> others;
  for (int a = 0; a < n; ++a) {
    others.clear();
    for (int b = 0; b < n; ++b) {
      if (b != a) others.push_back(b);
    }
    const int keep = std::min<int>(k, static_cast<int>(others.size()));
    std::partial_sort(others.begin(), others.begin() + keep, others.end(), [&](int x, int y) {
      return c(a, x) < c(a, y) || (c(a, x) == c(a, y) && x < y);
    });
    others.resize(static_cast<std::size_t>(keep));
    out[static_cast<std::size_t>(a)] = others;
  }
  return out;
}

CostMatrix transposed(const CostMatrix& c) {
  CostMatrix t(c.size());
  for (int a = 0; a < c.size(); ++a) {
    for (int b = 0; b < c.size(); ++b) t(b, a) = c(a, b);
  }
  return t;
}

// Reduced costs c_ab − u_a − v_b of the assignment problem's optimal duals (Hungarian method,
// diagonal forbidden). Every tour uses each row and each column once, so every tour's reduced
// cost is its cost minus the same constant Σu + Σv: searching on reduced costs changes nothing
// but which edges look cheap. Edges of good tours have small reduced costs far more reliably than
// small costs, so candidate lists drawn from them are much sharper (the idea behind LKH's
// alpha-nearness, here with the assignment relaxation that suits asymmetric costs).
CostMatrix reducedCosts(const CostMatrix& c) {
  const int n = c.size();
  double big = 1.0;
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      if (a != b) big = std::max(big, std::abs(c(a, b)));
    }
  }
  big *= 4.0 * n;
  auto cost = [&](int a, int b) { return a == b ? big : c(a, b); };
  // Rows and columns 1 … n; p[col] = row assigned to col, way[] the augmenting path.
  std::vector<double> u(static_cast<std::size_t>(n + 1), 0.0),
      v(static_cast<std::size_t>(n + 1), 0.0);
  std::vector<int> p(static_cast<std::size_t>(n + 1), 0), way(static_cast<std::size_t>(n + 1), 0);
  std::vector<double> minv(static_cast<std::size_t>(n + 1));
  std::vector<char> used(static_cast<std::size_t>(n + 1));
  for (int row = 1; row <= n; ++row) {
    p[0] = row;
    int col0 = 0;
    std::fill(minv.begin(), minv.end(), kInf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[static_cast<std::size_t>(col0)] = 1;
      const int row0 = p[static_cast<std::size_t>(col0)];
      double delta = kInf;
      int col1 = 0;
      for (int col = 1; col <= n; ++col) {
        if (used[static_cast<std::size_t>(col)]) continue;
        const double cur = cost(row0 - 1, col - 1) - u[static_cast<std::size_t>(row0)] -
                           v[static_cast<std::size_t>(col)];
        if (cur < minv[static_cast<std::size_t>(col)]) {
          minv[static_cast<std::size_t>(col)] = cur;
          way[static_cast<std::size_t>(col)] = col0;
        }
        if (minv[static_cast<std::size_t>(col)] < delta) {
          delta = minv[static_cast<std::size_t>(col)];
          col1 = col;
        }
      }
      for (int col = 0; col <= n; ++col) {
        if (used[static_cast<std::size_t>(col)]) {
          u[static_cast<std::size_t>(p[static_cast<std::size_t>(col)])] += delta;
          v[static_cast<std::size_t>(col)] -= delta;
        } else {
          minv[static_cast<std::size_t>(col)] -= delta;
        }
      }
      col0 = col1;
    } while (p[static_cast<std::size_t>(col0)] != 0);
    do {
      const int col1 = way[static_cast<std::size_t>(col0)];
      p[static_cast<std::size_t>(col0)] = p[static_cast<std::size_t>(col1)];
      col0 = col1;
    } while (col0 != 0);
  }
  CostMatrix r(n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      r(a, b) = a == b ? 0.0
                       : c(a, b) - u[static_cast<std::size_t>(a + 1)] -
                             v[static_cast<std::size_t>(b + 1)];
    }
  }
  return r;
}

class LocalSearch {
 public:
  LocalSearch(const CostMatrix& c, int neighbours)
      : cand_(candidateSuccessors(c, neighbours)),
        cand_in_(candidateSuccessors(transposed(c), neighbours)) {}

  // Improves `tour` until no move from an active node gains; `active` lists the nodes to look
  // at first (don't-look bits: a node is looked at again only when one of its edges changed).
  void run(Tour& tour, std::vector<int> active) {
    const int n = tour.n();
    queued_.assign(static_cast<std::size_t>(n), 0);
    queue_.clear();
    for (int a : active) push(a);
    while (!queue_.empty()) {
      const int a = queue_.back();
      queue_.pop_back();
      queued_[static_cast<std::size_t>(a)] = 0;
      if (improveFrom(tour, a)) push(a);
    }
  }

 private:
  void push(int a) {
    if (!queued_[static_cast<std::size_t>(a)]) {
      queued_[static_cast<std::size_t>(a)] = 1;
      queue_.push_back(a);
    }
  }
  void apply(Tour& tour, int i, int rj, int rk) {
    for (int node : tour.exchange(i, rj, rk)) push(node);
  }

  bool improveFrom(Tour& tour, int a) {
    const int n = tour.n();
    if (n < 4) return false;
    // Or-opt for the segments of 1–3 nodes that follow a.
    for (int len = 1; len <= 3 && len <= n - 3; ++len) {
      if (orOpt(tour, tour.pos(a), len)) return true;
    }
    return threeOpt(tour, a);
  }

  // Moves the segment S of len nodes after position i between two nodes u → v elsewhere,
  // keeping its direction; one of the new edges u → s0 or s1 → v is a candidate edge.
  bool orOpt(Tour& tour, int i, int len) {
    const int n = tour.n();
    const int a = tour.at(i);
    auto rel = [&](int node) {  // position of node relative to a, in 1 … n (a itself is n)
      const int r = tour.pos(node) - tour.pos(a);
      return r <= 0 ? r + n : r;
    };
    const int s0 = tour.at(i + 1), s1 = tour.at(i + len), nx = tour.at(i + len + 1);
    const double removed = tour.cost(a, s0) + tour.cost(s1, nx) - tour.cost(a, nx);
    if (removed <= kImprovement) return false;
    const int ia = tour.pos(a);
    auto tryInsert = [&](int u) {  // insert S between u and its successor
      const int ru = rel(u);
      if (ru <= len || ru >= n) return false;  // u inside S, or u == a (no move)
      const int v = tour.at(ia + ru + 1);
      const double added = tour.cost(u, s0) + tour.cost(s1, v) - tour.cost(u, v);
      if (added - removed >= -kImprovement) return false;
      apply(tour, ia, len, ru);  // a [S] nx … u v  →  a nx … u [S] v
      return true;
    };
    for (int v : cand_[static_cast<std::size_t>(s1)]) {
      if (tour.cost(s1, v) >= removed) break;
      if (tryInsert(tour.at(tour.pos(v) - 1))) return true;
    }
    for (int u : cand_in_[static_cast<std::size_t>(s0)]) {
      if (tour.cost(u, s0) >= removed) break;
      if (tryInsert(u)) return true;
    }
    return false;
  }

  bool threeOpt(Tour& tour, int a) {
    const int n = tour.n();
    const int i = tour.pos(a);
    auto rel = [&](int node) {  // position of node relative to a, in 1 … n (a itself is n)
      const int r = tour.pos(node) - i;
      return r <= 0 ? r + n : r;
    };
    // Orientation-keeping 3-opt (segment exchange) a A B C → a B A C, searched LK-style: the
    // new edges a → x (x first of B) and j → y (j last of A, y first of C) are candidate edges
    // with positive partial gains; the third new edge k → a1 (k last of B) closes the move.
    const int a1 = tour.at(i + 1);
    const double out_cost = tour.cost(a, a1);
    for (int x : cand_[static_cast<std::size_t>(a)]) {
      const double g1 = out_cost - tour.cost(a, x);
      if (g1 <= kImprovement) break;  // candidates are sorted: no later one gains either
      const int rj = rel(x) - 1;      // A = i+1 … i+rj ends just before x
      if (rj < 1 || rj >= n - 1) continue;
      const int j = tour.at(i + rj);
      const double g2 = g1 + tour.cost(j, x);
      for (int y : cand_[static_cast<std::size_t>(j)]) {
        const double g3 = g2 - tour.cost(j, y);
        if (g3 <= kImprovement) break;
        const int rk = rel(y) - 1;  // B = i+rj+1 … i+rk ends just before y
        if (rk < rj + 1) continue;
        const int k = tour.at(i + rk);
        const double delta = -g3 + tour.cost(k, a1) - tour.cost(k, y);
        if (delta < -kImprovement) {
          apply(tour, i, rj, rk);
          return true;
        }
      }
    }
    return false;
  }

  std::vector<std::vector<int>> cand_;     // cheapest successors of each node
  std::vector<std::vector<int>> cand_in_;  // cheapest predecessors of each node
  std::vector<int> queue_;
  std::vector<char> queued_;
};

std::vector<int> nearestNeighbourTour(const CostMatrix& c, int start) {
  const int n = c.size();
  std::vector<char> used(static_cast<std::size_t>(n), 0);
  std::vector<int> tour = {start};
  used[static_cast<std::size_t>(start)] = 1;
  for (int step = 1; step < n; ++step) {
    const int last = tour.back();
    int best = -1;
    for (int b = 0; b < n; ++b) {
      if (!used[static_cast<std::size_t>(b)] && (best < 0 || c(last, b) < c(last, best))) best = b;
    }
    used[static_cast<std::size_t>(best)] = 1;
    tour.push_back(best);
  }
  return tour;
}

}  // namespace

double closedTourCost(const CostMatrix& c, const std::vector<int>& tour) {
  if (tour.size() < 2) return 0.0;
  double sum = openPathCost(c, tour);
  return sum + c(tour.back(), tour.front());
}

double openPathCost(const CostMatrix& c, const std::vector<int>& path) {
  double sum = 0.0;
  for (std::size_t p = 1; p < path.size(); ++p) sum += c(path[p - 1], path[p]);
  return sum;
}

AtspResult solveHeldKarp(const CostMatrix& c, int start) {
  const int n = c.size();
  assert(n >= 1 && n <= 24 && start >= 0 && start < n);
  AtspResult result;
  result.exact = true;
  if (n == 1) {
    result.tour = {start};
    return result;
  }
  // Nodes other than the start, renumbered 0 … m-1.
  std::vector<int> node;
  for (int v = 0; v < n; ++v) {
    if (v != start) node.push_back(v);
  }
  const int m = n - 1;
  const std::size_t full = std::size_t{1} << m;
  // dp[mask · m + j]: cheapest path start → … → node[j] visiting exactly `mask` (j ∈ mask).
  std::vector<double> dp(full * static_cast<std::size_t>(m), kInf);
  std::vector<std::int8_t> parent(full * static_cast<std::size_t>(m), -1);
  for (int j = 0; j < m; ++j) dp[(std::size_t{1} << j) * m + j] = c(start, node[j]);
  for (std::size_t mask = 1; mask < full; ++mask) {
    for (int j = 0; j < m; ++j) {
      if (!(mask & (std::size_t{1} << j))) continue;
      const double here = dp[mask * m + j];
      if (here == kInf) continue;
      for (int k = 0; k < m; ++k) {
        if (mask & (std::size_t{1} << k)) continue;
        const std::size_t next = mask | (std::size_t{1} << k);
        const double cand = here + c(node[j], node[k]);
        if (cand < dp[next * m + k]) {
          dp[next * m + k] = cand;
          parent[next * m + k] = static_cast<std::int8_t>(j);
        }
      }
    }
  }
  double best = kInf;
  int last = -1;
  for (int j = 0; j < m; ++j) {
    const double cand = dp[(full - 1) * m + j] + c(node[j], start);
    if (cand < best) {
      best = cand;
      last = j;
    }
  }
  std::vector<int> rev;
  std::size_t mask = full - 1;
  for (int j = last; j >= 0;) {
    rev.push_back(node[j]);
    const int p = parent[mask * m + j];
    mask &= ~(std::size_t{1} << j);
    j = p;
  }
  result.tour = {start};
  result.tour.insert(result.tour.end(), rev.rbegin(), rev.rend());
  result.cost = closedTourCost(c, result.tour);
  return result;
}

AtspResult solveHeuristic(const CostMatrix& c, const AtspConfig& config, int start,
                          const std::function<bool()>& stop) {
  const int n = c.size();
  assert(n >= 1 && start >= 0 && start < n);
  if (n <= 3) return solveHeldKarp(c, start);

  const CostMatrix rc = reducedCosts(c);  // same optimum, sharper candidate lists
  LocalSearch search(rc, config.neighbours);
  Rng rng(config.seed);
  std::vector<int> all(static_cast<std::size_t>(n));
  std::iota(all.begin(), all.end(), 0);

  // Independent searches, kicked in turn so that a time budget is shared evenly: one search
  // can circle in a poor basin for thousands of kicks, several rarely all do.
  struct Search {
    Tour current;
    double current_cost;
    int stalled;
  };
  std::vector<Search> searches;
  std::vector<int> best;
  double best_cost = kInf;
  const int num_searches = std::max(1, config.searches);
  for (int r = 0; r < num_searches; ++r) {
    std::vector<int> order = nearestNeighbourTour(rc, r == 0 ? start : rng.below(n));
    Tour t(rc, order);
    search.run(t, all);
    const double cost = t.total();
    if (cost < best_cost) {
      best_cost = cost;
      best = t.order();
    }
    searches.push_back({std::move(t), cost, 0});
  }

  const int max_seg = config.kick_max_segment > 0 ? config.kick_max_segment : std::max(2, n / 4);
  const int restart_after = config.restart_kicks > 0 ? config.restart_kicks : std::max(30, 2 * n);
  // The kick reverses the order of three short consecutive segments, a S2 S3 S4 → a S4 S3 S2,
  // keeping each one's direction: all four edges between them change, which no single
  // segment exchange of the local search can undo (a random segment exchange — the double
  // bridge — would be taken straight back).
  auto kick = [&](Tour& t) {
    std::vector<int> touched;
    auto add = [&](const std::array<int, 6>& nodes) {
      touched.insert(touched.end(), nodes.begin(), nodes.end());
    };
    const int room = n - 1;  // nodes after a that the segments may use
    if (room < 3) return touched;
    const int l2 = 1 + rng.below(std::min(max_seg, room - 2));
    const int l3 = 1 + rng.below(std::min(max_seg, room - 1 - l2));
    const int l4 = 1 + rng.below(std::min(max_seg, room - l2 - l3));
    const int i = rng.below(n);
    add(t.exchange(i, l2, l2 + l3));       // a S3 S2 S4
    add(t.exchange(i + l3, l2, l2 + l4));  // a S3 S4 S2
    add(t.exchange(i, l3, l3 + l4));       // a S4 S3 S2
    return touched;
  };
  AtspResult result;
  for (int k = 0; k < config.max_kicks; ++k) {
    if (stop && stop()) break;
    ++result.kicks;
    Search& s = searches[static_cast<std::size_t>(k % num_searches)];
    std::vector<int> touched;
    if (s.stalled >= restart_after) {
      // Restart from this search's tour under a stronger perturbation (several kicks at once),
      // so that it leaves the basin it has been circling in without losing all good edges.
      s.current_cost = kInf;
      s.current.mark(kInf);
      for (int m = 0; m < config.restart_strength; ++m) {
        const auto t = kick(s.current);
        touched.insert(touched.end(), t.begin(), t.end());
      }
      s.stalled = 0;
    } else {
      s.current.mark(s.current_cost);
      touched = kick(s.current);
    }
    search.run(s.current, touched);
    const double trial_cost = s.current.total();
    ++s.stalled;
    if (trial_cost <= s.current_cost + kImprovement) {
      if (trial_cost < s.current_cost - kImprovement) s.stalled = 0;
      s.current_cost = trial_cost;
      if (trial_cost < best_cost - kImprovement) {
        best = s.current.order();
        best_cost = trial_cost;
      }
    } else {
      s.current.undo(s.current_cost);
    }
  }
  rotateToStart(best, start);
  result.tour = std::move(best);
  result.cost = closedTourCost(c, result.tour);
  return result;
}

AtspResult solveClosedTour(const CostMatrix& c, const AtspConfig& config, int start,
                           const std::function<bool()>& stop) {
  if (c.size() <= std::min(config.exact_max_nodes, 20)) return solveHeldKarp(c, start);
  return solveHeuristic(c, config, start, stop);
}

AtspResult solveOpenPath(const CostMatrix& c, const AtspConfig& config, int start,
                         const std::function<bool()>& stop) {
  CostMatrix free_return = c;
  for (int k = 0; k < c.size(); ++k) free_return(k, start) = 0.0;
  AtspResult r = solveClosedTour(free_return, config, start, stop);
  r.cost = openPathCost(c, r.tour);
  return r;
}

}  // namespace vantage::planning
