// Safe Aggressive Exploration State Machine (see saesm.h).
#include "core/planning/saesm.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace vantage::planning {

const char* toString(SaesmState s) {
  switch (s) {
    case SaesmState::Exploring:
      return "exploring";
    case SaesmState::Executing:
      return "executing";
    case SaesmState::Recovering:
      return "recovering";
  }
  return "?";
}

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::Path:
      return "path";
    case PlanStatus::NoPath:
      return "no_path";
    case PlanStatus::Complete:
      return "complete";
    case PlanStatus::Wait:
      return "wait";
  }
  return "?";
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

double pathLength(const std::vector<Vec2>& p) {
  double l = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

}  // namespace

Saesm::Saesm(const SaesmConfig& config, const RobotProfile& robot)
    : config_(config), robot_(robot) {
  front_m_ = 0.5 * robot_.length_m + config_.safe_distance_m;
}

void Saesm::onPlan(const Plan& plan) {
  pending_ = plan;
  has_plan_ = true;
}

void Saesm::transition(SaesmState to, TimeNs now, std::string reason, SaesmOutput& out) {
  out.events.push_back(SaesmEvent{now, state_, to, std::move(reason)});
  if (to == SaesmState::Recovering && state_ != SaesmState::Recovering) ++recoveries_;
  state_ = to;
  stalled_since_ = -1;
  reject_reported_ = false;
}

void Saesm::recordTrail(const Pose2& robot) {
  const Vec2 p(robot.x, robot.y);
  if (!trail_.empty() && (trail_.back() - p).norm() < config_.trail_spacing_m) return;
  // A legged base that moved across its heading (more than 45° off it either way) stepped
  // sideways; a wheeled one always moves along it.
  double yaw = kNaN;
  if (!trail_.empty() && robot_.lateral_speed_max_mps > 0.0) {
    const Vec2 d = p - trail_.back();
    const double off = std::abs(wrapAngle(std::atan2(d.y(), d.x()) - robot.yaw));
    if (off > 0.25 * kPi && off < 0.75 * kPi) yaw = robot.yaw;
  }
  trail_.push_back(p);
  trail_yaw_.push_back(yaw);
  const std::size_t keep =
      static_cast<std::size_t>(config_.trail_length_m / config_.trail_spacing_m) + 1;
  while (trail_.size() > keep) {
    trail_.pop_front();
    trail_yaw_.pop_front();
  }
}

