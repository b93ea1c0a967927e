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
  // ...except where the object reaches down through the cut (a leg's foot, down to the floor it
  // stands on): a point below the cut stays with the object when it lies within ground_reach_m
  // horizontally of one of the voxel's object points above the cut (range noise scatters a
  // thin leg's returns about σ across, so the test is on a vertical cylinder, not a ball) and
  // hangs from them: a point above it within ground_reach_m horizontally, at most
  // ground_reach_step_m higher, is above the cut or kept the same way. The floor under a
  // chair's base lies a gap below it (the cut's height at least): it stays in the background.
  // ground_reach_m 0 = the flat cut.
  double ground_reach_m = 0.03;
  double ground_reach_step_m = 0.025;
};

// Every extracted point labelled: instance = owning model id (kBackgroundInstance for the
// background), label = index of the model's label in cloud.labels (0 = "background").
LabelledCloud extractSceneCloud(const DenseCloud& dense, const ObjectMapper& objects,
                                const SceneCloudOptions& options = {});

}  // namespace vantage::mapping
