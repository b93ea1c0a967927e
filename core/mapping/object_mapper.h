// The set of object models of §IV-B and their life cycle per camera frame: data association by
// box IoU (a new model below T_iou), model update, ray-cast back, re-centring and merging; the
// summaries the planner and the metrics read.
#pragma once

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

}  // namespace vantage::mapping
