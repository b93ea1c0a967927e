// PDLS queue logic (see pdls.h).
#include "core/planning/pdls.h"

#include <algorithm>
#include <unordered_map>

namespace vantage::planning {

std::string toString(PdlsStop s) {
  switch (s) {
    case PdlsStop::RewardQueueEmpty:
      return "reward queue empty";
    case PdlsStop::FrontierQueueEmpty:
      return "frontier queue empty";
    case PdlsStop::NegligibleReward:
      return "negligible reward";
    case PdlsStop::Limit:
      return "viewpoint limit";
  }
  return "?";
}

PdlsResult runPdls(const std::vector<FrontierBin>& frontiers,
                   const std::vector<PdlsCandidate>& semantic,
                   const std::vector<PdlsCandidate>& geometric, const PdlsConfig& config) {
  PdlsResult result;
  std::unordered_map<int, int> queue;  // frontier bin → cells still uncovered
  queue.reserve(frontiers.size() * 2);
  double remaining = 0.0;
  for (const FrontierBin& f : frontiers) {
    if (f.cells <= 0) continue;
    queue[f.bin] += f.cells;
    remaining += f.cells;
  }
  result.frontier_cells = remaining;

  auto coverage = [&](const PdlsCandidate& c) {
    double cells = 0.0;
    for (int b : c.bins) {
      const auto it = queue.find(b);
      if (it != queue.end()) cells += it->second;
    }
    return cells;
  };
  auto applyCoverage = [&](const PdlsCandidate& c) {
    for (int b : c.bins) {
      const auto it = queue.find(b);
      if (it == queue.end()) continue;
      remaining -= it->second;
      queue.erase(it);
    }
  };

  // Semantic viewpoints first: every one is kept (each is an observation the task requires),
  // and what it will see of the frontier no geometric viewpoint needs to cover again.
  for (const PdlsCandidate& s : semantic) {
    PdlsStep step{s.id, true, true, 0.0, coverage(s)};
    applyCoverage(s);
    result.semantic.push_back(s.id);
    result.steps.push_back(step);
  }

  // Geometric viewpoints in descending NBV reward (ties: lower id first, for determinism).
  std::vector<const PdlsCandidate*> order;
  for (const PdlsCandidate& g : geometric) order.push_back(&g);
  std::stable_sort(order.begin(), order.end(), [](const PdlsCandidate* a, const PdlsCandidate* b) {
    return a->reward > b->reward || (a->reward == b->reward && a->id < b->id);
  });
  result.stop = PdlsStop::RewardQueueEmpty;
  for (const PdlsCandidate* g : order) {
    if (queue.empty()) {
      result.stop = PdlsStop::FrontierQueueEmpty;
      break;
    }
    if (g->reward < config.min_reward) {
      result.stop = PdlsStop::NegligibleReward;
      break;
    }
    if (static_cast<int>(result.geometric.size()) >= config.max_viewpoints_per_region) {
      result.stop = PdlsStop::Limit;
      break;
    }
    // Pseudo-sampling: what it would add given everything accepted so far.
    PdlsStep step{g->id, false, false, g->reward, coverage(*g)};
    if (step.new_coverage >= config.min_new_coverage_cells && step.new_coverage > 0.0) {
      step.accepted = true;
      applyCoverage(*g);
      result.geometric.push_back(g->id);
    }
    result.steps.push_back(step);
  }
  if (result.stop == PdlsStop::RewardQueueEmpty && queue.empty() && !order.empty() &&
      result.steps.size() < semantic.size() + order.size()) {
    result.stop = PdlsStop::FrontierQueueEmpty;
  }
  result.uncovered_cells = remaining;
  return result;
}

}  // namespace vantage::planning
