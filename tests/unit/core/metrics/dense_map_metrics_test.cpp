#include "core/metrics/dense_map_metrics.h"

#include <gtest/gtest.h>

namespace vantage::metrics {
namespace {

// Samples of the square [x0, x0 + 1] × [0, 1] at height z, normal up, 1 cm apart.
SurfaceSamples square(double x0, double z) {
  SurfaceSamples s;
  s.spacing_m = 0.01;
  for (int i = 0; i <= 100; ++i) {
    for (int j = 0; j <= 100; ++j) {
      s.points.emplace_back(static_cast<float>(x0 + 0.01 * i), static_cast<float>(0.01 * j),
                            static_cast<float>(z));
      s.normals.emplace_back(0.0f, 0.0f, 1.0f);
    }
  }
  return s;
}

void add(mapping::LabelledCloud& c, const std::vector<Vec3f>& pts, std::int32_t instance,
         float dz) {
  for (const Vec3f& p : pts) {
    c.points.push_back(p + Vec3f(0, 0, dz));
    c.label.push_back(instance == mapping::kBackgroundInstance ? 0 : 1);
    c.instance.push_back(instance);
  }
}

TEST(DenseMapAccuracy, MeasuresTheObjectsModelsAndCountsFalsePositivesApart) {
  GtSurfaces gt;
  gt.objects = square(0.0, 0.5);     // the object: a table top at 0.5 m
  gt.background = square(3.0, 0.0);  // the floor beside it
  mapping::LabelledCloud scene;
  scene.labels = {"background", "chair"};
  add(scene, gt.objects.points, 7, 0.01f);    // model 7 on the object, 1 cm high
  add(scene, gt.background.points, 9, 0.0f);  // model 9: a false positive on the floor
  add(scene, gt.background.points, mapping::kBackgroundInstance, 0.0f);
  std::vector<mapping::ObjectSummary> mapped(3);
  mapped[0].id = 7;
  mapped[1].id = 9;
  mapped[2].id = 11;  // not counted (unconfirmed): owns nothing
  ObjectMatching m;
  m.mapped_to_gt = {0, -1, -2};
  const DenseMapAccuracy a = denseMapAccuracy(gt, scene, mapped, m);
  EXPECT_DOUBLE_EQ(a.objects.completeness, 1.0);
  EXPECT_NEAR(a.objects.mean_error_m, 0.01, 1e-4);
  EXPECT_EQ(a.objects.reconstructed_points, gt.objects.points.size());
  EXPECT_EQ(a.false_positive_models, 1u);
  EXPECT_EQ(a.false_positive_points, gt.background.points.size());
  // With the false positive: half the points are ≥ 2.5 m off the object.
  EXPECT_GT(a.objects_all_models.mean_error_m, 1.0);
  EXPECT_DOUBLE_EQ(a.background.completeness, 1.0);
  EXPECT_NEAR(a.background.mean_error_m, 0.0, 1e-6);
}

}  // namespace
}  // namespace vantage::metrics
