// The set of object models of §IV-B and their life cycle per camera frame: data association by
// box IoU (a new model below T_iou), model update, ray-cast back, re-centring and merging; the
// summaries the planner and the metrics read.
#pragma once

#include <functional>
#include <span>
#include <unordered_map>
#include <vector>

#include "core/geometry/sectors.h"
#include "core/mapping/fusion.h"
#include "core/mapping/object_model.h"
#include "core/mapping/object_summary.h"

namespace vantage::mapping {

class ObjectMapper {
 public:
  explicit ObjectMapper(const ObjectModelConfig& config = {}, const SectorConfig& sectors = {});

  struct FrameReport {
    std::vector<int> model_of;  // per measurement: model it updated (-1 = ignored); ids may
                                // since have been merged into another model
    std::vector<ObjectModel::Update> updates;  // per measurement
    int associated = 0;                        // measurements that joined an existing model
    int created = 0;                           // new models
    int merged = 0;                            // models absorbed into another
    int recentred = 0;                         // models re-centred
    int removed = 0;                           // models left without voxels and dropped
  };
  // Integrates the measurements of one camera frame. Each model takes at most one measurement of
  // a frame (one image shows an instance once); then each updated model is ray-cast back into its
  // keyframes and re-centred, and overlapping models are merged.
  FrameReport integrate(std::span<const Measurement> measurements);

  // One camera frame as the absence test sees it: where the camera was, its detections, and the
  // models that took a measurement of it (those were seen).
  struct FrameView {
    const PanoramaModel* camera = nullptr;
    Pose3 T_W_C = Pose3::Identity();
    std::span<const Detection> detections;
    std::span<const int> updated;  // model ids (FrameReport::model_of)
    double max_range_m = 8.0;      // the fusion's effective range: farther voxels are no evidence
  };
  // Whether the camera at W_from sees the centre of the model's voxel `key` — nothing that the
  // occupancy map holds occupied or unknown lies between them but the model itself.
  using LineOfSight =
      std::function<bool(const Vec3& W_from, const CellKey& key, const ObjectModel& model)>;
  // The negative evidence of a frame: every model with accepted observations that took no
  // measurement of it, stood within range with at least miss_min_area_px of its voxels in clear
  // view, and lay at most miss_max_covered under the masks of its label, missed it
  // (ObjectModel::noteMiss). A model a mask does cover was maybe hidden in another object's
  // detection: no evidence. Returns the ids of the models this frame rejected.
  std::vector<int> noteAbsences(const FrameView& frame, const LineOfSight& visible);

  const std::vector<ObjectModel>& models() const { return models_; }  // ascending id
  const ObjectModel* find(int id) const;
  std::vector<ObjectSummary> summaries() const;
  // The model owning each voxel with p > 0.5 (the most probable one where models overlap); the
  // dense object clouds are the dense voxels at these keys.
  std::unordered_map<CellKey, int, CellKeyHash> ownership(bool confirmed_only) const;
  const ObjectModelConfig& config() const { return config_; }

 private:
  void mergeOverlapping(FrameReport& report);

  ObjectModelConfig config_;
  SectorConfig sectors_;
  std::vector<ObjectModel> models_;
  int next_id_ = 0;
};

// The line of sight of ObjectMapper::noteAbsences through an occupancy map (which must outlive
// it): from 0.3 m out (past the robot's own body, which the map does not hold) to the voxel's
// centre, the first cell that is occupied or unknown must be the voxel, a cell next to it (the
// two lattices may round apart), or one of the model's own voxels (its near side).
ObjectMapper::LineOfSight occupancyLineOfSight(const OccupancyMap& map);

}  // namespace vantage::mapping