void Saesm::buildCorridor(Corridor& c, const std::vector<Vec2>& path,
                          const mapping::OccupancyMap& map, const Pose2& robot, bool turns,
                          double margin_m, const std::vector<double>& yaw) {
  if (margin_m < 0.0) margin_m = config_.safe_distance_m;
  const double res = map.resolution();
  res_ = res;
  band_lo_ =
      static_cast<int>(std::ceil((config_.floor_z_m + config_.obstacle_min_height_m) / res - 1e-6));
  band_hi_ = std::max(
      band_lo_, static_cast<int>(std::floor((config_.floor_z_m + robot_.height_m) / res - 1e-6)));
  const int band = band_hi_ - band_lo_ + 1;
  min_free_cells_ =
      config_.verified_free_fraction <= 0.0
          ? 0
          : std::max(1, static_cast<int>(std::ceil(config_.verified_free_fraction * band - 1e-9)));
  c = Corridor{};
  c.path = path;
  if (yaw.size() == path.size() &&
      std::any_of(yaw.begin(), yaw.end(), [](double y) { return std::isfinite(y); }))
    c.yaw = yaw;
  c.s.assign(path.size(), 0.0);
  for (std::size_t i = 1; i < path.size(); ++i)
    c.s[i] = c.s[i - 1] + (path[i] - path[i - 1]).norm();
  // Columns count by their centres; the planner inflates by a cell more than these, so that a
  // path it found clear is clear here too.
  const double half_w = 0.5 * robot_.width_m + margin_m;
  const double front = front_m_ - config_.safe_distance_m + margin_m;
  const double turn = std::hypot(0.5 * robot_.length_m, 0.5 * robot_.width_m) + margin_m;
  auto add = [&](int x, int y, double s) {
    auto [it, inserted] = c.columns.try_emplace(columnKey(x, y));
    if (inserted) {
      it->second.x = x;
      it->second.y = y;
    }
    if (inserted || s < it->second.s) it->second.s = s;
  };
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Vec2 a = path[i], b = path[i + 1];
    const double len = (b - a).norm();
    const Vec2 u = len > 1e-9 ? Vec2((b - a) / len) : Vec2(1, 0);
    const Vec2 lo = a.cwiseMin(b) - Vec2::Constant(front + half_w);
    const Vec2 hi = a.cwiseMax(b) + Vec2::Constant(front + half_w);
    if (!c.yaw.empty() && std::isfinite(c.yaw[i + 1])) {
      // Stepped sideways: the body box (front and half_w about its centre) holding the heading,
      // swept from a to b. A column is needed from the first point of the step whose box
      // holds its centre: in the box frame each axis bounds the step's fraction t.
      const double cy = std::cos(c.yaw[i + 1]), sy = std::sin(c.yaw[i + 1]);
      const Vec2 ub(cy * (b - a).x() + sy * (b - a).y(), -sy * (b - a).x() + cy * (b - a).y());
      for (int y = static_cast<int>(std::floor(lo.y() / res));
           y <= static_cast<int>(std::floor(hi.y() / res)); ++y) {
        for (int x = static_cast<int>(std::floor(lo.x() / res));
             x <= static_cast<int>(std::floor(hi.x() / res)); ++x) {
          const Vec2 d = Vec2((x + 0.5) * res, (y + 0.5) * res) - a;
          const Vec2 db(cy * d.x() + sy * d.y(), -sy * d.x() + cy * d.y());
          double t0 = 0.0, t1 = 1.0;
          for (int axis = 0; axis < 2 && t0 <= t1; ++axis) {
            const double half = axis == 0 ? front : half_w;
            if (std::abs(ub[axis]) < 1e-12) {
              if (std::abs(db[axis]) > half) t0 = 2.0;
              continue;
            }
            const double ta = (db[axis] - half) / ub[axis], tb = (db[axis] + half) / ub[axis];
            t0 = std::max(t0, std::min(ta, tb));
            t1 = std::min(t1, std::max(ta, tb));
          }
          if (t0 <= t1) add(x, y, c.s[i] + t0 * len);
        }
      }
      continue;
    }
    for (int y = static_cast<int>(std::floor(lo.y() / res));
         y <= static_cast<int>(std::floor(hi.y() / res)); ++y) {
      for (int x = static_cast<int>(std::floor(lo.x() / res));
           x <= static_cast<int>(std::floor(hi.x() / res)); ++x) {
        const Vec2 q((x + 0.5) * res, (y + 0.5) * res);
        const Vec2 d = q - a;
        const double along = d.dot(u);
        const double lateral = std::abs(d.x() * u.y() - d.y() * u.x());
        // Driving forward the body sweeps ahead of each vertex only; behind the start is where
        // the robot already is, and at later vertices the turning circle below covers it.
        if (lateral > half_w || along < 0.0 || along > len + (i + 2 == path.size() ? front : 0.0)) {
          continue;
        }
        add(x, y, c.s[i] + std::clamp(along, 0.0, len));
      }
    }
  }
  // Where the path turns the robot turns on the spot: its whole turning circle is needed.
  const double straight = std::cos(config_.straight_turn_deg * kPi / 180.0);
  for (std::size_t i = 1; turns && i + 1 < path.size(); ++i) {
    const Vec2 v = path[i];
    const Vec2 in = v - path[i - 1], out = path[i + 1] - v;
    if (config_.straight_turn_deg > 0.0 && in.norm() > 1e-9 && out.norm() > 1e-9 &&
        in.normalized().dot(out.normalized()) >= straight - 1e-12)
      continue;  // (nearly) straight on: driven through, not turned at
    if (!c.yaw.empty() && std::isfinite(c.yaw[i]) && std::isfinite(c.yaw[i + 1])) {
      // Between two held headings (a sideways step, or a lattice path's steps): the same one,
      // no turn; else the body box turns on the spot the short way round (mod 180°, the box is
      // symmetric), which needs every column it sweeps, not the whole turning circle.
      double d = std::fmod(c.yaw[i + 1] - c.yaw[i], kPi);
      if (d > 0.5 * kPi) d -= kPi;
      if (d < -0.5 * kPi) d += kPi;
      if (std::abs(d) < 1e-9) continue;
      const int n = std::max(1, static_cast<int>(std::ceil(std::abs(d) / (2.0 * kPi / 180.0))));
      const int r = static_cast<int>(std::ceil(turn / res));
      const int vx = static_cast<int>(std::floor(v.x() / res)),
                vy = static_cast<int>(std::floor(v.y() / res));
      for (int y = vy - r; y <= vy + r; ++y) {
        for (int x = vx - r; x <= vx + r; ++x) {
          const Vec2 q = Vec2((x + 0.5) * res, (y + 0.5) * res) - v;
          for (int k = 0; k <= n; ++k) {
            const double a = c.yaw[i] + d * k / n;
            const double along = std::cos(a) * q.x() + std::sin(a) * q.y();
            const double across = -std::sin(a) * q.x() + std::cos(a) * q.y();
            if (std::abs(along) <= front && std::abs(across) <= half_w) {
              add(x, y, c.s[i]);
              break;
            }
          }
        }
      }
      continue;
    }
    const int r = static_cast<int>(std::ceil(turn / res));
    const int vx = static_cast<int>(std::floor(v.x() / res)),
              vy = static_cast<int>(std::floor(v.y() / res));
    for (int y = vy - r; y <= vy + r; ++y) {
      for (int x = vx - r; x <= vx + r; ++x) {
        if ((Vec2((x + 0.5) * res, (y + 0.5) * res) - v).norm() <= turn) add(x, y, c.s[i]);
      }
    }
  }
  // Band counts from the map.
  for (auto& [key, col] : c.columns) {
    const int x = static_cast<int>(static_cast<std::int32_t>(key >> 32));
    const int y = static_cast<int>(static_cast<std::int32_t>(key & 0xffffffffu));
    for (int z = band_lo_; z <= band_hi_; ++z) {
      const auto st = map.state(mapping::CellKey(x, y, z));
      col.occupied += st == mapping::Occupancy::Occupied;
      col.free += st == mapping::Occupancy::Free;
    }
    col.low = low_ && low_->blocked(x, y);
    col.occupied += col.low;
  }
  c.low_version = low_ ? low_->version() : 0;
  // Under the robot and along where it drove the body itself proved the space free; so is the
  // start area the sensor cannot see (the planner assumes the same).
  const double cy = std::cos(robot.yaw), sy = std::sin(robot.yaw);
  for (auto& [key, col] : c.columns) {
    const int x = static_cast<int>(static_cast<std::int32_t>(key >> 32));
    const int y = static_cast<int>(static_cast<std::int32_t>(key & 0xffffffffu));
    const Vec2 q((x + 0.5) * res, (y + 0.5) * res);
    const Vec2 d = q - Vec2(robot.x, robot.y);
    const double u = cy * d.x() + sy * d.y(), v = -sy * d.x() + cy * d.y();
    if (std::abs(u) <= 0.5 * robot_.length_m && std::abs(v) <= 0.5 * robot_.width_m)
      col.driven = true;
    if (has_start_ && (q - start_).norm() <= config_.start_free_radius_m) col.driven = true;
  }
  auto markDriven = [&](const Vec2& p) {
    const double r = 0.5 * robot_.width_m;
    const int rr = static_cast<int>(std::ceil(r / res));
    const int px = static_cast<int>(std::floor(p.x() / res)),
              py = static_cast<int>(std::floor(p.y() / res));
    for (int y = py - rr; y <= py + rr; ++y) {
      for (int x = px - rr; x <= px + rr; ++x) {
        if ((Vec2((x + 0.5) * res, (y + 0.5) * res) - p).norm() > r) continue;
        const auto it = c.columns.find(columnKey(x, y));
        if (it != c.columns.end()) it->second.driven = true;
      }
    }
  };
  for (const Vec2& t : trail_) markDriven(t);
  c.backward.clear();
  for (const auto& [key, col] : c.columns) c.backward.push_back(&col);
  std::sort(c.backward.begin(), c.backward.end(),
            [](const Column* a, const Column* b) { return a->s > b->s; });
  c.map_version = map.version();
  c.valid = path.size() >= 2;
}

