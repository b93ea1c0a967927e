#include "core/mapping/object_mapper.h"

#include <algorithm>
#include <set>

namespace vantage::mapping {

ObjectMapper::ObjectMapper(const ObjectModelConfig& config, const SectorConfig& sectors)
    : config_(config), sectors_(sectors) {}

const ObjectModel* ObjectMapper::find(int id) const {
  const auto it = std::lower_bound(models_.begin(), models_.end(), id,
                                   [](const ObjectModel& m, int v) { return m.id() < v; });
  return it != models_.end() && it->id() == id ? &*it : nullptr;
}

ObjectMapper::FrameReport ObjectMapper::integrate(std::span<const Measurement> measurements) {
  FrameReport report;
  report.model_of.assign(measurements.size(), -1);
  report.updates.resize(measurements.size());
  std::set<int> touched;
  for (std::size_t i = 0; i < measurements.size(); ++i) {
    const Measurement& z = measurements[i];
    const Aabb3 z_box = voxelBoxOf(z.W_points, config_.resolution_m);
    if (z_box.empty()) continue;
    int best = -1;
    double best_iou = 0.0;
    for (std::size_t k = 0; k < models_.size(); ++k) {
      const ObjectModel& m = models_[k];
      if (touched.count(m.id())) continue;
      if (config_.match_label && m.label() != z.label) continue;
      const double v = iou(z_box, m.box());
      if (v > best_iou) {
        best_iou = v;
        best = static_cast<int>(k);
      }
    }
    if (best < 0 || best_iou < config_.t_iou) {
      models_.emplace_back(next_id_++, z.label, config_, sectors_);
      best = static_cast<int>(models_.size()) - 1;
      ++report.created;
    } else {
      ++report.associated;
    }
    ObjectModel& m = models_[best];
    report.updates[i] = m.addObservation(z);
    report.model_of[i] = m.id();
    touched.insert(m.id());
  }
  for (ObjectModel& m : models_) {
    if (!touched.count(m.id())) continue;
    m.raycastBack();
    if (m.recentre()) ++report.recentred;
  }
  mergeOverlapping(report);
  const std::size_t before = models_.size();
  std::erase_if(models_, [](const ObjectModel& m) { return m.voxels().empty(); });
  report.removed = static_cast<int>(before - models_.size());
  return report;
}

void ObjectMapper::mergeOverlapping(FrameReport& report) {
  std::vector<Aabb3> boxes;
  boxes.reserve(models_.size());
  for (const ObjectModel& m : models_) boxes.push_back(m.box());
  bool again = true;
  while (again) {
    again = false;
    for (std::size_t a = 0; a < models_.size() && !again; ++a) {
      if (boxes[a].empty()) continue;
      for (std::size_t b = a + 1; b < models_.size() && !again; ++b) {
        if (config_.match_label && models_[a].label() != models_[b].label()) continue;
        if (ioMin(boxes[a], boxes[b]) <= config_.t_iom) continue;
        // The older model (lower id, earlier in the list) absorbs the newer one.
        models_[a].absorb(models_[b]);
        models_.erase(models_.begin() + static_cast<std::ptrdiff_t>(b));
        boxes.erase(boxes.begin() + static_cast<std::ptrdiff_t>(b));
        models_[a].raycastBack();
        boxes[a] = models_[a].box();
        ++report.merged;
        again = true;
      }
    }
  }
}

std::vector<ObjectSummary> ObjectMapper::summaries() const {
  std::vector<ObjectSummary> out;
  out.reserve(models_.size());
  for (const ObjectModel& m : models_) out.push_back(m.summary());
  return out;
}

std::unordered_map<CellKey, int, CellKeyHash> ObjectMapper::ownership(bool confirmed_only) const {
  std::unordered_map<CellKey, int, CellKeyHash> owner;
  std::unordered_map<CellKey, float, CellKeyHash> best_p;
  for (const ObjectModel& m : models_) {
    if (confirmed_only && !m.confirmed()) continue;
    for (const auto& [key, p] : m.voxels()) {
      if (p <= 0.5f) continue;
      auto [it, inserted] = best_p.try_emplace(key, p);
      if (inserted || p > it->second) {
        it->second = p;
        owner[key] = m.id();
      }
    }
  }
  return owner;
}

}  // namespace vantage::mapping
