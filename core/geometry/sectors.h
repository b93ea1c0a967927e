// Observation spaces of §III-B: the space around a target object O_i, out to radius r beyond its
// footprint, split into M equal azimuth sectors S_m^i (sector 0 starts at world +x and they run
// counter-clockwise). Mapping (which sector an observation belongs to), planning (semantic
// viewpoints) and metrics (VP completeness) all use this one definition.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/common/config_fields.h"
#include "core/geometry/aabb.h"
#include "core/geometry/types.h"

namespace vantage {

struct SectorConfig {
  int count = 8;              // M
  double radius_m = 3.0;      // r, measured from the object's footprint (its box in x/y)
  double min_radius_m = 0.5;  // closer than this to the footprint is not a usable view
  // true: where a model counts a view and the planner looks for viewpoints (innerSectors), the
  // space is narrowed by a voxel at its two bounding rays too, not only at its radii. A model's
  // box, and so its centre and its sectors' rays, can stand a few centimetres off the object's,
  // and a view from just across a ray then passes for one from inside (in the lobby, seed 1, a
  // Spot 0.03 m outside a chair's sector 2 had it counted, and the sector was never observed).
  // Off: it measured no better (docs/experiments.md, "Getting into a sector's space").
  bool narrow_edges = false;
  // false: the spaces are not narrowed at the inner radius. A model's box stands beyond the
  // object's surface where it stands off it at all, so a place min_radius_m from the model's
  // box is at least as far from the object's: the narrowing is needed at the outer radius only.
  bool narrow_min_radius = true;
  // true: innerSectors narrows the spaces at the outer radius by shrinking the box by the margin
  // on each side, not by taking the margin off the radius. The two agree where a place faces a
  // side of the box; off a corner, a box a voxel too large on two sides brings the place up to
  // √2 voxels nearer, and a view from outside the object's space passed for one from inside (in
  // the lobby, seed 1, chair 7's sector 2 was counted from 1.88 m off its model's box, a voxel
  // too large on x and y, and 2.05 m off the chair's: the ground truth's radius is 2.0 m).
  bool narrow_corners = false;
  // How far inside the bounding rays a point must lie (set by innerSectors; 0: on them).
  double edge_margin_m = 0.0;
  // By how much the box is shrunk on each side for the outer radius (set by innerSectors).
  double outer_shrink_m = 0.0;

