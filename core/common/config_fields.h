// The vocabulary a config struct uses to describe its fields to the config loader, so that
// core stays free of YAML: a struct lists its keys, ranges and units in visit(), and the
// loader (firmware/config) reads, checks, overrides and prints them.
//
//   struct OccupancyConfig {
//     double resolution_m = 0.1;
//     template <class V> void visit(V& v) {
//       v.field("resolution_m", resolution_m, "voxel edge", cfg::Range{0.01, 1.0}, "m");
//     }
//     std::string validate() const;  // optional cross-field check; "" when valid
//   };
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace vantage::cfg {

// Inclusive numeric range of a field. The default accepts any finite value.
struct Range {
  double min = -std::numeric_limits<double>::max();
  double max = std::numeric_limits<double>::max();
};

// Allowed values of a string field; empty = any string.
using Choices = std::vector<std::string>;

}  // namespace vantage::cfg
