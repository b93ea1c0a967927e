#include "core/mapping/semantic_cloud.h"

#include <algorithm>
#include <map>

namespace vantage::mapping {

LabelledCloud extractSceneCloud(const DenseCloud& dense, const ObjectMapper& objects,
                                const SceneCloudOptions& options) {
  LabelledCloud cloud;
  cloud.labels.push_back("background");
  const auto owner = objects.ownership(options.confirmed_only);

  struct ModelInfo {
    std::uint16_t label;
    double ground_z;
  };
  std::map<std::string, std::uint16_t> label_index;
  std::map<int, ModelInfo> info;
  for (const ObjectModel& m : objects.models()) label_index.emplace(m.label(), 0);
  for (auto& [name, index] : label_index) {
    index = static_cast<std::uint16_t>(cloud.labels.size());
    cloud.labels.push_back(name);
  }
  for (const ObjectModel& m : objects.models()) {
    info[m.id()] = {label_index[m.label()], m.groundZ()};
  }

  const double model_res = objects.config().resolution_m;
  const auto model_key = [&](const Vec3& W_p) {
    return CellKey(static_cast<int>(std::floor(W_p.x() / model_res)),
                   static_cast<int>(std::floor(W_p.y() / model_res)),
                   static_cast<int>(std::floor(W_p.z() / model_res)));
  };
  const double res = dense.config().resolution_m;
  const int min_points = options.min_points_per_voxel >= 0 ? options.min_points_per_voxel
                                                           : dense.config().min_points_per_voxel;
  const std::size_t cap = options.max_points_per_voxel > 0
                              ? static_cast<std::size_t>(options.max_points_per_voxel)
                              : std::numeric_limits<std::size_t>::max();
  const double planarity = options.planarity >= 0.0 ? options.planarity : dense.config().planarity;
  std::vector<Vec3f> scratch, above;
  const auto reach2 = static_cast<float>(options.ground_reach_m * options.ground_reach_m);
  dense.forEachVoxel(min_points, [&](const CellKey& key, std::uint32_t,
                                     std::span<const Vec3f> kept) {
    std::span<const Vec3f> pts = kept;
    if (planarity > 0.0) {
      scratch.assign(kept.begin(), kept.end());
      projectOntoPlane(scratch, planarity);
      pts = scratch;
    }
    const Vec3 centre = (key.cast<double>() + Vec3::Constant(0.5)) * res;
    const auto it = owner.find(model_key(centre));
    const ModelInfo* m = it == owner.end() ? nullptr : &info.at(it->second);
    // The voxel's object points above the ground cut, which the points below it may reach.
    above.clear();
    if (m && options.drop_object_ground && options.ground_reach_m > 0.0) {
      for (const Vec3f& p : pts) {
        if (p.z() >= m->ground_z) above.push_back(p);
      }
    }
    const auto reaches = [&](const Vec3f& p) {
      return std::any_of(above.begin(), above.end(),
                         [&](const Vec3f& q) { return (q - p).squaredNorm() <= reach2; });
    };
    const std::size_t n = std::min(cap, pts.size());
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3f& p = pts[n == pts.size() ? i : i * pts.size() / n];
      const bool object = m && !(options.drop_object_ground && p.z() < m->ground_z && !reaches(p));
      cloud.points.push_back(p);
      cloud.label.push_back(object ? m->label : 0);
      cloud.instance.push_back(object ? it->second : kBackgroundInstance);
    }
  });
  return cloud;
}

}  // namespace vantage::mapping
