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

  // Reverses the order in which the len nodes after position i are visited (2 ≤ len ≤ n − 2),
  // recosting every edge that changes: a perturbation only, the local search never reverses.
  void reverse(int i, int len) {
    const int first = mod(i + 1);
    double before = 0.0, after = 0.0;
    for (int k = 0; k <= len; ++k) before += cost(at(i + k), at(i + k + 1));
    flip(first, len);
    for (int k = 0; k <= len; ++k) after += cost(at(i + k), at(i + k + 1));
    cost_ += after - before;
    log_.push_back({first, len, kReversal});
  }

  // Undo log: mark() remembers the current state, undo() returns to the last mark.
  void mark(double) { log_.clear(); }
  void undo(double cost) {
    for (auto it = log_.rbegin(); it != log_.rend(); ++it) {
      if (it->shift == kReversal) {
        flip(it->start, it->len);
      } else {
        rotate(it->start, it->len, it->len - it->shift);
      }
    }
    log_.clear();
    cost_ = cost;
  }

 private:
  struct Rotation {
    int start, len, shift;  // shift == kReversal: the span was reversed
  };
  static constexpr int kReversal = -1;
  // Reverses positions start … start + len − 1, wrapping around the array's end.
  void flip(int start, int len) {
    for (int lo = start, hi = mod(start + len - 1), k = 0; 2 * k < len - 1; ++k) {
      std::swap(t_[static_cast<std::size_t>(lo)], t_[static_cast<std::size_t>(hi)]);
      pos_[static_cast<std::size_t>(t_[static_cast<std::size_t>(lo)])] = lo;
      pos_[static_cast<std::size_t>(t_[static_cast<std::size_t>(hi)])] = hi;
      lo = mod(lo + 1);
      hi = mod(hi - 1);
    }
  }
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

// The assignment problem (every node one successor, every node one predecessor, no loops) by
// the Hungarian method with potentials: rows and columns are 1 … n, index 0 is the method's
// scratch slot. Its optimum is a lower bound on every tour, and it is kept solvable one row at a
// time, so that the branch and bound below re-solves a child in O(n²) from its parent.
class Assignment {
 public:
  explicit Assignment(int n)
      : u_(static_cast<std::size_t>(n + 1), 0.0),
        v_(static_cast<std::size_t>(n + 1), 0.0),
        row_of_(static_cast<std::size_t>(n + 1), 0) {}

  int n() const { return static_cast<int>(row_of_.size()) - 1; }
  // The optimum's value (the duals' sum: every assigned edge is tight).
  double value() const {
    double sum = 0.0;
    for (std::size_t k = 1; k < u_.size(); ++k) sum += u_[k] + v_[k];
    return sum;
  }
  double u(int node) const { return u_[static_cast<std::size_t>(node + 1)]; }
  double v(int node) const { return v_[static_cast<std::size_t>(node + 1)]; }
  // Successor of every node (all rows assigned).
  void successors(std::vector<int>& succ) const {
    succ.resize(row_of_.size() - 1);
    for (std::size_t col = 1; col < row_of_.size(); ++col)
      succ[static_cast<std::size_t>(row_of_[col] - 1)] = static_cast<int>(col) - 1;
  }
  void assignAtZeroPotentials(const std::vector<int>& succ) {
    std::fill(u_.begin(), u_.end(), 0.0);
    std::fill(v_.begin(), v_.end(), 0.0);
    for (std::size_t a = 0; a < succ.size(); ++a)
      row_of_[static_cast<std::size_t>(succ[a] + 1)] = static_cast<int>(a) + 1;
  }
  // Frees the edge from → to (it must be assigned), e.g. before its cost is raised.
  void unassign(int to) { row_of_[static_cast<std::size_t>(to + 1)] = 0; }

  // Scratch space of augment(), shared by many assignments.
  struct Scratch {
    std::vector<double> minv;
    std::vector<int> way;
    std::vector<char> used;
  };

