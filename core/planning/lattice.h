// A state lattice over (x, y, heading) for the last metres into a tight place: the robot's body
// box (the safe distance included) at each of a fixed set of headings, on the planning grid's
// columns, moved by straight translations along its heading (forwards or backwards), sideways
// across it (a base that steps sideways), and turns on the spot by one heading at a time. The
// PRM's nodes stand only where the whole turning circle fits, so a place the body reaches only
// by turning part of the way, or by driving in and backing out, has no roadmap path; the
// ground truth's reachability (a flood fill of the same kind of lattice on the world) expects
// sectors seen from there all the same.
//
// The headings are the directions of small integer grid vectors, so that a translation moves
// the body exactly along (or across) its heading from one lattice point to another. The body
// box is symmetric, so headings cover [0°, 180°). A translation shorter than the body along
// its own axis sweeps no more than the union of its two end boxes: it is clear when both of its
// states are. A turn by one heading (at most 18.4°) is clear when its two states are and the
// columns its corners sweep in between are (by the SAESM's own test, which checks the turn at
// each vertex of the path).
//
// The search runs from a goal set (Dijkstra over travel time, every move reversible at the same
// cost), so that afterwards the cost to the goal is known from every state of the window: the
// path from any start descends it. Pure: no threads, clocks or I/O.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <type_traits>
#include <vector>

#include "core/geometry/types.h"
#include "core/planning/planning_grid.h"

namespace vantage::planning {

struct LatticeBody {
  double half_length_m = 0.5;  // along the heading, the safe distance included
  double half_width_m = 0.3;   // across it
  bool sideways = false;       // the base steps sideways (RobotProfile::lateral_speed_max_mps)
  double speed_mps = 0.5;      // translation speed (tight places)
  double lateral_speed_mps = 0.0;
  double turn_rate_radps = 0.4;
  bool known_only = true;  // every column under the box must be known free (else: not occupied)
  // Room to spare: a move from or to a state whose box, grown by clearance_m, meets a blocked
  // column takes (1 + clearance_cost) times as long (0: no such cost). A path then keeps off the
  // obstacles where the way is wide and goes as close as the box allows only where it must: a
  // cell the map adds beside a path that hugs its obstacles has the safety task refuse it.
  double clearance_m = 0.0;
  double clearance_cost = 0.0;
};

// One straight piece of a lattice path: the body holds `yaw` (mod 180°) while it translates
// from the previous point to p, having turned to it on the spot at the previous point. (NaN: a
// piece driven along, facing where it goes, e.g. on to where the lattice starts.)
struct LatticeStep {
  Vec2 p = Vec2::Zero();
  double yaw = 0.0;
};

struct LatticePath {
  Vec2 start = Vec2::Zero();
  double start_yaw = 0.0;
  std::vector<LatticeStep> steps;  // the last one ends at a goal
  double cost_s = 0.0;
  double length_m = 0.0;
};

class Lattice {
 public:
  // The 16 headings over [0°, 180°) (the directions of (1,0), (3,1), (2,1), (3,2), (1,1), …).
  static constexpr int kHeadings = 16;
  static double headingAngle(int k);
  // The heading nearest to `yaw` (mod 180°).
  static int nearestHeading(double yaw);

  // The window [lo, hi] of world x/y, its lattice points at origin + (i, j) · resolution (so
  // that a robot standing at origin is on a lattice point).
  Lattice(const PlanningGrid& grid, const LatticeBody& body, const Vec2& lo, const Vec2& hi,
          const Vec2& origin);

  // Columns (the planning grid's x, y indices) blocked whatever the map says, before solve():
  // what the map may miss, e.g. an object model's thin parts that rays past them cleared.
  void block(const std::vector<std::array<int, 2>>& columns);

  int cols() const { return nx_; }
  int rows() const { return ny_; }
  Vec2 point(int i, int j) const { return origin_ + res_ * Vec2(i + i0_, j + j0_); }
  // The lattice point nearest to p, or nullopt outside the window.
  std::optional<std::array<int, 2>> cellOf(const Vec2& p) const;
  // The body box at lattice point (i, j), heading k, touches no blocked column.
  bool free(int i, int j, int k);
  // The turn on the spot at (i, j) from heading k to the next one either way, nk, sweeps no
  // blocked column between the two headings.
  bool turnFree(int i, int j, int k, int nk);

