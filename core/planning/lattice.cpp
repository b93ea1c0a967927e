#include "core/planning/lattice.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <utility>

namespace vantage::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The grid vector of each heading: a translation by it moves the body exactly along it.
constexpr std::array<std::array<int, 2>, Lattice::kHeadings> kVec = {{{1, 0},
                                                                      {3, 1},
                                                                      {2, 1},
                                                                      {3, 2},
                                                                      {1, 1},
                                                                      {2, 3},
                                                                      {1, 2},
                                                                      {1, 3},
                                                                      {0, 1},
                                                                      {-1, 3},
                                                                      {-1, 2},
                                                                      {-2, 3},
                                                                      {-1, 1},
                                                                      {-3, 2},
                                                                      {-2, 1},
                                                                      {-3, 1}}};

// The turn from heading a to heading b the short way round (the box is the same at θ + 180°).
double halfTurn(double a, double b) {
  double d = std::fmod(b - a, kPi);
  if (d > 0.5 * kPi) d -= kPi;
  if (d < -0.5 * kPi) d += kPi;
  return d;
}

}  // namespace

double Lattice::headingAngle(int k) {
  const auto& v = kVec[static_cast<std::size_t>(((k % kHeadings) + kHeadings) % kHeadings)];
  return std::atan2(static_cast<double>(v[1]), static_cast<double>(v[0]));
}

int Lattice::nearestHeading(double yaw) {
  int best = 0;
  double best_d = kInf;
  for (int k = 0; k < kHeadings; ++k) {
    const double d = std::abs(halfTurn(yaw, headingAngle(k)));
    if (d < best_d - 1e-12) {
      best_d = d;
      best = k;
    }
  }
  return best;
}

Lattice::Lattice(const PlanningGrid& grid, const LatticeBody& body, const Vec2& lo, const Vec2& hi,
                 const Vec2& origin)
    : grid_(grid), body_(body), res_(grid.resolution()), origin_(origin) {
  i0_ = static_cast<int>(std::ceil((lo.x() - origin.x()) / res_ - 1e-9));
  j0_ = static_cast<int>(std::ceil((lo.y() - origin.y()) / res_ - 1e-9));
  nx_ = std::max(0, static_cast<int>(std::floor((hi.x() - origin.x()) / res_ + 1e-9)) - i0_ + 1);
  ny_ = std::max(0, static_cast<int>(std::floor((hi.y() - origin.y()) / res_ + 1e-9)) - j0_ + 1);
  const auto base = grid.columnOf(origin);
  base_ix_ = base[0];
  base_iy_ = base[1];
  // The body's kernel per heading, for a box centred where the origin stands in its column.
  const Vec2 frac = origin - grid.columnCenter(base[0], base[1]);
  const double hx = body.half_length_m, hy = body.half_width_m, h = 0.5 * res_;
  const double grow = body.clearance_cost > 0.0 ? std::max(0.0, body.clearance_m) : 0.0;
  const int r = static_cast<int>(std::ceil((std::hypot(hx + grow, hy + grow) + res_) / res_));
  int reach = 0;
  // The columns a box of half sizes bx, by at each heading touches.
  auto boxKernel = [&](double bx, double by, std::vector<std::vector<std::array<int, 2>>>& out) {
    out.assign(kHeadings, {});
    for (int k = 0; k < kHeadings; ++k) {
      const double a = headingAngle(k);
      const double c = std::cos(a), s = std::sin(a), ac = std::abs(c), as = std::abs(s);
      const double ex = ac * bx + as * by, ey = as * bx + ac * by, sq = (ac + as) * h;
      for (int cy = -r; cy <= r; ++cy) {
        for (int cx = -r; cx <= r; ++cx) {
          const Vec2 d = res_ * Vec2(cx, cy) - frac;
          const double along = c * d.x() + s * d.y(), across = -s * d.x() + c * d.y();
          // Separating axes of the oriented box and the column's square; or the column's centre
          // within half a cell of the box along its own axes, the SAESM's test (a turned box's
          // corners reach beyond the square test there).
          if ((std::abs(along) <= bx + sq && std::abs(across) <= by + sq &&
               std::abs(d.x()) <= ex + h && std::abs(d.y()) <= ey + h) ||
              (std::abs(along) <= bx + h && std::abs(across) <= by + h)) {
            out[static_cast<std::size_t>(k)].push_back({cx, cy});
            reach = std::max({reach, std::abs(cx), std::abs(cy)});
          }
        }
      }
    }
  };
  boxKernel(hx, hy, kernel_);
  if (grow > 0.0) {
    // The grown box's columns less the box's own (a subset: the tests grow with the box), so
    // that roomy() tests only the ring beyond a state free() has already found clear.
    boxKernel(hx + grow, hy + grow, roomy_ring_);
    for (int k = 0; k < kHeadings; ++k) {
      auto& ring = roomy_ring_[static_cast<std::size_t>(k)];
      const auto& own = kernel_[static_cast<std::size_t>(k)];
      std::erase_if(ring, [&](const std::array<int, 2>& c) {
        return std::find(own.begin(), own.end(), c) != own.end();
      });
    }
  }
  // The turn from heading k to k + 1: the columns the box sweeps strictly between the two (a
  // corner sweeps an arc beyond both end boxes), by the SAESM's centre test, at 1° or finer.
  turn_kernel_.resize(kHeadings);
  for (int k = 0; k < kHeadings; ++k) {
    const double a0 = headingAngle(k);
    const double span = std::abs(halfTurn(a0, headingAngle(k + 1)));
    const int n = std::max(2, static_cast<int>(std::ceil(span / (kPi / 180.0))));
    auto& out = turn_kernel_[static_cast<std::size_t>(k)];
    for (int cy = -r; cy <= r; ++cy) {
      for (int cx = -r; cx <= r; ++cx) {
        const Vec2 d = res_ * Vec2(cx, cy) - frac;
        for (int t = 1; t < n; ++t) {
          const double a = a0 + span * t / n;
          const double c = std::cos(a), s = std::sin(a);
          if (std::abs(c * d.x() + s * d.y()) <= hx + h + 1e-9 &&
              std::abs(-s * d.x() + c * d.y()) <= hy + h + 1e-9) {
            out.push_back({cx, cy});
            reach = std::max({reach, std::abs(cx), std::abs(cy)});
            break;
          }
        }
      }
    }
  }
  bx0_ = base_ix_ + i0_ - reach;
  by0_ = base_iy_ + j0_ - reach;
  bnx_ = nx_ + 2 * reach;
  bny_ = ny_ + 2 * reach;
  bad_.assign(static_cast<std::size_t>(bnx_) * static_cast<std::size_t>(bny_), 0);
  forced_.assign(bad_.size(), 0);
  const std::size_t n = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_) * kHeadings;
  state_.assign(n, 0);
  turn_state_.assign(n, 0);
  roomy_state_.assign(n, 0);
  cost_.assign(n, kInf);
}

