// What the rest of vantage (planning, metrics, outputs) reads of an object model (§IV-B):
// a plain, copyable summary produced by the object mapper after each update.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/time.h"
#include "core/geometry/aabb.h"
#include "core/geometry/types.h"

namespace vantage::mapping {

// The best observation taken so far from inside one sector S_m of an object.
struct SectorObservation {
  bool observed = false;       // a valid detection of the object was taken from inside the sector
  double best_score = 0.0;     // observation score of the best valid observation (mask area, px)
  TimeNs stamp = 0;            // when that observation was taken
  Vec3 W_from = Vec3::Zero();  // the sensor position it was taken from
  int keyframe = -1;           // index of the sector's keyframe in the model (-1 = none)
};

struct ObjectSummary {
  int id = -1;                             // model id, stable for the life of the model
  std::string label;                       // semantic label
  Aabb3 W_box;                             // box of the model's voxels with p > 0.5
  Vec3 W_center = Vec3::Zero();            // centre of mass of those voxels
  std::vector<Vec3f> W_voxels;             // centres of the model's voxels with p > 0.5
  std::vector<SectorObservation> sectors;  // one per sector, M entries
  // Where the accepted observations were taken from (sensor positions, one per 0.1 m cell, in
  // the order first seen): which sectors of a ground-truth object a valid detection was taken
  // from is measured on these (metrics::vpCompleteness), not on the model's own sectors.
  std::vector<Vec3> W_observed_from;
  int observations = 0;    // accepted measurements integrated
  bool confirmed = false;  // enough valid observations to be reported as an object
  bool rejected = false;   // seen in clear view without being detected (ObjectModel::noteMiss)
};

}  // namespace vantage::mapping