void Saesm::syncCorridor(Corridor& c, const mapping::OccupancyMap& map) {
  if (!c.valid) return;
  const std::uint64_t low_version = low_ ? low_->version() : 0;
  if (low_version != c.low_version) {
    for (auto& [key, col] : c.columns) {
      const int x = static_cast<int>(static_cast<std::int32_t>(key >> 32));
      const int y = static_cast<int>(static_cast<std::int32_t>(key & 0xffffffffu));
      const bool low = low_ && low_->blocked(x, y);
      col.occupied += static_cast<int>(low) - static_cast<int>(col.low);
      col.low = low;
    }
    c.low_version = low_version;
  }
  if (map.version() == c.map_version) return;
  changes_.clear();
  if (!map.changesSince(c.map_version, changes_)) {
    // The journal no longer reaches back: recount every column.
    for (auto& [key, col] : c.columns) {
      const int x = static_cast<int>(static_cast<std::int32_t>(key >> 32));
      const int y = static_cast<int>(static_cast<std::int32_t>(key & 0xffffffffu));
      col.occupied = col.low ? 1 : 0;
      col.free = 0;
      for (int z = band_lo_; z <= band_hi_; ++z) {
        const auto st = map.state(mapping::CellKey(x, y, z));
        col.occupied += st == mapping::Occupancy::Occupied;
        col.free += st == mapping::Occupancy::Free;
      }
    }
  } else {
    for (const mapping::CellChange& ch : changes_) {
      if (ch.key.z() < band_lo_ || ch.key.z() > band_hi_) continue;
      const auto it = c.columns.find(columnKey(ch.key.x(), ch.key.y()));
      if (it == c.columns.end()) continue;
      Column& col = it->second;
      col.occupied +=
          (ch.after == mapping::Occupancy::Occupied) - (ch.before == mapping::Occupancy::Occupied);
      col.free += (ch.after == mapping::Occupancy::Free) - (ch.before == mapping::Occupancy::Free);
    }
  }
  c.map_version = map.version();
}