  template <class V>
  void visit(V& v) {
    v.field("count", count, "number of sectors M around each object", cfg::Range{1, 64}, "");
    v.field("radius_m", radius_m, "observation space radius r beyond the object footprint",
            cfg::Range{0.2, 50}, "m");
    v.field("min_radius_m", min_radius_m, "closest usable distance to the footprint",
            cfg::Range{0.0, 10}, "m");
    v.field("narrow_edges", narrow_edges,
            "models count views, and viewpoints are looked for, a voxel inside the sectors' rays");
    v.field("narrow_min_radius", narrow_min_radius,
            "models count views, and viewpoints are looked for, a voxel beyond min_radius_m");
    v.field("narrow_corners", narrow_corners,
            "the outer radius is narrowed by shrinking the box a voxel, exact off its corners");
  }
  std::string validate() const {
    return min_radius_m < radius_m ? "" : "min_radius_m must be below radius_m";
  }
};

// Index of the azimuth sector of point p around centre c, in [0, M).
inline int sectorOf(const Vec2& c, const Vec2& p, int M) {
  double a = std::atan2(p.y() - c.y(), p.x() - c.x());
  if (a < 0) a += 2.0 * kPi;
  const int m = static_cast<int>(a / (2.0 * kPi) * M);
  return std::clamp(m, 0, M - 1);
}

// Horizontal distance from p to the box footprint (0 inside).
inline double footprintDistance(const Aabb3& box, const Vec2& p) {
  const double dx = std::max({box.min.x() - p.x(), 0.0, p.x() - box.max.x()});
  const double dy = std::max({box.min.y() - p.y(), 0.0, p.y() - box.max.y()});
  return std::hypot(dx, dy);
}

// The box shrunk by `by` on each side in x and y (an axis it would turn inside out on collapses to
// its middle).
inline Aabb3 shrunkFootprint(const Aabb3& box, double by) {
  if (by <= 0.0) return box;
  Aabb3 out = box;
  for (int a = 0; a < 2; ++a) {
    const double lo = box.min[a] + by, hi = box.max[a] - by;
    if (lo <= hi) {
      out.min[a] = lo;
      out.max[a] = hi;
    } else {
      out.min[a] = out.max[a] = 0.5 * (box.min[a] + box.max[a]);
    }
  }
  return out;
}

// The distance from p that the outer radius is tested against: to the box, or to the box shrunk
// by outer_shrink_m (innerSectors with narrow_corners).
inline double outerDistance(const Aabb3& box, const Vec2& p, const SectorConfig& s) {
  return footprintDistance(s.outer_shrink_m > 0.0 ? shrunkFootprint(box, s.outer_shrink_m) : box,
                           p);
}

// Distance from p to the nearer bounding ray of sector m around centre c (p in the sector).
inline double rayDistance(const Vec2& c, const Vec2& p, int m, int M) {
  const Vec2 v = p - c;
  double a = std::atan2(v.y(), v.x());
  if (a < 0) a += 2.0 * kPi;
  const double width = 2.0 * kPi / M;
  const double a0 = m * width, a1 = (m + 1) * width;
  if (a < a0 || a >= a1) return -1.0;
  return v.norm() * std::sin(std::min({a - a0, a1 - a, 0.5 * kPi}));
}

// The sector of p if p lies in an observation space of the object (at least s.edge_margin_m
// inside its bounding rays), else -1.
inline int observationSector(const Aabb3& box, const Vec2& p, const SectorConfig& s) {
  const double d = footprintDistance(box, p);
  if (d < s.min_radius_m || outerDistance(box, p, s) > s.radius_m) return -1;
  const Vec3 c3 = box.center();
  const Vec2 c(c3.x(), c3.y());
  const int m = sectorOf(c, p, s.count);
  if (s.edge_margin_m > 0.0 && s.count > 1 && rayDistance(c, p, m, s.count) < s.edge_margin_m)
    return -1;
  return m;
}

// How far p lies inside observation space m (its distance to the space's edges: the two radii
// and the two bounding rays from the box centre), negative when p is outside it. Exact for
// sectors narrower than 180°: the footprint distance is a distance to a convex set.
inline double sectorMargin(const Aabb3& box, const Vec2& p, int m, const SectorConfig& s) {
  const double d = footprintDistance(box, p);
  const double d_out = outerDistance(box, p, s);
  const Vec3 c3 = box.center();
  const double ray = rayDistance(Vec2(c3.x(), c3.y()), p, m, s.count);
  const double angular = ray < 0.0 ? -1.0 : ray - (s.count > 1 ? s.edge_margin_m : 0.0);
  return std::min({d - s.min_radius_m, s.radius_m - d_out, angular});
}

// The observation spaces narrowed by `margin` at both radii (at the outer one, with
// narrow_corners, by the box shrunk by it; and, with narrow_edges, at both
// bounding rays): what a model (whose box may stand a voxel beyond the object's surface) and the
// planner's viewpoints use, so that a view counted from inside the model's space is inside the
// object's too.
inline SectorConfig innerSectors(const SectorConfig& s, double margin) {
  SectorConfig out = s;
  out.min_radius_m = s.min_radius_m + (s.narrow_min_radius ? margin : 0.0);
  if (s.narrow_corners) {
    out.radius_m = s.radius_m;
    out.outer_shrink_m = margin;
  } else {
    out.radius_m = std::max(out.min_radius_m, s.radius_m - margin);
  }
  out.edge_margin_m = s.narrow_edges ? margin : 0.0;
  return out;
}

// Centre direction (unit, world x/y) of sector m.
inline Vec2 sectorDirection(int m, int M) {
  const double a = (m + 0.5) * 2.0 * kPi / M;
  return Vec2(std::cos(a), std::sin(a));
}

}  // namespace vantage
