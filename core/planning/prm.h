// The dense probabilistic roadmap of the hierarchical PRM (§IV-C1) with Aggressive Graph
// Construction (§IV-E): nodes sampled in free and unknown space where fewer nodes are, edges
// valid unless they meet an occupied cell inflated by the robot and the safe distance, and
// nodes/edges that become occupied inside the Local Planning Horizon removed at a set rate.
// Shortest paths on it (Dijkstra from the robot — A* with one source and many goals) and
// shortcutting under the same assumption.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/config_fields.h"
#include "core/geometry/types.h"
#include "core/planning/planning_grid.h"
#include "core/planning/rng.h"

namespace vantage::planning {

struct PrmConfig {
  double node_spacing_m = 0.7;    // no new node closer than this to another (adaptive density)
  double connect_radius_m = 2.5;  // edges only between nodes this close
  int max_neighbours = 12;        // edges tried per new node (nearest first)
  int samples_per_cycle = 400;    // sampling attempts per planning cycle inside the LPH
  double prune_rate_hz = 2.0;     // how often occupied nodes/edges inside the LPH are removed
  double start_radius_m = 2.0;    // the robot links to nodes this close
  int relink_per_prune = 60;      // nodes inside the LPH re-linked at each prune (in turn)
  // Corridor nodes: in a passage narrower than the turning circle (no point within
  // corridor_clear_m where the robot could turn) a node needs the body clearance only, and a
  // path passes it without turning by more than corridor_turn_deg. Without them a corridor
  // longer than connect_radius_m has no edge through it. Off by default: the safety task does
  // not yet manoeuvre reliably at a corridor's mouth (see planning.global.reverse_along_path
  // for the figures).
  bool corridor_nodes = false;
  double corridor_clear_m = 0.5;
  double corridor_turn_deg = 20.0;  // (the SAESM drives bends below its straight_turn_deg)

  template <class V>
  void visit(V& v) {
    v.field("node_spacing_m", node_spacing_m, "minimum spacing of dense PRM nodes",
            cfg::Range{0.1, 10}, "m");
    v.field("connect_radius_m", connect_radius_m, "longest dense PRM edge", cfg::Range{0.2, 20},
            "m");
    v.field("max_neighbours", max_neighbours, "edges tried per new node", cfg::Range{1, 100}, "");
    v.field("relink_per_prune", relink_per_prune,
            "nodes in the LPH linked again at each prune (edges pruned by noise come back)",
            cfg::Range{0, 1e6}, "");
    v.field("samples_per_cycle", samples_per_cycle, "sampling attempts per cycle in the LPH",
            cfg::Range{0, 1e6}, "");
    v.field("prune_rate_hz", prune_rate_hz, "rate of removing newly occupied nodes and edges",
            cfg::Range{0.01, 100}, "Hz");
    v.field("start_radius_m", start_radius_m, "the robot links to nodes this close",
            cfg::Range{0.2, 20}, "m");
    v.field("corridor_nodes", corridor_nodes,
            "nodes in passages narrower than the turning circle, passed without turning");
    v.field("corridor_clear_m", corridor_clear_m,
            "a corridor node has no point the robot could turn at this close", cfg::Range{0, 5},
            "m");
    v.field("corridor_turn_deg", corridor_turn_deg, "largest turn of a path at a corridor node",
            cfg::Range{0, 90}, "deg");
  }
  std::string validate() const {
    return connect_radius_m > node_spacing_m ? "" : "connect_radius_m must exceed node_spacing_m";
  }
};

struct PrmEdge {
  int to = -1;
  float length_m = 0.0f;
};

struct PrmNode {
  Vec2 p = Vec2::Zero();
  bool alive = false;
  bool corridor = false;  // the robot cannot turn here: paths pass it (nearly) straight
  std::vector<PrmEdge> edges;
};

// Shortest paths from one point over the roadmap.
struct PrmTree {
  Vec2 root = Vec2::Zero();
  std::vector<double> dist_m;  // per node; +inf when unreachable
  std::vector<int> parent;     // per node; -1 = linked directly to the root (or unreachable)
  int root_links = 0;          // nodes the root could link to
  bool reachable(int node) const {
    return node >= 0 && node < static_cast<int>(dist_m.size()) && dist_m[node] < 1e300;
  }
};

class Prm {
 public:
  // `aggressive` = AGC: nodes and edges may lie in unknown space; otherwise known free only.
  Prm(const PrmConfig& config, const PlanningGrid& grid, bool aggressive);

