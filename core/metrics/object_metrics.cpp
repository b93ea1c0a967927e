#include "core/metrics/object_metrics.h"

#include <algorithm>
#include <cassert>
#include <set>
#include <tuple>

namespace vantage::metrics {

ObjectMatching matchObjects(std::span<const GtObject> gt,
                            std::span<const mapping::ObjectSummary> mapped,
                            const ObjectMatchConfig& config) {
  ObjectMatching m;
  m.gt = gt.size();
  m.gt_to_mapped.assign(gt.size(), -1);
  m.gt_fragments.assign(gt.size(), {});
  m.mapped_to_gt.assign(mapped.size(), -1);
  auto counted = [&](std::size_t j) { return !config.only_confirmed || mapped[j].confirmed; };
  auto labelOk = [&](std::size_t i, std::size_t j) {
    return !config.require_same_label || gt[i].label == mapped[j].label;
  };
  for (std::size_t j = 0; j < mapped.size(); ++j) {
    if (counted(j)) {
      ++m.mapped;
    } else {
      m.mapped_to_gt[j] = -2;
    }
  }

  // Candidate pairs, best overlap first.
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    for (std::size_t j = 0; j < mapped.size(); ++j) {
      if (!counted(j) || !labelOk(i, j)) continue;
      const double o = iou(gt[i].W_box, mapped[j].W_box);
      if (o >= config.min_iou && o > 0.0) pairs.emplace_back(o, i, j);
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) {
    if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) > std::get<0>(b);
    return std::tie(std::get<1>(a), std::get<2>(a)) < std::tie(std::get<1>(b), std::get<2>(b));
  });
  for (const auto& [o, i, j] : pairs) {
    if (m.gt_to_mapped[i] >= 0 || m.mapped_to_gt[j] >= 0) continue;
    m.gt_to_mapped[i] = static_cast<int>(j);
    m.mapped_to_gt[j] = static_cast<int>(i);
  }

  // The remaining models: fragments of an object whose grown box holds their centre (the
  // nearest such object by centre distance), else false positives.
  for (std::size_t j = 0; j < mapped.size(); ++j) {
    if (m.mapped_to_gt[j] != -1) continue;
    int best = -1;
    double best_d = 0;
    for (std::size_t i = 0; i < gt.size(); ++i) {
      if (!labelOk(i, j) || gt[i].W_box.empty()) continue;
      if (!gt[i].W_box.inflated(config.centre_margin_m).contains(mapped[j].W_center)) continue;
      const double d = (gt[i].W_box.center() - mapped[j].W_center).norm();
      if (best < 0 || d < best_d) best = static_cast<int>(i), best_d = d;
    }
    if (best < 0) {
      ++m.false_positive;
      continue;
    }
    m.mapped_to_gt[j] = best;
    if (m.gt_to_mapped[best] < 0) {
      // No overlap good enough for a match, but the model sits on the object: it is its match.
      m.gt_to_mapped[best] = static_cast<int>(j);
    } else {
      m.gt_fragments[best].push_back(static_cast<int>(j));
      ++m.fragments;
    }
  }
  for (int j : m.gt_to_mapped) (j >= 0 ? m.matched : m.missed) += 1;
  return m;
}

VpCompleteness vpCompleteness(std::span<const GtObject> gt,
                              std::span<const mapping::ObjectSummary> mapped,
                              const ObjectMatching& matching, const SectorConfig& sectors) {
  assert(matching.gt_to_mapped.size() == gt.size());
  VpCompleteness vp;
  vp.observed_per_object.assign(gt.size(), 0);
  for (std::size_t i = 0; i < gt.size(); ++i) {
    const std::set<int> expected(gt[i].expected_sectors.begin(), gt[i].expected_sectors.end());
    vp.expected += expected.size();
    std::vector<int> models = matching.gt_fragments[i];
    if (matching.gt_to_mapped[i] >= 0) models.push_back(matching.gt_to_mapped[i]);
    std::set<int> observed;
    for (int j : models) {
      const auto credit = [&](const Vec3& from) {
        const int m = observationSector(gt[i].W_box, Vec2(from.x(), from.y()), sectors);
        if (m >= 0 && expected.count(m)) observed.insert(m);
      };
      for (const mapping::SectorObservation& s : mapped[j].sectors) {
        if (s.observed) credit(s.W_from);
      }
      // Every accepted observation: the model's sectors (around its own box) need not match
      // the ground truth's, and a sector holds one best observation only.
      for (const Vec3& from : mapped[j].W_observed_from) credit(from);
    }
    vp.observed_per_object[i] = observed.size();
    vp.observed += observed.size();
  }
  return vp;
}

}  // namespace vantage::metrics
