#include "core/metrics/dense_map_metrics.h"

#include <algorithm>
#include <cassert>
#include <unordered_map>

namespace vantage::metrics {

DenseMapAccuracy denseMapAccuracy(const GtSurfaces& gt, const mapping::LabelledCloud& scene,
                                  std::span<const mapping::ObjectSummary> mapped,
                                  const ObjectMatching& matching, double radius_m) {
  assert(matching.mapped_to_gt.size() == mapped.size());
  DenseMapAccuracy a;
  // Per model id: true = a ground-truth object (or a fragment of one), false = a false positive.
  // Models that are not counted (unconfirmed) own no points of the scene cloud.
  std::unordered_map<std::int32_t, bool> is_object;
  for (std::size_t j = 0; j < mapped.size(); ++j) {
    const int g = matching.mapped_to_gt[j];
    if (g == -2) continue;
    is_object[mapped[j].id] = g >= 0;
    a.false_positive_models += g == -1 ? 1 : 0;
  }
  std::vector<Vec3f> objects, all_models, background;
  for (std::size_t i = 0; i < scene.size(); ++i) {
    const std::int32_t inst = scene.instance[i];
    const Vec3f& p = scene.points[i];
    if (inst == mapping::kBackgroundInstance) {
      background.push_back(p);
      continue;
    }
    const auto it = is_object.find(inst);
    if (it == is_object.end()) continue;  // a model that is not reported
    all_models.push_back(p);
    if (it->second) {
      objects.push_back(p);
    } else {
      ++a.false_positive_points;
    }
  }
  if (!gt.objects.points.empty()) {
    a.objects = cloudAccuracy(gt.objects, objects, radius_m);
    a.objects_all_models = cloudAccuracy(gt.objects, all_models, radius_m);
  }
  if (!gt.background.points.empty()) {
    SurfaceSamples all = gt.objects;
    all.points.insert(all.points.end(), gt.background.points.begin(), gt.background.points.end());
    all.normals.insert(all.normals.end(), gt.background.normals.begin(),
                       gt.background.normals.end());
    all.spacing_m =
        std::max(gt.objects.points.empty() ? 0.0 : gt.objects.spacing_m, gt.background.spacing_m);
    a.background = cloudAccuracy(all, gt.background.points, background, radius_m);
  }
  return a;
}

}  // namespace vantage::metrics