double Saesm::progressOn(const Corridor& c, const Vec2& p) const {
  double best_d = std::numeric_limits<double>::infinity(), best_s = 0.0;
  for (std::size_t i = 0; i + 1 < c.path.size(); ++i) {
    const Vec2 a = c.path[i], b = c.path[i + 1];
    const double len2 = (b - a).squaredNorm();
    const double t = len2 > 1e-12 ? std::clamp((p - a).dot(b - a) / len2, 0.0, 1.0) : 0.0;
    const double d = (a + t * (b - a) - p).norm();
    if (d < best_d - 1e-9) {
      best_d = d;
      best_s = c.s[i] + t * std::sqrt(len2);
    }
  }
  return best_s;
}

bool Saesm::backwardCheck(const Corridor& c, double progress, double* occupied_s,
                          double* first_unverified, Vec2* occupied_at) const {
  const double end = c.s.empty() ? 0.0 : c.s.back();
  double occ = std::numeric_limits<double>::infinity();
  double unverified = std::numeric_limits<double>::infinity();
  // From the end of the path towards the robot, over the columns still ahead of the body: the
  // last occupied or unverified column met is the one nearest the robot.
  for (const Column* col : c.backward) {
    if (col->s > end + 1e-6) continue;
    if (col->s < progress - 1e-6) break;
    if (col->occupied > 0 && !col->tolerated) {
      occ = col->s;
      if (occupied_at) *occupied_at = Vec2((col->x + 0.5) * res_, (col->y + 0.5) * res_);
    }
    if (!columnFree(*col)) unverified = col->s;
  }
  if (occupied_s) *occupied_s = occ;
  if (first_unverified) *first_unverified = unverified;
  return occ == std::numeric_limits<double>::infinity();
}