  // Assigns the free node `from` along a shortest augmenting path. Costs may only have risen
  // for unassigned edges since the last call, which keeps the potentials feasible. Each step
  // raises the duals' sum, a valid bound throughout: once it exceeds `limit` the search is
  // abandoned, leaving this assignment unusable, and false is returned.
  bool augment(int from, const CostMatrix& cost, Scratch& scratch, double limit = kInf) {
    const int n = this->n();
    std::vector<double>& minv_ = scratch.minv;
    std::vector<int>& way_ = scratch.way;
    std::vector<char>& used_ = scratch.used;
    minv_.assign(static_cast<std::size_t>(n + 1), kInf);
    way_.assign(static_cast<std::size_t>(n + 1), 0);
    used_.assign(static_cast<std::size_t>(n + 1), 0);
    double bound = limit < kInf ? value() : 0.0;
    row_of_[0] = from + 1;
    std::size_t col0 = 0;
    do {
      used_[col0] = 1;
      const int row0 = row_of_[col0];
      const double u0 = u_[static_cast<std::size_t>(row0)];
      const double* cost_row = cost.row(row0 - 1) - 1;  // indexed by column 1 … n
      double delta = kInf;
      std::size_t col1 = 0;
      for (std::size_t col = 1; col <= static_cast<std::size_t>(n); ++col) {
        if (used_[col]) continue;
        const double cur = cost_row[col] - u0 - v_[col];
        if (cur < minv_[col]) {
          minv_[col] = cur;
          way_[col] = static_cast<int>(col0);
        }
        if (minv_[col] < delta) {
          delta = minv_[col];
          col1 = col;
        }
      }
      for (std::size_t col = 0; col <= static_cast<std::size_t>(n); ++col) {
        if (used_[col]) {
          u_[static_cast<std::size_t>(row_of_[col])] += delta;
          v_[col] -= delta;
        } else {
          minv_[col] -= delta;
        }
      }
      col0 = col1;
      bound += delta;
      if (bound > limit) return false;
    } while (row_of_[col0] != 0);
    do {
      const std::size_t col1 = static_cast<std::size_t>(way_[col0]);
      row_of_[col0] = row_of_[col1];
      col0 = col1;
    } while (col0 != 0);
    return true;
  }

 private:
  std::vector<double> u_, v_;  // potentials of rows (from) and columns (to)
  std::vector<int> row_of_;    // row assigned to each column, 0 = none
};

// A value no tour can reach: larger than n times any cost.
double forbiddenCost(const CostMatrix& c) {
  double big = 1.0;
  for (int a = 0; a < c.size(); ++a) {
    for (int b = 0; b < c.size(); ++b) {
      if (a != b) big = std::max(big, std::abs(c(a, b)));
    }
  }
  return big * (4.0 * c.size() + 4.0);
}

// Reduced costs c_ab − u_a − v_b of the assignment problem's optimal duals (diagonal
// forbidden). Every tour uses each row and each column once, so every tour's reduced cost is its
// cost minus the same constant Σu + Σv: searching on reduced costs changes nothing but which
// edges look cheap. Edges of good tours have small reduced costs far more reliably than small
// costs, so candidate lists drawn from them are much sharper (the idea behind LKH's
// alpha-nearness, here with the assignment relaxation that suits asymmetric costs). All reduced
// costs are ≥ 0 and the assignment's edges cost 0: its successors are returned in `succ`.
CostMatrix reducedCosts(const CostMatrix& c, std::vector<int>& succ) {
  const int n = c.size();
  const double big = forbiddenCost(c);
  CostMatrix cost = c;
  for (int a = 0; a < n; ++a) cost(a, a) = big;
  Assignment ap(n);
  Assignment::Scratch scratch;
  for (int a = 0; a < n; ++a) ap.augment(a, cost, scratch);
  ap.successors(succ);
  CostMatrix r(n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) r(a, b) = a == b ? 0.0 : std::max(0.0, c(a, b) - ap.u(a) - ap.v(b));
  }
  for (int a = 0; a < n; ++a) r(a, succ[static_cast<std::size_t>(a)]) = 0.0;
  return r;
}

