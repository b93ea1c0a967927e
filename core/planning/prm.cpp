// Dense PRM with aggressive graph construction (see prm.h).
#include "core/planning/prm.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace vantage::planning {

Prm::Prm(const PrmConfig& config, const PlanningGrid& grid, bool aggressive)
    : config_(config), aggressive_(aggressive) {
  const BoundsConfig& b = grid.config().bounds;
  lo_ = Vec2(b.min_x_m, b.min_y_m);
  hi_ = Vec2(b.max_x_m, b.max_y_m);
  bucket_m_ = std::max(0.5, config_.connect_radius_m * 0.5);
  bnx_ = std::max(1, static_cast<int>(std::ceil((hi_.x() - lo_.x()) / bucket_m_)));
  bny_ = std::max(1, static_cast<int>(std::ceil((hi_.y() - lo_.y()) / bucket_m_)));
  buckets_.resize(static_cast<std::size_t>(bnx_) * bny_);
}

std::size_t Prm::numEdges() const {
  std::size_t n = 0;
  for (const auto& node : nodes_) n += node.alive ? node.edges.size() : 0;
  return n / 2;
}

int Prm::bucketOf(const Vec2& p) const {
  const int bx = std::clamp(static_cast<int>((p.x() - lo_.x()) / bucket_m_), 0, bnx_ - 1);
  const int by = std::clamp(static_cast<int>((p.y() - lo_.y()) / bucket_m_), 0, bny_ - 1);
  return by * bnx_ + bx;
}

bool Prm::nodeValid(const PlanningGrid& grid, const Vec2& p) const {
  // A node is where the robot may turn on the spot (the whole turning circle clear), or a
  // corridor node it drives through.
  if (!aggressive_ && !grid.knownFreeAt(p)) return false;
  return !grid.blockedAt(p, Clearance::Turn) || corridorAt(grid, p);
}

bool Prm::corridorAt(const PlanningGrid& grid, const Vec2& p) const {
  if (!config_.corridor_nodes || grid.blockedAt(p, Clearance::Body) ||
      !grid.blockedAt(p, Clearance::Turn))
    return false;
  const double r = config_.corridor_clear_m;
  constexpr int kDirections = 16;
  for (double s = grid.resolution(); s <= r + 1e-9; s += grid.resolution()) {
    for (int k = 0; k < kDirections; ++k) {
      const double a = 2.0 * kPi * k / kDirections;
      if (!grid.blockedAt(p + s * Vec2(std::cos(a), std::sin(a)), Clearance::Turn)) return false;
    }
  }
  return true;
}

bool Prm::passes(const PrmTree& tree, int node, const Vec2& next) const {
  const PrmNode& n = nodes_[static_cast<std::size_t>(node)];
  if (!n.corridor) return true;
  const int parent = tree.parent[static_cast<std::size_t>(node)];
  const Vec2 from = parent >= 0 ? nodes_[static_cast<std::size_t>(parent)].p : tree.root;
  const Vec2 in = n.p - from, out = next - n.p;
  if (in.norm() < 1e-6 || out.norm() < 1e-6) return true;
  return in.normalized().dot(out.normalized()) >=
         std::cos(config_.corridor_turn_deg * kPi / 180.0) - 1e-9;
}

bool Prm::edgeValid(const PlanningGrid& grid, const Vec2& a, const Vec2& b) const {
  return grid.segmentClear(a, b, Clearance::Body, !aggressive_);
}

void Prm::nodesNear(const Vec2& p, double r, std::vector<int>& out) const {
  out.clear();
  const int reach = static_cast<int>(std::ceil(r / bucket_m_));
  const int b = bucketOf(p);
  const int bx = b % bnx_, by = b / bnx_;
  for (int y = std::max(0, by - reach); y <= std::min(bny_ - 1, by + reach); ++y) {
    for (int x = std::max(0, bx - reach); x <= std::min(bnx_ - 1, bx + reach); ++x) {
      for (int id : buckets_[static_cast<std::size_t>(y * bnx_ + x)]) {
        if ((nodes_[static_cast<std::size_t>(id)].p - p).squaredNorm() <= r * r) out.push_back(id);
      }
    }
  }
  std::sort(out.begin(), out.end(), [&](int a, int c) {
    const double da = (nodes_[static_cast<std::size_t>(a)].p - p).squaredNorm();
    const double dc = (nodes_[static_cast<std::size_t>(c)].p - p).squaredNorm();
    return da < dc || (da == dc && a < c);
  });
}