  // Costs to the goal: every free state at a lattice point where goal(p) holds costs 0. A goal
  // that returns a number instead seeds the point with that cost (a place that is a goal, but a
  // worse one: the path goes on to a better one where that is cheaper); infinity, NaN or a
  // negative number: not a goal. Returns the number of goal points.
  template <class Goal>
  int solve(Goal&& goal) {
    goal_cells_.clear();
    seed_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), kNoSeed);
    for (int j = 0; j < ny_; ++j) {
      for (int i = 0; i < nx_; ++i) {
        const auto g = goal(point(i, j));
        double c = 0.0;
        if constexpr (std::is_same_v<std::decay_t<decltype(g)>, bool>) {
          if (!g) continue;
        } else {
          c = static_cast<double>(g);
          if (!(c >= 0.0) || !std::isfinite(c)) continue;
        }
        const auto cell = static_cast<std::uint32_t>(j * nx_ + i);
        goal_cells_.push_back(cell);
        seed_[cell] = c;
      }
    }
    run();
    return static_cast<int>(goal_cells_.size());
  }
  // The goal points of the last solve().
  int goals() const { return static_cast<int>(goal_cells_.size()); }
  // The cost to the goal from lattice point (i, j) at heading k (infinity: none).
  double cost(int i, int j, int k) const { return cost_[index(i, j, k)]; }
  // The least cost over the headings at (i, j).
  double cost(int i, int j) const;
  // Why the body stands at no goal point (after solve()): of the goal points and headings, the
  // one whose box touches the fewest blocked columns, and what blocks those: the map's occupied
  // columns, columns block() added (the map shows them free), and columns not known free.
  struct Misfit {
    Vec2 p = Vec2::Zero();
    double yaw = 0.0;
    int fits = 0;  // goal points where the body stands at some heading
    int occupied = 0, unknown = 0, blocked = 0;
  };
  Misfit misfit() const;
  // What the body's box at the lattice point nearest p, at the heading nearest yaw, touches
  // (fits: none of it), counted as misfit() does; nullopt off the window. Says why a robot
  // standing there has no path: its own box, or (fits) no way from it to a goal.
  std::optional<Misfit> misfitAt(const Vec2& p, double yaw) const;
  // The path from a robot standing at p with heading yaw: it turns to the nearest heading on
  // the spot (or to the cheapest one, where it can turn around fully: `can_turn`), then
  // descends the costs. nullopt when p is off the window, not free, or no goal is reachable.
  std::optional<LatticePath> pathFrom(const Vec2& p, double yaw, bool can_turn);

 private:
  struct Move {
    int di, dj, dk;
    double cost_s;
  };
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
            static_cast<std::size_t>(i)) *
               kHeadings +
           static_cast<std::size_t>(k);
  }
  void run();
  std::vector<Move> moves(int k) const;
  bool clear(int i, int j, const std::vector<std::array<int, 2>>& kernel);
  // The blocked columns the box at (i, j), heading k, touches, by kind (misfit()'s counts).
  void countBlockers(int i, int j, int k, Misfit& out) const;
  // The box grown by clearance_m at (i, j), heading k, touches no blocked column.
  bool roomy(int i, int j, int k);
  // What move m from state (i, j, k) costs (its time, and the clearance cost where due).
  double moveCost(int i, int j, int k, const Move& m);

  const PlanningGrid& grid_;
  LatticeBody body_;
  double res_;
  Vec2 origin_;
  int i0_ = 0, j0_ = 0, nx_ = 0, ny_ = 0;
  // Per heading, the column offsets the body box touches from the column of its centre.
  std::vector<std::vector<std::array<int, 2>>> kernel_;
  // Per heading, the columns the box grown by clearance_m touches beyond the box's own (empty:
  // no clearance cost).
  std::vector<std::vector<std::array<int, 2>>> roomy_ring_;
  // Per heading k, the column offsets the box sweeps turning from k to k + 1 (between the two).
  std::vector<std::vector<std::array<int, 2>>> turn_kernel_;
  int base_ix_ = 0, base_iy_ = 0;     // the column of lattice point (0, 0)
  std::vector<std::uint8_t> bad_;     // per window column (with a border): 0 unknown, 1 ok, 2 bad
  std::vector<std::uint8_t> forced_;  // per window column: 1 where block() put it
  int bx0_ = 0, by0_ = 0, bnx_ = 0, bny_ = 0;
  std::vector<std::uint8_t> state_;        // per state: 0 unknown, 1 free, 2 blocked
  std::vector<std::uint8_t> turn_state_;   // per state: its turn to the next heading, the same
  std::vector<std::uint8_t> roomy_state_;  // per state: 0 unknown, 1 roomy, 2 not
  std::vector<double> cost_;
  std::vector<std::uint32_t> goal_cells_;
  static constexpr double kNoSeed = 1e300;
  std::vector<double> seed_;  // per lattice point: its goal cost (kNoSeed: not a goal)
};

}  // namespace vantage::planning