// Turns the cycles of a successor array into one by patching (Karp–Steele, smallest cycle
// first): the smallest cycle is merged with whichever other cycle it joins most cheaply, by
// exchanging the successors of a node a on it and a node b off it (a → b', b → a'), until one
// cycle is left. O(n) per node of each merged cycle. Returns the tour's cost.
double patchCycles(const CostMatrix& c, std::vector<int>& succ, std::vector<int>& cycle_of,
                   std::vector<int>& cycle_size) {
  const int n = c.size();
  cycle_of.assign(static_cast<std::size_t>(n), -1);
  cycle_size.clear();
  for (int v = 0; v < n; ++v) {
    if (cycle_of[static_cast<std::size_t>(v)] >= 0) continue;
    const int id = static_cast<int>(cycle_size.size());
    int size = 0;
    for (int w = v; cycle_of[static_cast<std::size_t>(w)] < 0;
         w = succ[static_cast<std::size_t>(w)]) {
      cycle_of[static_cast<std::size_t>(w)] = id;
      ++size;
    }
    cycle_size.push_back(size);
  }
  for (std::size_t cycles = cycle_size.size(); cycles > 1; --cycles) {
    int smallest = -1;
    for (std::size_t k = 0; k < cycle_size.size(); ++k) {
      if (cycle_size[k] > 0 &&
          (smallest < 0 || cycle_size[k] < cycle_size[static_cast<std::size_t>(smallest)]))
        smallest = static_cast<int>(k);
    }
    double best = kInf;
    int best_a = -1, best_b = -1;
    for (int a = 0; a < n; ++a) {
      if (cycle_of[static_cast<std::size_t>(a)] != smallest) continue;
      const int sa = succ[static_cast<std::size_t>(a)];
      const double out_a = c(a, sa);
      const double* row_a = c.row(a);
      for (int b = 0; b < n; ++b) {
        if (cycle_of[static_cast<std::size_t>(b)] == smallest) continue;
        const int sb = succ[static_cast<std::size_t>(b)];
        const double d = row_a[sb] + c(b, sa) - out_a - c(b, sb);
        if (d < best) {
          best = d;
          best_a = a;
          best_b = b;
        }
      }
    }
    const int into = cycle_of[static_cast<std::size_t>(best_b)];
    for (int& k : cycle_of) {
      if (k == smallest) k = into;
    }
    cycle_size[static_cast<std::size_t>(into)] += cycle_size[static_cast<std::size_t>(smallest)];
    cycle_size[static_cast<std::size_t>(smallest)] = 0;
    std::swap(succ[static_cast<std::size_t>(best_a)], succ[static_cast<std::size_t>(best_b)]);
  }
  double total = 0.0;
  for (int a = 0; a < n; ++a) total += c(a, succ[static_cast<std::size_t>(a)]);
  return total;
}

std::vector<int> tourFromSuccessors(const std::vector<int>& succ, int start) {
  std::vector<int> tour;
  int v = start;
  do {
    tour.push_back(v);
    v = succ[static_cast<std::size_t>(v)];
  } while (v != start && tour.size() <= succ.size());
  return tour;
}