void Lattice::block(const std::vector<std::array<int, 2>>& columns) {
  for (const auto& c : columns) {
    const int x = c[0] - bx0_, y = c[1] - by0_;
    if (x < 0 || y < 0 || x >= bnx_ || y >= bny_) continue;
    const std::size_t b =
        static_cast<std::size_t>(y) * static_cast<std::size_t>(bnx_) + static_cast<std::size_t>(x);
    bad_[b] = 2;
    forced_[b] = 1;
  }
  std::fill(state_.begin(), state_.end(), 0);
  std::fill(turn_state_.begin(), turn_state_.end(), 0);
  std::fill(roomy_state_.begin(), roomy_state_.end(), 0);
}

std::optional<std::array<int, 2>> Lattice::cellOf(const Vec2& p) const {
  const int i = static_cast<int>(std::lround((p.x() - origin_.x()) / res_)) - i0_;
  const int j = static_cast<int>(std::lround((p.y() - origin_.y()) / res_)) - j0_;
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return std::nullopt;
  return std::array<int, 2>{i, j};
}

bool Lattice::free(int i, int j, int k) {
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return false;
  std::uint8_t& st = state_[index(i, j, k)];
  if (st) return st == 1;
  const bool ok = clear(i, j, kernel_[static_cast<std::size_t>(k)]);
  st = ok ? 1 : 2;
  return ok;
}

bool Lattice::turnFree(int i, int j, int k, int nk) {
  // The turn k → k + 1 and its reverse sweep the same columns: kept under the lower heading
  // (mod the 16; heading 15 turns on to 0, the box at 180°).
  const int lo = nk == (k + 1) % kHeadings ? k : nk;
  std::uint8_t& st = turn_state_[index(i, j, lo)];
  if (st) return st == 1;
  const bool ok = clear(i, j, turn_kernel_[static_cast<std::size_t>(lo)]);
  st = ok ? 1 : 2;
  return ok;
}

bool Lattice::roomy(int i, int j, int k) {
  if (roomy_ring_.empty()) return true;
  std::uint8_t& st = roomy_state_[index(i, j, k)];
  if (st) return st == 1;
  const bool ok = free(i, j, k) && clear(i, j, roomy_ring_[static_cast<std::size_t>(k)]);
  st = ok ? 1 : 2;
  return ok;
}

double Lattice::moveCost(int i, int j, int k, const Move& m) {
  if (roomy_ring_.empty()) return m.cost_s;
  const bool room = roomy(i, j, k) && roomy(i + m.di, j + m.dj, k + m.dk);
  return room ? m.cost_s : m.cost_s * (1.0 + body_.clearance_cost);
}

