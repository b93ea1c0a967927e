// The Priority-driven Decoupled Local Sampler's queue logic (§IV-C2), on plain inputs: a
// region's frontier queue, its semantic viewpoints (taken first, their frontier coverage
// removed) and its geometric viewpoints ordered by NBV reward R = ΣIG / ΣT, each pseudo-sampled
// and kept only for significant incremental coverage; stops when the queue is empty or the
// reward negligible.
#pragma once

#include <string>
#include <vector>

#include "core/common/config_fields.h"

namespace vantage::planning {

struct PdlsConfig {
  double min_reward = 2.0;             // R_nbv below this is negligible (IG cells per second)
  double min_new_coverage_cells = 15;  // "significant incremental coverage" (frontier cells)
  int max_viewpoints_per_region = 16;  // geometric viewpoints kept per region at most

  template <class V>
  void visit(V& v) {
    v.field("min_reward", min_reward, "negligible NBV reward R_nbv", cfg::Range{0, 1e9}, "cells/s");
    v.field("min_new_coverage_cells", min_new_coverage_cells,
            "least incremental frontier coverage of an accepted geometric viewpoint",
            cfg::Range{0, 1e9}, "cells");
    v.field("max_viewpoints_per_region", max_viewpoints_per_region,
            "geometric viewpoints kept per region", cfg::Range{1, 1000}, "");
  }
};

struct FrontierBin {
  int bin = -1;
  int cells = 0;  // frontier cells in the bin (its weight in the queue)
};

struct PdlsCandidate {
  int id = -1;
  double reward = 0.0;    // R_nbv (geometric only)
  std::vector<int> bins;  // frontier bins it would cover (sorted)
};

enum class PdlsStop { RewardQueueEmpty, FrontierQueueEmpty, NegligibleReward, Limit };
std::string toString(PdlsStop s);

struct PdlsStep {
  int id = -1;
  bool semantic = false;
  bool accepted = false;
  double reward = 0.0;
  double new_coverage = 0.0;  // frontier cells it removed (or would have)
};

struct PdlsResult {
  std::vector<int> semantic;   // ids, all of them, in input order
  std::vector<int> geometric;  // ids accepted, in the order sampled
  std::vector<PdlsStep> steps;
  PdlsStop stop = PdlsStop::RewardQueueEmpty;
  double frontier_cells = 0.0;   // in the queue at the start
  double uncovered_cells = 0.0;  // left in the queue at the end
};

PdlsResult runPdls(const std::vector<FrontierBin>& frontiers,
                   const std::vector<PdlsCandidate>& semantic,
                   const std::vector<PdlsCandidate>& geometric, const PdlsConfig& config);

}  // namespace vantage::planning
