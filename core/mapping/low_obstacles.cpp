// The low-obstacle layer (see low_obstacles.h).
#include "core/mapping/low_obstacles.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vantage::mapping {
namespace {

float logit(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

}  // namespace

LowObstacleSet::LowObstacleSet(double resolution_m, double floor_z_m, std::uint64_t version,
                               std::vector<std::int64_t> sorted_packed)
    : res_(resolution_m),
      floor_z_m_(floor_z_m),
      version_(version),
      packed_(std::move(sorted_packed)) {}

bool LowObstacleSet::blocked(int ix, int iy) const {
  return !packed_.empty() &&
         std::binary_search(packed_.begin(), packed_.end(), ColumnKey{ix, iy}.packed());
}

ColumnKey LowObstacleSet::columnOf(const Vec2& W_p) const {
  return {static_cast<int>(std::floor(W_p.x() / res_)),
          static_cast<int>(std::floor(W_p.y() / res_))};
}

LowObstacleMap::LowObstacleMap(const LowObstacleConfig& config, double resolution_m,
                               double ground_clearance_m)
    : config_(config),
      res_(resolution_m),
      inv_res_(1.0 / resolution_m),
      min_h_(config.resolvedMinHeight(ground_clearance_m)),
      max_h_(config.max_height_m),
      l_hit_(logit(config.prob_hit)),
      l_miss_(logit(config.prob_miss)),
      l_min_(logit(config.clamp_min)),
      l_max_(logit(config.clamp_max)),
      set_(std::make_shared<const LowObstacleSet>(resolution_m, config.floor_z_m, 0,
                                                  std::vector<std::int64_t>{})) {
  const int half = static_cast<int>(std::ceil((config_.max_range_m + 1.0) * inv_res_));
  win_n_ = 2 * half + 1;
  window_.assign(static_cast<std::size_t>(win_n_) * static_cast<std::size_t>(win_n_), Tally{});
}

void LowObstacleMap::mark(int ix, int iy, bool hit) {
  const int lx = ix - win_x0_, ly = iy - win_y0_;
  if (lx < 0 || ly < 0 || lx >= win_n_ || ly >= win_n_) return;
  const std::int32_t i = ly * win_n_ + lx;
  Tally& w = window_[static_cast<std::size_t>(i)];
  if (w.hits == 0 && w.misses == 0) touched_.push_back(i);
  std::uint16_t& n = hit ? w.hits : w.misses;
  if (n < std::numeric_limits<std::uint16_t>::max()) ++n;
}

std::size_t LowObstacleMap::integrate(std::span<const Vec3f> W_origins,
                                      std::span<const Vec3f> W_points) {
  const std::size_t n = std::min(W_origins.size(), W_points.size());
  if (!enabled() || n == 0) return 0;
  const double zlo = config_.floor_z_m + min_h_, zhi = config_.floor_z_m + max_h_;
  const float zhi_f = static_cast<float>(zhi) + 1e-6f;  // conservative: the exact test follows
  const double range2 = config_.max_range_m * config_.max_range_m;
  const int half = win_n_ / 2;
  win_x0_ = static_cast<int>(std::floor(W_origins[0].x() * inv_res_)) - half;
  win_y0_ = static_cast<int>(std::floor(W_origins[0].y() * inv_res_)) - half;
  touched_.clear();
  auto col = [&](double v) { return static_cast<int>(std::floor(v * inv_res_)); };

  for (std::size_t i = 0; i < n; ++i) {
    // A straight ray from above the band to above it never dips into it (most returns).
    if (W_points[i].z() >= zhi_f && W_origins[i].z() >= zhi_f) continue;
    const Vec3 o = W_origins[i].cast<double>(), p = W_points[i].cast<double>();
    if (p.z() >= zhi && o.z() >= zhi) continue;
    const Vec3 d = p - o;
    if (d.x() * d.x() + d.y() * d.y() > range2) continue;
    // The part of the ray inside the band, as parameters [t0, t1] of o + t d.
    double t0 = 0.0, t1 = 1.0;
    if (std::abs(d.z()) > 1e-9) {
      const double ta = (zlo - o.z()) / d.z(), tb = (zhi - o.z()) / d.z();
      t0 = std::max(0.0, std::min(ta, tb));
      t1 = std::min(1.0, std::max(ta, tb));
    } else if (o.z() < zlo || o.z() >= zhi) {
      continue;
    }
    if (t0 > t1) continue;
    const bool hit = p.z() >= zlo && p.z() < zhi;
    const int ex = col(p.x()), ey = col(p.y());
    if (hit) mark(ex, ey, true);
    // The columns the ray crossed inside the band without a return (the end's own column when
    // the return is in it is a hit, not a miss).
    // A 2D DDA over the columns from a to b.
    const double ax = o.x() + t0 * d.x(), ay = o.y() + t0 * d.y();
    const double dx = (t1 - t0) * d.x(), dy = (t1 - t0) * d.y();
    int cx = col(ax), cy = col(ay);
    const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    // Parameters (0 at a, 1 at b) of the next x and y column edges, and per column step.
    const double step_x = dx != 0.0 ? res_ / std::abs(dx) : kInf;
    const double step_y = dy != 0.0 ? res_ / std::abs(dy) : kInf;
    double next_x =
        dx != 0.0 ? ((sx > 0 ? (cx + 1) * res_ - ax : ax - cx * res_) / std::abs(dx)) : kInf;
    double next_y =
        dy != 0.0 ? ((sy > 0 ? (cy + 1) * res_ - ay : ay - cy * res_) / std::abs(dy)) : kInf;
    for (int guard = 0; guard < 4 * win_n_; ++guard) {
      if (!(hit && cx == ex && cy == ey)) mark(cx, cy, false);
      if (next_x > 1.0 && next_y > 1.0) break;
      if (next_x < next_y) {
        cx += sx;
        next_x += step_x;
      } else {
        cy += sy;
        next_y += step_y;
      }
    }
  }

  // Each column once per sweep, with all its returns and crossings.
  std::size_t changed = 0;
  std::vector<std::int64_t> blocked;
  bool have_blocked = false;
  for (const std::int32_t i : touched_) {
    Tally& w = window_[static_cast<std::size_t>(i)];
    const ColumnKey k{win_x0_ + i % win_n_, win_y0_ + i / win_n_};
    Cell& c = cells_[k.packed()];
    c.logodds = std::clamp(c.logodds + w.hits * l_hit_ + w.misses * l_miss_, l_min_, l_max_);
    if (w.hits > 0 && c.hit_sweeps < 255) ++c.hit_sweeps;
    w = Tally{};
    const bool now_blocked = c.logodds > 0.0f && c.hit_sweeps >= config_.min_hit_sweeps;
    if (now_blocked == c.blocked) continue;
    c.blocked = now_blocked;
    if (!have_blocked) {
      blocked = set_->packed();
      have_blocked = true;
    }
    const auto it = std::lower_bound(blocked.begin(), blocked.end(), k.packed());
    if (now_blocked) {
      blocked.insert(it, k.packed());
    } else {
      blocked.erase(it);
    }
    ++changed;
  }
  touched_.clear();
  if (changed > 0) {
    set_ = std::make_shared<const LowObstacleSet>(res_, config_.floor_z_m, set_->version() + 1,
                                                  std::move(blocked));
  }
  return changed;
}

std::pair<float, int> LowObstacleMap::evidence(const ColumnKey& k) const {
  const auto it = cells_.find(k.packed());
  if (it == cells_.end()) return {0.0f, 0};
  return {it->second.logodds, it->second.hit_sweeps};
}

}  // namespace vantage::mapping