bool Saesm::acceptPlan(const Plan& plan, const mapping::OccupancyMap& map, const Pose2& robot,
                       TimeNs now, SaesmOutput& out) {
  if (plan.status != PlanStatus::Path || plan.path.size() < 2) return false;
  const Vec2 r(robot.x, robot.y);
  if ((plan.path.front().p - r).norm() > config_.max_plan_offset_m) return false;  // stale
  std::vector<Vec2> pts;
  std::vector<double> yaw;
  pts.push_back(r);  // from where the robot is now, not where it was when planned
  yaw.push_back(kNaN);
  for (std::size_t i = 1; i < plan.path.size(); ++i) {
    pts.push_back(plan.path[i].p);
    yaw.push_back(plan.path[i].sideways ? plan.path[i].yaw : kNaN);
  }
  Corridor c;
  buildCorridor(c, pts, map, robot, true, -1.0, yaw);
  tolerateMarginAtStart(c, robot);
  double occ = 0.0;
  if (!backwardCheck(c, 0.0, &occ, nullptr) && occ > config_.partial_accept_m) {
    // Blocked far ahead (the planner's roadmap is stale there): drive the clear part while the
    // planner, receding horizon, routes around; stop well before the blocked column.
    const double keep = occ - front_m_ - 0.3;
    std::vector<Vec2> part = {pts.front()};
    std::vector<double> part_yaw = {kNaN};
    double s_acc = 0.0;
    for (std::size_t i = 1; i < pts.size() && s_acc < keep; ++i) {
      const double len = (pts[i] - pts[i - 1]).norm();
      if (s_acc + len <= keep) {
        part.push_back(pts[i]);
      } else {
        part.push_back(pts[i - 1] + (keep - s_acc) / len * (pts[i] - pts[i - 1]));
      }
      part_yaw.push_back(yaw[i]);
      s_acc += len;
    }
    buildCorridor(c, part, map, robot, true, -1.0, part_yaw);
    tolerateMarginAtStart(c, robot);
  }
  Vec2 at = Vec2::Zero();
  if (!backwardCheck(c, 0.0, &occ, nullptr, &at)) {
    ++rejected_plans_;
    if (state_ != SaesmState::Executing) last_refused_seq_ = plan.sequence;
    // Said once per state, so that a robot that keeps refusing plans is visible in the log.
    if (!reject_reported_ && state_ != SaesmState::Executing) {
      reject_reported_ = true;
      out.events.push_back(SaesmEvent{
          now, state_, state_,
          fmt("plan refused: occupied cell (%.2f, %.2f) within the safe margin %.1f m along it",
              at.x(), at.y(), occ)});
    }
    return false;
  }
  corridor_ = std::move(c);
  corridor_.goal_tolerance_m = plan.goal_tolerance_m;
  corridor_.steps = plan.lattice;
  reverse_ = plan.reverse;
  accepted_seq_ = plan.sequence;
  return true;
}

void Saesm::tolerateMarginAtStart(Corridor& c, const Pose2& robot) const {
  if (c.path.size() < 2) return;
  const Vec2 r(robot.x, robot.y);
  const Vec2 d0 = c.path[1] - c.path[0];
  const Vec2 u =
      d0.norm() > 1e-9 ? Vec2(d0.normalized()) : Vec2(std::cos(robot.yaw), std::sin(robot.yaw));
  const double cy = std::cos(robot.yaw), sy = std::sin(robot.yaw);
  const double hl = 0.5 * robot_.length_m, hw = 0.5 * robot_.width_m, m = config_.safe_distance_m;
  for (auto& [key, col] : c.columns) {
    if (col.occupied == 0) continue;
    const Vec2 q = columnCenter(key) - r;
    const double lx = q.x() * cy + q.y() * sy, ly = -q.x() * sy + q.y() * cy;
    const bool in_margin = std::abs(lx) <= hl + m + 1e-9 && std::abs(ly) <= hw + m + 1e-9;
    const bool in_body = std::abs(lx) < hl && std::abs(ly) < hw;
    // Not ahead: the motion does not close in on it (beside or behind the robot).
    const bool ahead = q.dot(u) > 0.3 * q.norm();
    if (in_margin && !in_body && !ahead) col.tolerated = true;
  }
}