  const PrmConfig& config() const { return config_; }
  const std::vector<PrmNode>& nodes() const { return nodes_; }
  const PrmNode& node(int id) const { return nodes_[static_cast<std::size_t>(id)]; }
  int numAlive() const { return alive_; }
  std::size_t numEdges() const;

  // Where a node may stand: the robot can turn there, or (corridor_nodes) it stands in a
  // corridor (see corridorAt).
  bool nodeValid(const PlanningGrid& grid, const Vec2& p) const;
  // The body fits at p, its turning circle does not, and neither does it anywhere within
  // corridor_clear_m: p lies in a passage, not beside a wall of open space.
  bool corridorAt(const PlanningGrid& grid, const Vec2& p) const;
  // Whether a path reaching `node` in `tree` may go on to `next`: anywhere but at a corridor
  // node, where it must keep within corridor_turn_deg of the way it came.
  bool passes(const PrmTree& tree, int node, const Vec2& next) const;
  bool edgeValid(const PlanningGrid& grid, const Vec2& a, const Vec2& b) const;

  // Adds a node at p (if valid and not too close to another) and links it; returns its id or -1.
  int addNode(const PlanningGrid& grid, const Vec2& p);
  void removeNode(int id);
  // Adaptive sampling inside the box [lo, hi]: uniform candidates, kept only where no node is
  // within node_spacing_m — so sparse areas fill first. Returns the nodes added.
  int sample(const PlanningGrid& grid, Rng& rng, const Vec2& lo, const Vec2& hi);
  // Removes nodes and edges inside [lo, hi] that became invalid (occupied within the
  // clearance). Returns the nodes removed; `edges_removed` counts the edges.
  int prune(const PlanningGrid& grid, const Vec2& lo, const Vec2& hi, int* edges_removed = nullptr);
  // Links up to `budget` nodes inside [lo, hi] (in turn, a cursor going round) to the nearest
  // nodes they have no edge to yet. Edges exist only where a node is added or re-linked: an edge
  // pruned while a cell on it was (wrongly, noise) occupied, e.g. the one through a door, is
  // found again once the cell is free. Returns the edges added.
  int relink(const PlanningGrid& grid, const Vec2& lo, const Vec2& hi, int budget);

  // Alive nodes within r of p, nearest first.
  void nodesNear(const Vec2& p, double r, std::vector<int>& out) const;
  // Shortest paths (edge length) from p. The root links to nodes within start_radius_m over
  // valid edges; when p itself is inside the body clearance (the robot pressed close to
  // something) it may leave over edges that only keep the contact clearance.
  PrmTree shortestFrom(const PlanningGrid& grid, const Vec2& p) const;
  // Root → … → node as points.
  std::vector<Vec2> pathTo(const PrmTree& tree, int node) const;
  // Greedy shortcutting: from each kept point, jump to the farthest later point reachable in a
  // straight valid line.
  std::vector<Vec2> shortcut(const PlanningGrid& grid, const std::vector<Vec2>& path) const;

 private:
  int bucketOf(const Vec2& p) const;
  // Edges from id to the nearest max_neighbours nodes it is not linked to yet, where valid.
  int link(const PlanningGrid& grid, int id);
  std::size_t relink_cursor_ = 0;

  PrmConfig config_;
  bool aggressive_;
  Vec2 lo_, hi_;
  double bucket_m_;
  int bnx_, bny_;
  std::vector<std::vector<int>> buckets_;
  std::vector<PrmNode> nodes_;
  std::vector<int> free_ids_;
  int alive_ = 0;
};

}  // namespace vantage::planning
