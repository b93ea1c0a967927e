// How near a driven path came to an object's observation spaces S_m (core/geometry/sectors.h):
// for a sector a mission left unobserved, whether the robot got into it at all (and for how
// long), or how far from it it stayed. It tells a sector the planner never reached from one the
// robot stood in without a valid detection. Evaluated on the ground-truth box, as VP
// completeness is (DESIGN.md figures).
#pragma once

#include <limits>
#include <span>
#include <vector>

#include "core/geometry/aabb.h"
#include "core/geometry/sectors.h"
#include "core/geometry/types.h"

namespace vantage::metrics {

struct PathSample {
  double t_s = 0;
  Vec2 p = Vec2::Zero();
};

struct SectorApproach {
  int sector = -1;
  double time_inside_s = 0;  // path time with the robot inside S_m (samples' intervals)
  int entries = 0;           // times the path entered S_m
  // Closest distance of the path to S_m: 0 when it entered; else measured to S_m sampled on a
  // grid of `sample_m` (so within sample_m / √2 of the exact distance). Infinite without a path.
  double closest_m = std::numeric_limits<double>::infinity();
  double closest_t_s = 0;          // when
  Vec2 closest_at = Vec2::Zero();  // where the robot was then
};

// One entry per sector m in [0, M). A sample's interval is the time to the next sample (the last
// sample's is 0).
std::vector<SectorApproach> sectorApproaches(const Aabb3& W_box, const SectorConfig& sectors,
                                             std::span<const PathSample> path,
                                             double sample_m = 0.05);

// How near the path came to one place (the samples' positions; infinite without a path).
struct PointApproach {
  double distance_m = std::numeric_limits<double>::infinity();
  double t_s = 0;  // when
};
PointApproach closestApproach(const Vec2& q, std::span<const PathSample> path);

}  // namespace vantage::metrics
