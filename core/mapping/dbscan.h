// DBSCAN (Ester et al., KDD 1996) for the points gathered under one instance mask (§IV-A).
// Exact ε-neighbourhoods through a grid of ε/√3 cells: any two points of a cell are neighbours,
// so dense cells are core without a distance test and cells are joined, not points.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/common/config_fields.h"
#include "core/geometry/types.h"

namespace vantage::mapping {

struct DbscanConfig {
  double eps_m = 0.10;  // ε: neighbourhood radius
  int min_points = 5;   // minPts: a point is core with at least this many neighbours (itself too)

  template <class V>
  void visit(V& v) {
    v.field("eps_m", eps_m, "DBSCAN neighbourhood radius (epsilon)", cfg::Range{0.005, 2.0}, "m");
    v.field("min_points", min_points, "DBSCAN minPts, the point itself included",
            cfg::Range{1, 10000}, "points");
  }
};

constexpr int kNoise = -1;

struct DbscanResult {
  std::vector<int> labels;         // per point: cluster in [0, clusters) or kNoise
  std::vector<std::uint8_t> core;  // per point: 1 = core point
  int clusters = 0;                // numbered by their lowest core point index
};

// Border points (non-core within ε of a core point) join the cluster of the first such core
// point in grid order, as DBSCAN leaves that choice open. Non-finite points, and points more
// than 2^20 cells (≈ 60 km at ε = 0.1 m) from the origin, are noise.
DbscanResult dbscan(std::span<const Vec3f> points, const DbscanConfig& config);

}  // namespace vantage::mapping
