// The dense-map figures of a run (DESIGN.md "Figures", §V-D): the object map and the background
// map, each as completeness within 2.5 cm and mean error against the ground-truth surfaces.
// Shared by summary.json and the tests that check the acceptance figures.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "core/mapping/object_summary.h"
#include "core/mapping/ply.h"
#include "core/metrics/cloud_metrics.h"
#include "core/metrics/object_metrics.h"

namespace vantage::metrics {

// The ground-truth surfaces: the target objects' samples (all objects together) and the
// background's, both with normals and the same spacing.
struct GtSurfaces {
  SurfaceSamples objects;
  SurfaceSamples background;
};

struct DenseMapAccuracy {
  // The object map as the paper reports it: the clouds of the models that are ground-truth
  // objects (matched, or fragments of one), against the objects' samples. Completeness is over
  // every ground-truth object's samples, so a missed object counts as unreconstructed.
  CloudAccuracy objects;
  // Every counted model's cloud, false positives included, against the objects' samples: a
  // false positive's points (on a wall, say) are far from every object and raise the error.
  CloudAccuracy objects_all_models;
  std::size_t false_positive_models = 0;
  std::size_t false_positive_points = 0;  // points of the false positives' clouds
  // The background cloud: completeness over the background's samples; errors to every surface
  // (background and objects), since a point on an object that no model claimed is not an error
  // of the background's geometry.
  CloudAccuracy background;
};

// `scene` is the labelled dense cloud (instance = model id, kBackgroundInstance = background);
// `mapped` and `matching` say which model ids are ground-truth objects (matchObjects()).
DenseMapAccuracy denseMapAccuracy(const GtSurfaces& gt, const mapping::LabelledCloud& scene,
                                  std::span<const mapping::ObjectSummary> mapped,
                                  const ObjectMatching& matching, double radius_m = 0.025);

}  // namespace vantage::metrics
