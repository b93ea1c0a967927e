#include "core/mapping/semantic_cloud.h"

#include <algorithm>
#include <map>

namespace vantage::mapping {

namespace {

// Marks foot[i] for the points of one voxel below the cut at ground_z that hang down from the
// object's points above it: within ground_reach_m horizontally of one of those, and reached from
// above in vertical steps of at most ground_reach_step_m through points so marked.
void footPoints(std::span<const Vec3f> pts, double ground_z, const SceneCloudOptions& options,
                std::vector<std::uint8_t>& foot) {
  const auto cut = static_cast<float>(ground_z);
  const auto r2 = static_cast<float>(options.ground_reach_m * options.ground_reach_m);
  const auto step = static_cast<float>(options.ground_reach_step_m);
  std::vector<std::uint32_t> above, below;
  for (std::uint32_t i = 0; i < pts.size(); ++i) (pts[i].z() >= cut ? above : below).push_back(i);
  if (above.empty() || below.empty()) return;
  const auto near_xy = [&](std::uint32_t a, std::uint32_t b) {
    return (pts[a] - pts[b]).head<2>().squaredNorm() <= r2;
  };
  // Under the object at all: within reach of a point above the cut.
  std::erase_if(below, [&](std::uint32_t i) {
    return std::none_of(above.begin(), above.end(), [&](std::uint32_t a) { return near_xy(a, i); });
  });
  // From the top down, each point hangs from a point above it, a step at most higher.
  std::sort(below.begin(), below.end(), [&](std::uint32_t a, std::uint32_t b) {
    return pts[a].z() > pts[b].z() || (pts[a].z() == pts[b].z() && a < b);
  });
  std::vector<std::uint32_t> hung = above;
  for (std::uint32_t i : below) {
    const bool hangs = std::any_of(hung.begin(), hung.end(), [&](std::uint32_t q) {
      const float dz = pts[q].z() - pts[i].z();
      return dz >= 0.0f && dz <= step && near_xy(q, i);
    });
    if (!hangs) continue;
    foot[i] = 1;
    hung.push_back(i);
  }
}

}  // namespace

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
  std::vector<Vec3f> scratch;
  std::vector<std::uint8_t> foot;
  dense.forEachVoxel(
      min_points, [&](const CellKey& key, std::uint32_t, std::span<const Vec3f> kept) {
        std::span<const Vec3f> pts = kept;
        if (planarity > 0.0) {
          scratch.assign(kept.begin(), kept.end());
          projectOntoPlane(scratch, planarity);
          pts = scratch;
        }
        const Vec3 centre = (key.cast<double>() + Vec3::Constant(0.5)) * res;
        const auto it = owner.find(model_key(centre));
        const ModelInfo* m = it == owner.end() ? nullptr : &info.at(it->second);
        // Points below the ground cut that stay with the object (a leg's foot): see
        // SceneCloudOptions::ground_reach_m.
        foot.assign(pts.size(), 0);
        if (m && options.drop_object_ground && options.ground_reach_m > 0.0)
          footPoints(pts, m->ground_z, options, foot);
        const std::size_t n = std::min(cap, pts.size());
        for (std::size_t i = 0; i < n; ++i) {
          const Vec3f& p = pts[n == pts.size() ? i : i * pts.size() / n];
          const std::size_t k = n == pts.size() ? i : i * pts.size() / n;
          const bool object = m && !(options.drop_object_ground && p.z() < m->ground_z && !foot[k]);
          cloud.points.push_back(p);
          cloud.label.push_back(object ? m->label : 0);
          cloud.instance.push_back(object ? it->second : kBackgroundInstance);
        }
      });
  return cloud;
}

}  // namespace vantage::mapping
