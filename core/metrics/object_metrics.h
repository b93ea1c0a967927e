// Object-level figures: which mapped object models (ObjectSummary) are which ground-truth
// objects, and VP completeness = observed sectors / expected sectors (DESIGN.md figures).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "core/geometry/aabb.h"
#include "core/geometry/sectors.h"
#include "core/mapping/object_summary.h"

namespace vantage::metrics {

struct GtObject {
  int id = -1;
  std::string label;
  Aabb3 W_box;
  // Sectors S_m of the object from which a reachable pose sees it (computed by the simulator).
  std::vector<int> expected_sectors;
};

struct ObjectMatchConfig {
  double min_iou = 0.1;          // box IoU for a mapped model to be a ground-truth object
  double centre_margin_m = 0.2;  // or: its centre lies in the object's box grown by this
  bool require_same_label = true;
  bool only_confirmed = true;  // unconfirmed models are not reported, so not counted
};

struct ObjectMatching {
  // Per ground-truth object: the mapped model that is it (index into `mapped`, -1 = missed),
  // and further models on the same object (a split the mapper did not merge).
  std::vector<int> gt_to_mapped;
  std::vector<std::vector<int>> gt_fragments;
  // Per mapped model: the ground-truth object it is (or is a fragment of); -1 = false
  // positive, -2 = not counted (unconfirmed while only_confirmed).
  std::vector<int> mapped_to_gt;

  std::size_t gt = 0;              // ground-truth objects
  std::size_t mapped = 0;          // counted mapped models
  std::size_t matched = 0;         // ground-truth objects with a model
  std::size_t missed = 0;          // ground-truth objects without
  std::size_t fragments = 0;       // extra models on already matched objects
  std::size_t false_positive = 0;  // models on no ground-truth object
};

// One-to-one by box IoU, greedily from the best overlap (ties: lower indices first); then every
// unmatched model whose centre lies in a (grown) ground-truth box is a fragment of it, and the
// rest are false positives.
ObjectMatching matchObjects(std::span<const GtObject> gt,
                            std::span<const mapping::ObjectSummary> mapped,
                            const ObjectMatchConfig& config = {});

struct VpCompleteness {
  std::size_t expected = 0;
  std::size_t observed = 0;  // expected sectors with a valid observation from inside them
  std::vector<std::size_t> observed_per_object;  // per ground-truth object
  double ratio() const {
    return expected ? static_cast<double>(observed) / static_cast<double>(expected) : 0.0;
  }
};

// A sector S_m^i counts as observed when a model matched to O_i (or a fragment of it) holds a
// valid observation taken from a position inside S_m^i, the sector being evaluated on the
// ground-truth box (so a model box that is off does not move the sectors).
VpCompleteness vpCompleteness(std::span<const GtObject> gt,
                              std::span<const mapping::ObjectSummary> mapped,
                              const ObjectMatching& matching, const SectorConfig& sectors);

}  // namespace vantage::metrics