void Saesm::startRecovery(const mapping::OccupancyMap& map, const Pose2& pose) {
  const Vec2 robot(pose.x, pose.y);
  // The last valid path, backwards from the robot, until it is T_back long; the part retraced
  // is taken off the trail so that a further recovery extends farther back.
  // Where it stepped sideways (a legged base) it steps back the same way, holding the heading
  // it had: each retraced segment takes the heading of the motion it undoes.
  std::vector<Vec2> back = {robot};
  std::vector<double> back_yaw = {kNaN};
  double undone = trail_yaw_.empty() ? kNaN : trail_yaw_.back();  // robot → the newest point
  double len = 0.0;
  while (!trail_.empty() && len < config_.t_back_m) {
    const Vec2 p = trail_.back();
    const double yaw = trail_yaw_.back();  // of the motion that ended at p
    trail_.pop_back();
    trail_yaw_.pop_back();
    const double step = (p - back.back()).norm();
    if (step < 1e-6) continue;
    len += step;
    back.push_back(p);
    back_yaw.push_back(undone);
    undone = yaw;
  }
  // Keep the point reached as the trail's newest so that the trail stays connected.
  if (back.size() >= 2) {
    trail_.push_back(back.back());
    trail_yaw_.push_back(undone);
  }
  // The robot drove this way, so the body fitted: the retrace is checked against the body
  // itself, not the safe margin (a low obstacle seen late beside the trail must not trap it).
  buildCorridor(corridor_, back, map, pose, /*turns=*/false, /*margin_m=*/0.0, back_yaw);
  for (auto& [key, col] : corridor_.columns) col.driven = true;  // all of it was driven
  recovery_start_progress_ = 0.0;
}

std::vector<SaesmEvent> Saesm::pathBlocked(TimeNs now, const std::string& reason,
                                           const mapping::OccupancyMap& map, const Pose2& robot) {
  SaesmOutput out;
  // The plan being driven failed like a refused one: the planner hears of it (and gives up a
  // viewpoint whose paths keep failing).
  if (state_ == SaesmState::Executing)
    last_refused_seq_ = std::max(last_refused_seq_, accepted_seq_);
  if (state_ == SaesmState::Recovering) {
    // Blocked while backing away too: give up this retreat and plan afresh.
    transition(SaesmState::Exploring, now, "recovery blocked: " + reason, out);
    corridor_.valid = false;
  } else {
    // A pseudo-collision: back off along the last valid path (T_back) while a new plan is
    // sought, as when no path exists.
    transition(SaesmState::Recovering, now,
               "path blocked (" + reason + "): pseudo-collision, retracing the last valid path",
               out);
    recovery_started_ = now;
    startRecovery(map, robot);
    if (corridor_.path.size() < 2 || pathLength(corridor_.path) < 0.05) {
      transition(SaesmState::Exploring, now, "recovery: nothing to retrace, no driven path left",
                 out);
      corridor_.valid = false;
    }
  }
  stalled_since_ = -1;
  return out.events;
}