bool Lattice::clear(int i, int j, const std::vector<std::array<int, 2>>& kernel) {
  const int cx = base_ix_ + i0_ + i, cy = base_iy_ + j0_ + j;
  for (const auto& o : kernel) {
    const int x = cx + o[0], y = cy + o[1];
    std::uint8_t& b = bad_[static_cast<std::size_t>(y - by0_) * static_cast<std::size_t>(bnx_) +
                           static_cast<std::size_t>(x - bx0_)];
    if (!b) {
      const bool blocked = !grid_.inBounds2(x, y) || grid_.columnOccupied(x, y) ||
                           (body_.known_only && !grid_.columnKnownFree(x, y));
      b = blocked ? 2 : 1;
    }
    if (b == 2) return false;
  }
  return true;
}

void Lattice::countBlockers(int i, int j, int k, Misfit& out) const {
  const int cx = base_ix_ + i0_ + i, cy = base_iy_ + j0_ + j;
  out.occupied = out.unknown = out.blocked = 0;
  for (const auto& o : kernel_[static_cast<std::size_t>(k)]) {
    const int x = cx + o[0], y = cy + o[1];
    if (!grid_.inBounds2(x, y) || grid_.columnOccupied(x, y)) {
      ++out.occupied;
    } else if (forced_[static_cast<std::size_t>(y - by0_) * static_cast<std::size_t>(bnx_) +
                       static_cast<std::size_t>(x - bx0_)]) {
      ++out.blocked;
    } else if (body_.known_only && !grid_.columnKnownFree(x, y)) {
      ++out.unknown;
    }
  }
}

Lattice::Misfit Lattice::misfit() const {
  Misfit out;
  int fewest = std::numeric_limits<int>::max();
  for (const std::uint32_t cell : goal_cells_) {
    const int i = static_cast<int>(cell % static_cast<std::uint32_t>(nx_));
    const int j = static_cast<int>(cell / static_cast<std::uint32_t>(nx_));
    bool fits = false;
    for (int k = 0; k < kHeadings && !fits; ++k) {
      Misfit here;
      countBlockers(i, j, k, here);
      const int n = here.occupied + here.unknown + here.blocked;
      fits = n == 0;
      if (n < fewest) {
        fewest = n;
        out.p = point(i, j);
        out.yaw = headingAngle(k);
        out.occupied = here.occupied;
        out.unknown = here.unknown;
        out.blocked = here.blocked;
      }
    }
    out.fits += fits ? 1 : 0;
  }
  return out;
}

std::optional<Lattice::Misfit> Lattice::misfitAt(const Vec2& p, double yaw) const {
  const auto cell = cellOf(p);
  if (!cell) return std::nullopt;
  Misfit out;
  const int k = nearestHeading(yaw);
  countBlockers((*cell)[0], (*cell)[1], k, out);
  out.p = point((*cell)[0], (*cell)[1]);
  out.yaw = headingAngle(k);
  out.fits = out.occupied + out.unknown + out.blocked == 0 ? 1 : 0;
  return out;
}

std::vector<Lattice::Move> Lattice::moves(int k) const {
  std::vector<Move> out;
  const auto& v = kVec[static_cast<std::size_t>(k)];
  const double len = res_ * std::hypot(v[0], v[1]);
  const double along = len / std::max(1e-3, body_.speed_mps);
  out.push_back({v[0], v[1], 0, along});
  out.push_back({-v[0], -v[1], 0, along});
  if (body_.sideways && body_.lateral_speed_mps > 0.0) {
    const double across = len / body_.lateral_speed_mps;
    out.push_back({-v[1], v[0], 0, across});
    out.push_back({v[1], -v[0], 0, across});
  }
  const double w = std::max(1e-3, body_.turn_rate_radps);
  const int up = (k + 1) % kHeadings, down = (k + kHeadings - 1) % kHeadings;
  out.push_back({0, 0, up - k, std::abs(halfTurn(headingAngle(k), headingAngle(up))) / w});
  out.push_back({0, 0, down - k, std::abs(halfTurn(headingAngle(k), headingAngle(down))) / w});
  return out;
}

