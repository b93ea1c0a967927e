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

std::vector<int> ObjectMapper::noteAbsences(const FrameView& f, const LineOfSight& visible) {
  std::vector<int> rejected;
  if (config_.reject_misses <= 0 || !f.camera || f.camera->width <= 0) return rejected;
  const PanoramaModel& cam = *f.camera;
  const Pose3 T_C_W = f.T_W_C.inverse();
  const Vec3 W_cam = f.T_W_C.translation();
  const double px_per_rad = cam.width / (2.0 * kPi);
  const double res = config_.resolution_m;
  std::vector<CellKey> keys;
  for (ObjectModel& m : models_) {
    if (m.rejected() || m.observations() == 0) continue;
    if (std::find(f.updated.begin(), f.updated.end(), m.id()) != f.updated.end()) continue;
    const Aabb3 b = m.box();
    if (b.empty()) continue;
    const Vec3 nearest = W_cam.cwiseMax(b.min).cwiseMin(b.max);
    if ((nearest - W_cam).norm() > f.max_range_m) continue;
    keys.clear();
    for (const auto& [key, p] : m.voxels()) {
      if (p > 0.5f) keys.push_back(key);
    }
    if (keys.empty()) continue;
    std::sort(keys.begin(), keys.end(), [](const CellKey& a, const CellKey& c) {
      return std::lexicographical_compare(a.data(), a.data() + 3, c.data(), c.data() + 3);
    });
    const std::size_t want = static_cast<std::size_t>(std::max(1, config_.miss_sample_voxels));
    const std::size_t n = std::min(keys.size(), want);
    const double weight = static_cast<double>(keys.size()) / static_cast<double>(n);
    double area = 0.0, covered = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const CellKey& key = keys[i * keys.size() / n];
      const Vec3 W_v = m.centerOf(key);
      const Vec3 C_v = T_C_W * W_v;
      const double d = C_v.norm();
      if (d > f.max_range_m || d < res) continue;
      const auto px = cam.project(C_v);
      if (!px || !visible(W_cam, key, m)) continue;
      // The voxel's image: about res / d radians on a side.
      const double side_px = res / d * px_per_rad;
      const double a = side_px * side_px * weight;
      area += a;
      const double r = 0.5 * side_px + 1.0;
      for (const Detection& det : f.detections) {
        if (det.label != m.label() || det.mask.empty()) continue;
        if (maskNear(det.box, det.mask, cam.width, px->x(), px->y(), r)) {
          covered += a;
          break;
        }
      }
    }
    if (area < config_.miss_min_area_px || covered > config_.miss_max_covered * area) continue;
    if (m.noteMiss()) rejected.push_back(m.id());
  }
  return rejected;
}

ObjectMapper::LineOfSight occupancyLineOfSight(const OccupancyMap& map) {
  return [&map](const Vec3& W_from, const CellKey& key, const ObjectModel& m) {
    constexpr unsigned kStop = (1u << static_cast<unsigned>(Occupancy::Unknown)) |
                               (1u << static_cast<unsigned>(Occupancy::Occupied));
    constexpr double kBody_m = 0.3;
    const Vec3 W_to = m.centerOf(key);
    const Vec3 d = W_to - W_from;
    const double len = d.norm();
    if (len <= kBody_m) return true;
    const auto hit = map.firstAlong(W_from + d * (kBody_m / len), W_to, kStop);
    if (!hit) return true;
    const Vec3 c = map.centerOf(*hit);
    if ((c - W_to).cwiseAbs().maxCoeff() <= 1.01 * map.resolution()) return true;
    return m.probability(m.keyOf(c)) > 0.5f;
  };
}

void ObjectMapper::mergeOverlapping(FrameReport& report) {
  std::vector<Aabb3> boxes;
  boxes.reserve(models_.size());
  for (const ObjectModel& m : models_) boxes.push_back(m.box());
  bool again = true;
  while (again) {
    again = false;
    for (std::size_t a = 0; a < models_.size() && !again; ++a) {
      if (boxes[a].empty() || models_[a].rejected()) continue;
      for (std::size_t b = a + 1; b < models_.size() && !again; ++b) {
        if (models_[b].rejected()) continue;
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
