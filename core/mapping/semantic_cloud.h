// The dense map products of §IV-B: the dense cloud split into the background and one cloud per
// object model, by which model owns each voxel, labelled for PLY export.
#pragma once

#include "core/mapping/dense_cloud.h"
#include "core/mapping/object_mapper.h"
#include "core/mapping/ply.h"

namespace vantage::mapping {

struct SceneCloudOptions {
  int min_points_per_voxel = -1;  // -1: the dense cloud's config
  int max_points_per_voxel = 0;   // 0: every kept point
  double planarity = -1.0;        // -1: the dense cloud's config; 0: raw points
  bool confirmed_only = true;     // only confirmed models claim their voxels
  // Points of an object's voxels below the model's ground height (the floor under the robot plus
  // the fusion's ground_height_m) are floor: they stay in the background.
  bool drop_object_ground = true;
  // ...except where the object reaches down through the cut: a point below it within this of
  // one of the voxel's object points above the cut stays with the object (a leg's foot; the
  // floor lies at least the cut's height, 5 cm, below what stands above it, as under a chair's
  // base). Not transitive, so it cannot spread over the floor. 0 = the flat cut.
  double ground_reach_m = 0.03;
};

// Every extracted point labelled: instance = owning model id (kBackgroundInstance for the
// background), label = index of the model's label in cloud.labels (0 = "background").
LabelledCloud extractSceneCloud(const DenseCloud& dense, const ObjectMapper& objects,
                                const SceneCloudOptions& options = {});

}  // namespace vantage::mapping