void Lattice::run() {
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  std::fill(cost_.begin(), cost_.end(), kInf);
  for (std::uint32_t cell : goal_cells_) {
    const int i = static_cast<int>(cell % static_cast<std::uint32_t>(nx_));
    const int j = static_cast<int>(cell / static_cast<std::uint32_t>(nx_));
    for (int k = 0; k < kHeadings; ++k) {
      if (!free(i, j, k)) continue;
      const double c0 = seed_[cell];
      cost_[index(i, j, k)] = c0;
      queue.push({c0, static_cast<std::uint32_t>(index(i, j, k))});
    }
  }
  std::array<std::vector<Move>, kHeadings> table;
  for (int k = 0; k < kHeadings; ++k) table[static_cast<std::size_t>(k)] = moves(k);
  while (!queue.empty()) {
    const auto [c, id] = queue.top();
    queue.pop();
    if (c > cost_[id]) continue;
    const int k = static_cast<int>(id % kHeadings);
    const std::uint32_t cell = id / kHeadings;
    const int i = static_cast<int>(cell % static_cast<std::uint32_t>(nx_));
    const int j = static_cast<int>(cell / static_cast<std::uint32_t>(nx_));
    for (const Move& m : table[static_cast<std::size_t>(k)]) {
      const int ni = i + m.di, nj = j + m.dj, nk = k + m.dk;
      if (!free(ni, nj, nk) || (m.dk != 0 && !turnFree(i, j, k, nk))) continue;
      const std::size_t nid = index(ni, nj, nk);
      const double nc = c + moveCost(i, j, k, m);
      if (nc < cost_[nid]) {
        cost_[nid] = nc;
        queue.push({nc, static_cast<std::uint32_t>(nid)});
      }
    }
  }
}

double Lattice::cost(int i, int j) const {
  double best = kInf;
  for (int k = 0; k < kHeadings; ++k) best = std::min(best, cost(i, j, k));
  return best;
}

std::optional<LatticePath> Lattice::pathFrom(const Vec2& p, double yaw, bool can_turn) {
  const auto cell = cellOf(p);
  if (!cell) return std::nullopt;
  int i = (*cell)[0], j = (*cell)[1];
  const double w = std::max(1e-3, body_.turn_rate_radps);
  int k = nearestHeading(yaw);
  if (can_turn) {
    double best = kInf;
    for (int kk = 0; kk < kHeadings; ++kk) {
      const double c = cost(i, j, kk) + std::abs(halfTurn(yaw, headingAngle(kk))) / w;
      if (c < best - 1e-12) {
        best = c;
        k = kk;
      }
    }
  }
  if (!std::isfinite(cost(i, j, k))) return std::nullopt;
  LatticePath out;
  out.start = p;
  out.start_yaw = yaw;
  out.cost_s = cost(i, j, k);
  std::array<std::vector<Move>, kHeadings> table;
  for (int kk = 0; kk < kHeadings; ++kk) table[static_cast<std::size_t>(kk)] = moves(kk);
  // Descend the costs; a run of translations by the same move is one step.
  int run_di = 0, run_dj = 0;
  bool in_run = false;
  double turned = 0.0;  // the turn since the last step, signed, as the lattice makes it
  double step_yaw = headingAngle(k);
  // Down to a goal state whose cost is its own seed (0 for a plain goal).
  auto at_goal = [&](int ii, int jj, int kk) {
    const double s = seed_[static_cast<std::size_t>(jj * nx_ + ii)];
    return s < kNoSeed && cost(ii, jj, kk) >= s - 1e-12;
  };
  for (int guard = 0; !at_goal(i, j, k); ++guard) {
    if (guard > nx_ * ny_ * kHeadings) return std::nullopt;
    const double here = cost(i, j, k);
    const Move* best = nullptr;
    double best_c = kInf;
    for (const Move& m : table[static_cast<std::size_t>(k)]) {
      const int ni = i + m.di, nj = j + m.dj, nk = k + m.dk;
      if (ni < 0 || nj < 0 || ni >= nx_ || nj >= ny_) continue;
      const double c = cost(ni, nj, nk);
      if (!(c < here)) continue;
      if (m.dk != 0 && !turnFree(i, j, k, nk)) continue;
      const double mc = moveCost(i, j, k, m);
      if (mc + c < best_c - 1e-12) {
        best_c = mc + c;
        best = &m;
      }
    }
    if (!best) return std::nullopt;
    if (best->dk != 0) {
      if (in_run) {
        out.steps.push_back({point(i, j), step_yaw});
        in_run = false;
      }
      turned += halfTurn(headingAngle(k), headingAngle(k + best->dk));
      k += best->dk;
      continue;
    }
    if (in_run && (best->di != run_di || best->dj != run_dj)) {
      out.steps.push_back({point(i, j), step_yaw});
      in_run = false;
    }
    if (!in_run) {
      // The follower turns the short way round (mod 180°): that must be the lattice's way too.
      if (std::abs(turned) > 0.5 * kPi + 1e-9) return std::nullopt;
      turned = 0.0;
      step_yaw = headingAngle(k);
      run_di = best->di;
      run_dj = best->dj;
      in_run = true;
    }
    out.length_m += res_ * std::hypot(best->di, best->dj);
    i += best->di;
    j += best->dj;
  }
  if (in_run) out.steps.push_back({point(i, j), step_yaw});
  if (out.steps.empty()) out.steps.push_back({point(i, j), headingAngle(k)});
  return out;
}

}  // namespace vantage::planning