int Prm::addNode(const PlanningGrid& grid, const Vec2& p) {
  if (p.x() < lo_.x() || p.y() < lo_.y() || p.x() >= hi_.x() || p.y() >= hi_.y()) return -1;
  if (!nodeValid(grid, p)) return -1;
  std::vector<int> near;
  nodesNear(p, config_.node_spacing_m, near);
  if (!near.empty()) return -1;
  int id;
  if (!free_ids_.empty()) {
    id = free_ids_.back();
    free_ids_.pop_back();
  } else {
    id = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
  }
  PrmNode& n = nodes_[static_cast<std::size_t>(id)];
  n.p = p;
  n.alive = true;
  n.corridor = grid.blockedAt(p, Clearance::Turn);
  n.edges.clear();
  buckets_[static_cast<std::size_t>(bucketOf(p))].push_back(id);
  ++alive_;
  link(grid, id);
  return id;
}

int Prm::link(const PlanningGrid& grid, int id) {
  std::vector<int> near;
  PrmNode& n = nodes_[static_cast<std::size_t>(id)];
  const Vec2 p = n.p;
  nodesNear(p, config_.connect_radius_m, near);
  int tried = 0, added = 0;
  for (int other : near) {
    if (other == id) continue;
    const bool linked = std::any_of(n.edges.begin(), n.edges.end(),
                                    [&](const PrmEdge& e) { return e.to == other; });
    if (linked) continue;
    if (++tried > config_.max_neighbours) break;
    const Vec2 q = nodes_[static_cast<std::size_t>(other)].p;
    if (!edgeValid(grid, p, q)) continue;
    const float len = static_cast<float>((q - p).norm());
    n.edges.push_back({other, len});
    nodes_[static_cast<std::size_t>(other)].edges.push_back({id, len});
    ++added;
  }
  return added;
}

int Prm::relink(const PlanningGrid& grid, const Vec2& lo, const Vec2& hi, int budget) {
  std::vector<int> inside;
  const Vec2 c = 0.5 * (lo + hi);
  nodesNear(c, 0.5 * (hi - lo).norm() + bucket_m_, inside);
  inside.erase(std::remove_if(inside.begin(), inside.end(),
                              [&](int id) {
                                const Vec2& p = nodes_[static_cast<std::size_t>(id)].p;
                                return (p.array() < lo.array()).any() ||
                                       (p.array() > hi.array()).any();
                              }),
               inside.end());
  if (inside.empty()) return 0;
  std::sort(inside.begin(), inside.end());
  int added = 0;
  const int n = std::min<int>(budget, static_cast<int>(inside.size()));
  // Round robin over the node ids: the first id at or after the cursor, then on.
  auto start = std::lower_bound(inside.begin(), inside.end(), static_cast<int>(relink_cursor_));
  std::size_t k = static_cast<std::size_t>(start - inside.begin()) % inside.size();
  for (int i = 0; i < n; ++i, k = (k + 1) % inside.size()) {
    added += link(grid, inside[k]);
    relink_cursor_ = static_cast<std::size_t>(inside[k]) + 1;
  }
  return added;
}

void Prm::removeNode(int id) {
  PrmNode& n = nodes_[static_cast<std::size_t>(id)];
  if (!n.alive) return;
  for (const PrmEdge& e : n.edges) {
    auto& back = nodes_[static_cast<std::size_t>(e.to)].edges;
    back.erase(
        std::remove_if(back.begin(), back.end(), [&](const PrmEdge& x) { return x.to == id; }),
        back.end());
  }
  n.edges.clear();
  n.alive = false;
  auto& bucket = buckets_[static_cast<std::size_t>(bucketOf(n.p))];
  bucket.erase(std::remove(bucket.begin(), bucket.end(), id), bucket.end());
  free_ids_.push_back(id);
  --alive_;
}

int Prm::sample(const PlanningGrid& grid, Rng& rng, const Vec2& lo, const Vec2& hi) {
  int added = 0;
  const Vec2 a = lo.cwiseMax(lo_), b = hi.cwiseMin(hi_);
  if (a.x() >= b.x() || a.y() >= b.y()) return 0;
  for (int i = 0; i < config_.samples_per_cycle; ++i) {
    const Vec2 p(rng.uniform(a.x(), b.x()), rng.uniform(a.y(), b.y()));
    if (addNode(grid, p) >= 0) ++added;
  }
  return added;
}