SaesmOutput Saesm::update(TimeNs now, const Pose2& robot, const mapping::OccupancyMap& map) {
  SaesmOutput out;
  const Vec2 r(robot.x, robot.y);
  if (!has_start_) {
    has_start_ = true;
    start_ = r;
  }
  const bool fresh = has_plan_ && pending_.sequence != last_sequence_;
  if (fresh) last_sequence_ = pending_.sequence;

  switch (state_) {
    case SaesmState::Exploring: {
      if (!fresh) break;
      const Plan& plan = pending_;
      if (plan.status == PlanStatus::Complete) {
        if (!complete_) {
          out.events.push_back(
              SaesmEvent{now, state_, state_, "exploration complete: no active region remains"});
        }
        complete_ = true;
        break;
      }
      complete_ = false;
      if (plan.status == PlanStatus::Wait) break;  // viewpoints are being sampled: stand by
      if (plan.status == PlanStatus::NoPath) {
        transition(SaesmState::Recovering, now,
                   "no path to any viewpoint: pseudo-collision, retracing the last valid path",
                   out);
        recovery_started_ = now;
        startRecovery(map, robot);
        if (corridor_.path.size() < 2 || pathLength(corridor_.path) < 0.05) {
          transition(SaesmState::Exploring, now,
                     "recovery: nothing to retrace, no driven path left", out);
          corridor_.valid = false;
        }
        break;
      }
      if (acceptPlan(plan, map, robot, now, out)) {
        transition(SaesmState::Executing, now,
                   fmt("path of %.1f m found (%.1f m through unknown space)", plan.path_length_m,
                       plan.unknown_length_m),
                   out);
      }
      break;
    }
    case SaesmState::Executing: {
      // A newer plan replaces the path when it passes the same check (receding horizon); an
      // exit (the robot cannot turn where it stands) is for a robot that has no path.
      if (fresh && pending_.status == PlanStatus::Path && !pending_.exit &&
          !(pending_.keep && corridor_.steps))
        acceptPlan(pending_, map, robot, now, out);
      // Nothing left to explore: the path leads to a viewpoint that no longer exists (driving
      // it out cost the construction mission 100 s of going nowhere).
      if (fresh && pending_.status == PlanStatus::Complete) {
        transition(SaesmState::Exploring, now, "exploration complete: no active region remains",
                   out);
        complete_ = true;
        corridor_.valid = false;
      }
      break;
    }
    case SaesmState::Recovering: {
      // Back off at least min_recovery_m first (unless the retrace is that short): a new path
      // straight away would often be the one that just failed.
      const double backed = progressOn(corridor_, r);
      const double retrace = corridor_.s.empty() ? 0.0 : corridor_.s.back();
      const bool backed_enough =
          backed >= std::min(config_.min_recovery_m, retrace - config_.goal_tolerance_m);
      if (fresh && backed_enough && pending_.status == PlanStatus::Path &&
          pending_.stamp >= recovery_started_ && acceptPlan(pending_, map, robot, now, out)) {
        transition(SaesmState::Executing, now, "new path found during recovery", out);
      }
      break;
    }
  }

  if (state_ == SaesmState::Executing || state_ == SaesmState::Recovering) {
    syncCorridor(corridor_, map);
    const double progress = progressOn(corridor_, r);
    const double length = corridor_.s.empty() ? 0.0 : corridor_.s.back();
    double occ = 0.0, unverified = 0.0;
    Vec2 at = Vec2::Zero();
    const bool safe = backwardCheck(corridor_, progress, &occ, &unverified, &at);
    const bool recovering = state_ == SaesmState::Recovering;
    if (!recovering) recordTrail(robot);
    if (!safe) {
      // A driven path found unsafe counts as refused for the planner too: a viewpoint whose
      // paths keep turning unsafe on the way (a gap the map narrows as the robot nears it) is
      // abandoned like one whose plans are refused outright.
      if (!recovering) last_refused_seq_ = accepted_seq_;
      transition(
          SaesmState::Exploring, now,
          fmt(recovering ? "recovery path blocked: occupied cell %.1f m ahead, at (%.2f, %.2f)"
                         : "path unsafe: occupied cell within the safe margin %.1f m ahead, at "
                           "(%.2f, %.2f)",
              occ - progress, at.x(), at.y()),
          out);
    } else if ((corridor_.path.back() - r).norm() <= (corridor_.goal_tolerance_m > 0.0
                                                          ? corridor_.goal_tolerance_m
                                                          : config_.goal_tolerance_m) ||
               progress >= length - 1e-3) {
      transition(SaesmState::Exploring, now,
                 recovering
                     ? fmt("recovered: retraced %.1f m (T_back %.1f m)", length, config_.t_back_m)
                     : std::string("path end reached"),
                 out);
    } else {
      out.path = corridor_.path;
      out.yaw = corridor_.yaw;
      out.steps = corridor_.steps && !recovering;
      out.reverse = recovering || reverse_;
      out.progress_m = progress;
      out.free_distance_m = std::isinf(unverified)
                                ? length - progress
                                : std::max(0.0, unverified - progress - front_m_);
      out.hold = false;
      if (out.free_distance_m < 0.05) {
        if (stalled_since_ < 0) {
          stalled_since_ = now;
        } else if (toSec(now - stalled_since_) > config_.stall_timeout_s) {
          transition(SaesmState::Exploring, now,
                     fmt("unverified space %.1f m ahead did not clear in %.1f s",
                         unverified - progress, config_.stall_timeout_s),
                     out);
          out.path.clear();
          out.yaw.clear();
          out.hold = true;
        }
      } else {
        stalled_since_ = -1;
      }
    }
  } else if (state_ == SaesmState::Exploring) {
    recordTrail(robot);
  }
  out.state = state_;
  out.exploration_complete = complete_;
  if (state_ == SaesmState::Exploring) {
    out.path.clear();
    out.yaw.clear();
    out.hold = true;
  }
  return out;
}

}  // namespace vantage::planning