// Depth-first branch and bound on the assignment relaxation (in the manner of Carpaneto, Dell'Amico
// and Toth), truncated after a number of nodes. A node whose assignment has subtours branches
// on the subtour with the fewest free edges e_1 … e_k: child i forbids e_i and fixes e_1 … e_i-1,
// so the children partition the tours left. Each child is re-solved from its parent in O(n²) and
// each node's assignment is patched into a tour, an upper bound. On costs drawn independently
// (the assignment bound lies within a few percent of the optimum) this proves the optimum in a
// few dozen nodes where local search takes thousands of kicks; on geometric costs the bound is
// far off and the node budget is all it costs.
class AssignmentBranchAndBound {
 public:
  // `rc`: reduced costs (≥ 0, the root assignment `succ` at zero cost). `upper`: the cost of a
  // known tour; only strictly cheaper tours are reported. `integral`: every tour costs an integer
  // plus the same constant, so a bound within 1 of the best tour prunes too.
  AssignmentBranchAndBound(const CostMatrix& rc, const std::vector<int>& succ, double upper,
                           bool integral)
      : rc_(rc),
        n_(rc.size()),
        root_succ_(succ),
        big_(forbiddenCost(rc)),
        upper_(upper),
        margin_(integral ? 1.0 - 1e-6 : 1e-9),
        work_(rc),
        ban_(static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_), 0),
        fixed_(static_cast<std::size_t>(n_), 0) {
    for (int a = 0; a < n_; ++a) ban(a, a, +1);
  }

  // Explores at most `max_nodes` nodes, polling `stop` at each. Returns true when the tree was
  // exhausted: then the best tour found (or the caller's, if none) is optimal.
  bool run(int max_nodes, const std::function<bool()>& stop) {
    max_nodes_ = max_nodes;
    stop_ = &stop;
    // At zero potentials the root assignment is optimal: every reduced cost is ≥ 0 and its edges
    // cost 0.
    Assignment root(n_);
    root.assignAtZeroPotentials(root_succ_);
    complete_ = true;
    explore(root);
    return complete_;
  }

  bool found() const { return !best_.empty(); }
  const std::vector<int>& bestSuccessors() const { return best_; }
  double bestCost() const { return upper_; }
  int nodes() const { return nodes_; }

 private:
  std::size_t index(int a, int b) const {
    return static_cast<std::size_t>(a) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(b);
  }
  // Forbids (sign +1) or allows again (−1) an edge; work_ holds the costs with forbidden edges
  // at big_, so that the assignment reads plain rows.
  void ban(int a, int b, int sign) {
    int& count = ban_[index(a, b)];
    count += sign;
    work_(a, b) = count > 0 ? big_ : rc_(a, b);
  }
  bool pruned(double bound) const { return bound >= big_ || bound > upper_ - margin_; }
  bool outOfBudget() {
    if (complete_ && (nodes_ >= max_nodes_ || (*stop_ && (*stop_)()))) complete_ = false;
    return !complete_;
  }

  // Child `i` of a branching on the free edges `tails` (tail → succ[tail]): forbids edge i and
  // fixes the edges before it; sign −1 undoes it.
  void constrain(const std::vector<int>& tails, const std::vector<int>& succ, std::size_t i,
                 int sign) {
    const int a = tails[i];
    ban(a, succ[static_cast<std::size_t>(a)], sign);
    for (std::size_t k = 0; k < i; ++k) {
      const int x = tails[k], y = succ[static_cast<std::size_t>(x)];
      fixed_[static_cast<std::size_t>(x)] += sign;
      for (int z = 0; z < n_; ++z) {
        if (z != y) ban(x, z, sign);
        if (z != x) ban(z, y, sign);
      }
    }
  }

  void explore(const Assignment& node) {
    ++nodes_;
    std::vector<int> succ;
    node.successors(succ);
    // Upper bound: this node's assignment patched into a tour.
    std::vector<int> patched = succ;
    const double tour_cost = patchCycles(rc_, patched, cycle_of_, cycle_size_);
    if (tour_cost < upper_ - 1e-9) {
      upper_ = tour_cost;
      best_ = patched;
    }
    // Branch on the subtour with the fewest free (unfixed) edges.
    std::vector<int> seen(static_cast<std::size_t>(n_), 0);
    int branch_start = -1, branch_free = n_ + 1, subtours = 0;
    for (int v = 0; v < n_; ++v) {
      if (seen[static_cast<std::size_t>(v)]) continue;
      int free = 0;
      for (int w = v; !seen[static_cast<std::size_t>(w)]; w = succ[static_cast<std::size_t>(w)]) {
        seen[static_cast<std::size_t>(w)] = 1;
        free += fixed_[static_cast<std::size_t>(w)] == 0;
      }
      ++subtours;
      if (free < branch_free) {
        branch_free = free;
        branch_start = v;
      }
    }
    if (subtours == 1) return;  // the assignment is a tour: patched above, nothing below
    if (outOfBudget()) return;
    std::vector<int> tails;
    int w = branch_start;
    do {
      if (!fixed_[static_cast<std::size_t>(w)]) tails.push_back(w);
      w = succ[static_cast<std::size_t>(w)];
    } while (w != branch_start);
    struct Child {
      Assignment solution;
      double bound;
      std::size_t i;
    };
    std::vector<Child> children;
    for (std::size_t i = 0; i < tails.size(); ++i) {
      constrain(tails, succ, i, +1);
      Child child{node, 0.0, i};
      child.solution.unassign(succ[static_cast<std::size_t>(tails[i])]);
      const bool solved =
          child.solution.augment(tails[i], work_, scratch_, std::min(big_, upper_ - margin_));
      constrain(tails, succ, i, -1);
      if (!solved) continue;
      child.bound = child.solution.value();
      if (!pruned(child.bound)) children.push_back(std::move(child));
    }
    std::stable_sort(children.begin(), children.end(),
                     [](const Child& x, const Child& y) { return x.bound < y.bound; });
    for (const Child& child : children) {
      if (pruned(child.bound) || outOfBudget()) return;
      constrain(tails, succ, child.i, +1);
      explore(child.solution);
      constrain(tails, succ, child.i, -1);
    }
  }

  const CostMatrix& rc_;
  const int n_;
  const std::vector<int>& root_succ_;
  const double big_;
  double upper_;
  const double margin_;
  CostMatrix work_;                         // rc_ with the forbidden edges at big_
  std::vector<int> ban_;                    // > 0: the edge is forbidden in this subtree
  std::vector<int> fixed_;                  // > 0: the node's successor is fixed in this subtree
  std::vector<int> best_;                   // successors of the best tour found
  std::vector<int> cycle_of_, cycle_size_;  // scratch of patchCycles()
  Assignment::Scratch scratch_;
  int nodes_ = 0;
  int max_nodes_ = 0;
  bool complete_ = true;
  const std::function<bool()>* stop_ = nullptr;
};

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

  std::vector<int> ap_succ;
  const CostMatrix rc = reducedCosts(c, ap_succ);  // same optimum, sharper candidate lists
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

  AtspResult result;
  if (config.bnb_nodes > 0) {
    // The assignment bound first: when it is tight it proves the optimum outright, else its best
    // patched tour (if better than the searches') seeds the first search.
    bool integral = true;
    for (int a = 0; a < n && integral; ++a) {
      for (int b = 0; b < n && integral; ++b) integral = c(a, b) == std::floor(c(a, b));
    }
    AssignmentBranchAndBound bnb(rc, ap_succ, best_cost, integral);
    const bool optimal = bnb.run(config.bnb_nodes, stop);
    if (bnb.found()) {
      Tour t(rc, tourFromSuccessors(bnb.bestSuccessors(), start));
      search.run(t, all);
      const double cost = t.total();
      if (cost < best_cost) {
        best_cost = cost;
        best = t.order();
      }
      searches[0] = {std::move(t), cost, 0};
    }
    if (optimal) {
      rotateToStart(best, start);
      result.tour = std::move(best);
      result.cost = closedTourCost(c, result.tour);
      result.exact = true;
      return result;
    }
  }

  const int max_seg = config.kick_max_segment > 0 ? config.kick_max_segment : std::max(2, n / 4);
  const int restart_after = config.restart_kicks > 0 ? config.restart_kicks : std::max(30, 2 * n);
  // The kick reverses the order of three short consecutive segments, a S2 S3 S4 → a S4 S3 S2,
  // keeping each one's direction: all four edges between them change, which no single
  // segment exchange of the local search can undo (a random segment exchange — the double
  // bridge — would be taken straight back).
  const int reversal_percent = config.reversal_kick_percent;
  const int max_reversal = std::max(2, n / 2);
  auto kick = [&](Tour& t) {
    std::vector<int> touched;
    auto add = [&](const std::array<int, 6>& nodes) {
      touched.insert(touched.end(), nodes.begin(), nodes.end());
    };
    const int room = n - 1;  // nodes after a that the segments may use
    if (room < 3) return touched;
    // Now and then the kick reverses a stretch instead: on nearly symmetric costs (viewpoints
    // in a plane) local optima that differ by a reversed stretch are otherwise far apart for
    // moves that keep every segment's direction.
    if (reversal_percent > 0 && n >= 6 && rng.below(100) < reversal_percent) {
      const int len = 2 + rng.below(std::max(1, std::min(max_reversal, n - 2) - 1));
      const int i = rng.below(n);
      for (int k = 0; k <= len + 1; ++k) touched.push_back(t.at(i + k));
      t.reverse(i, len);
      return touched;
    }
    const int l2 = 1 + rng.below(std::min(max_seg, room - 2));
    const int l3 = 1 + rng.below(std::min(max_seg, room - 1 - l2));
    const int l4 = 1 + rng.below(std::min(max_seg, room - l2 - l3));
    const int i = rng.below(n);
    add(t.exchange(i, l2, l2 + l3));       // a S3 S2 S4
    add(t.exchange(i + l3, l2, l2 + l4));  // a S3 S4 S2
    add(t.exchange(i, l3, l3 + l4));       // a S4 S3 S2
    return touched;
  };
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