int Prm::prune(const PlanningGrid& grid, const Vec2& lo, const Vec2& hi, int* edges_removed) {
  int nodes_removed = 0, edges_cut = 0;
  std::vector<int> inside;
  const Vec2 c = 0.5 * (lo + hi);
  nodesNear(c, 0.5 * (hi - lo).norm() + bucket_m_, inside);
  for (int id : inside) {
    const PrmNode& n = nodes_[static_cast<std::size_t>(id)];
    if (!n.alive || (n.p.array() < lo.array()).any() || (n.p.array() > hi.array()).any()) continue;
    if (!nodeValid(grid, n.p)) {
      edges_cut += static_cast<int>(n.edges.size());
      removeNode(id);
      ++nodes_removed;
      continue;
    }
    nodes_[static_cast<std::size_t>(id)].corridor = grid.blockedAt(n.p, Clearance::Turn);
  }
  for (int id : inside) {
    PrmNode& n = nodes_[static_cast<std::size_t>(id)];
    if (!n.alive || (n.p.array() < lo.array()).any() || (n.p.array() > hi.array()).any()) continue;
    for (std::size_t e = 0; e < n.edges.size();) {
      const int to = n.edges[e].to;
      if (edgeValid(grid, n.p, nodes_[static_cast<std::size_t>(to)].p)) {
        ++e;
        continue;
      }
      auto& back = nodes_[static_cast<std::size_t>(to)].edges;
      back.erase(
          std::remove_if(back.begin(), back.end(), [&](const PrmEdge& x) { return x.to == id; }),
          back.end());
      n.edges.erase(n.edges.begin() + static_cast<std::ptrdiff_t>(e));
      ++edges_cut;
    }
  }
  if (edges_removed) *edges_removed = edges_cut;
  return nodes_removed;
}

PrmTree Prm::shortestFrom(const PlanningGrid& grid, const Vec2& p) const {
  PrmTree tree;
  tree.root = p;
  const double inf = std::numeric_limits<double>::infinity();
  tree.dist_m.assign(nodes_.size(), inf);
  tree.parent.assign(nodes_.size(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  // Pressed against something, the robot may only have the contact clearance where it stands;
  // let it leave over edges that keep that much.
  const bool tight = grid.blockedAt(p, Clearance::Body);
  std::vector<int> near;
  nodesNear(p, config_.start_radius_m, near);
  for (int id : near) {
    const Vec2 q = nodes_[static_cast<std::size_t>(id)].p;
    const bool ok =
        tight ? grid.segmentClear(p, q, Clearance::Contact, !aggressive_) : edgeValid(grid, p, q);
    if (!ok) continue;
    const double d = (q - p).norm();
    ++tree.root_links;
    if (d < tree.dist_m[static_cast<std::size_t>(id)]) {
      tree.dist_m[static_cast<std::size_t>(id)] = d;
      open.push({d, id});
    }
  }
  while (!open.empty()) {
    const auto [d, id] = open.top();
    open.pop();
    if (d > tree.dist_m[static_cast<std::size_t>(id)]) continue;
    for (const PrmEdge& e : nodes_[static_cast<std::size_t>(id)].edges) {
      if (!passes(tree, id, nodes_[static_cast<std::size_t>(e.to)].p)) continue;
      const double nd = d + e.length_m;
      if (nd < tree.dist_m[static_cast<std::size_t>(e.to)]) {
        tree.dist_m[static_cast<std::size_t>(e.to)] = nd;
        tree.parent[static_cast<std::size_t>(e.to)] = id;
        open.push({nd, e.to});
      }
    }
  }
  return tree;
}

std::vector<Vec2> Prm::pathTo(const PrmTree& tree, int node) const {
  std::vector<Vec2> rev;
  if (!tree.reachable(node)) return rev;
  for (int id = node; id >= 0; id = tree.parent[static_cast<std::size_t>(id)]) {
    rev.push_back(nodes_[static_cast<std::size_t>(id)].p);
  }
  rev.push_back(tree.root);
  return {rev.rbegin(), rev.rend()};
}

std::vector<Vec2> Prm::shortcut(const PlanningGrid& grid, const std::vector<Vec2>& path) const {
  if (path.size() <= 2) return path;
  std::vector<Vec2> out = {path.front()};
  std::size_t i = 0;
  const bool tight = grid.blockedAt(path.front(), Clearance::Body);
  while (i + 1 < path.size()) {
    std::size_t best = i + 1;
    for (std::size_t j = path.size() - 1; j > i + 1; --j) {
      // The first hop keeps the clearance the robot actually has where it stands.
      const bool ok = (i == 0 && tight)
                          ? grid.segmentClear(path[i], path[j], Clearance::Contact, !aggressive_)
                          : edgeValid(grid, path[i], path[j]);
      if (ok) {
        best = j;
        break;
      }
    }
    out.push_back(path[best]);
    i = best;
  }
  return out;
}

}  // namespace vantage::planning
