// The §IV-A/§IV-B pipeline on a synthetic room: LiDAR sweeps with 1.5 cm range noise and
// occlusion-aware instance masks from eight stops around an object → fusion → object models →
// dense clouds split into background and objects.
#include <gtest/gtest.h>

#include "core/mapping/dense_cloud.h"
#include "core/mapping/fusion.h"
#include "core/mapping/object_mapper.h"
#include "core/mapping/semantic_cloud.h"
#include "tests/unit/core/mapping/synthetic_scene.h"

namespace vantage::mapping {
namespace {

// Distance from p to the surface of box b (inside or outside).
double distanceToBoxSurface(const Vec3& p, const synth::Box& b) {
  const Vec3 out = (b.lo - p).cwiseMax(p - b.hi).cwiseMax(Vec3::Zero());
  if (out.squaredNorm() > 0) return out.norm();
  return std::min((p - b.lo).minCoeff(), (b.hi - p).minCoeff());
}

struct Pipeline {
  synth::Scene scene;
  synth::Box chair{Vec3(1.03, -0.27, 0.0), Vec3(1.63, 0.33, 0.87), 0};
  synth::Box cabinet{Vec3(-1.6, 1.4, 0.0), Vec3(-0.9, 2.0, 0.7), 1};
  Pose3 T_B_S = poseFromXyzRpy(0.0, 0.0, 0.6, 0, 0, 0);
  Pose3 T_B_C = poseFromXyzRpy(0.05, 0.0, 0.45, 0, 0, 0);
  PanoramaModel cam;
  FusionConfig fusion;
  ObjectMapper objects;
  DenseCloud dense;
  std::vector<FusionResult> results;
  std::vector<Vec3f> all_points;  // every stored return, for the store-everything reference

  Pipeline() {
    cam.width = 720;
    cam.height = 330;
    scene.boxes = {chair, cabinet};
    // A 10 m × 10 m room.
    scene.boxes.push_back({Vec3(-5.1, -5.1, 0), Vec3(5.1, -5.0, 3), -1});
    scene.boxes.push_back({Vec3(-5.1, 5.0, 0), Vec3(5.1, 5.1, 3), -1});
    scene.boxes.push_back({Vec3(-5.1, -5.1, 0), Vec3(-5.0, 5.1, 3), -1});
    scene.boxes.push_back({Vec3(5.0, -5.1, 0), Vec3(5.1, 5.1, 3), -1});
  }

  // A stop at p facing the chair: one sweep, one frame with the masks of the visible objects.
  void stop(int k, const Vec3& p) {
    const Vec3 c = 0.5 * (chair.lo + chair.hi);
    const double yaw = std::atan2(c.y() - p.y(), c.x() - p.x());
    const Pose3 T_W_B = poseFromXyzRpy(p.x(), p.y(), 0.0, 0, 0, yaw);
    const TimeNs t0 = (k + 1) * kNsPerSec;
    const PoseHistory poses = synth::staticPoses(T_W_B, t0 - kNsPerSec / 2, t0 + kNsPerSec / 2);
    synth::LidarModel lidar;
    const LidarScan scan = synth::scanScene(
        scene, [&](TimeNs) { return T_W_B; }, T_B_S, lidar, t0, 0.015, 100 + k);
    const RegisteredScan reg = registerScan(scan, poses, T_B_S);
    dense.insert(reg);
    for (std::size_t i = 0; i < reg.size(); ++i) {
      const float r = reg.range_m[i];
      if (r >= dense.config().min_range_m && r <= dense.config().max_range_m) {
        all_points.push_back(reg.W_points[i]);
      }
    }

    CameraFrame frame;
    frame.stamp = t0 + 50 * kNsPerMs;
    frame.model = cam;
    frame.T_B_C = T_B_C;
    frame.bgr = cv::Mat(cam.height, cam.width, CV_8UC3, cv::Scalar(20 * k, 100, 200));
    DetectionFrame dets{frame.stamp, {}};
    const Pose3 T_W_C = T_W_B * T_B_C;
    for (const auto& [id, label] : {std::pair{0, "chair"}, std::pair{1, "chair"}}) {
      if (auto d = synth::renderDetection(scene, id, T_W_C, cam, label))
        dets.detections.push_back(*d);
    }
    results.push_back(fuse(reg, frame, dets, poses, fusion));
    objects.integrate(results.back().measurements);
  }

  void run() {
    const Vec3 c = 0.5 * (chair.lo + chair.hi);
    for (int k = 0; k < 8; ++k) {
      const Vec2 d = sectorDirection(k, 8);
      stop(k, Vec3(c.x() + 2.5 * d.x(), c.y() + 2.5 * d.y(), 0.0));
    }
  }
};

// Points bucketed in cells of the query radius: a radius query looks at 27 cells.
class RadiusIndex {
 public:
  RadiusIndex(const std::vector<Vec3f>& pts, double radius) : pts_(pts), r_(radius) {
    for (std::size_t i = 0; i < pts.size(); ++i) cells_[key(pts[i].cast<double>())].push_back(i);
  }
  bool anyWithin(const Vec3& q) const {
    const CellKey k = key(q);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(k + CellKey(dx, dy, dz));
          if (it == cells_.end()) continue;
          for (std::size_t i : it->second) {
            if ((pts_[i].cast<double>() - q).squaredNorm() <= r_ * r_) return true;
          }
        }
      }
    }
    return false;
  }

 private:
  CellKey key(const Vec3& p) const {
    return CellKey(static_cast<int>(std::floor(p.x() / r_)),
                   static_cast<int>(std::floor(p.y() / r_)),
                   static_cast<int>(std::floor(p.z() / r_)));
  }
  const std::vector<Vec3f>& pts_;
  double r_;
  std::unordered_map<CellKey, std::vector<std::size_t>, CellKeyHash> cells_;
};

// The drive is run once for the tests below.
class ObjectPipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    pipeline_ = new Pipeline;
    pipeline_->run();
  }
  static void TearDownTestSuite() {
    delete pipeline_;
    pipeline_ = nullptr;
  }
  static Pipeline* pipeline_;
};
Pipeline* ObjectPipeline::pipeline_ = nullptr;

TEST_F(ObjectPipeline, BuildsOneConfirmedModelPerObjectSeenFromAllSectors) {
  Pipeline& pl = *pipeline_;
  for (const FusionResult& r : pl.results) ASSERT_EQ(r.status, FusionStatus::Ok) << r.message;
  const auto summaries = pl.objects.summaries();
  ASSERT_EQ(summaries.size(), 2u);
  const ObjectSummary& chair = summaries[0];
  EXPECT_TRUE(chair.confirmed);
  EXPECT_EQ(chair.observations, 8);
  for (int m = 0; m < 8; ++m) {
    EXPECT_TRUE(chair.sectors[m].observed) << "sector " << m;
    EXPECT_EQ(chair.sectors[m].keyframe, m);
    EXPECT_GT(chair.sectors[m].best_score, 500);  // mask area, px
  }
  const Aabb3 truth = Aabb3::fromMinMax(pl.chair.lo, pl.chair.hi);
  // 0.1 m voxels around a 0.6 m box off the lattice, plus a layer that range noise reaches:
  // at best IoU 0.71, with one extra layer on two sides 0.54.
  EXPECT_GT(iou(chair.W_box, truth), 0.5)
      << chair.W_box.min.transpose() << " / " << chair.W_box.max.transpose();
  // No floor or wall voxel in the model: every voxel centre within a voxel of the chair.
  for (const Vec3f& v : chair.W_voxels) {
    EXPECT_TRUE(truth.inflated(0.1).contains(v.cast<double>())) << v.transpose();
  }
  EXPECT_EQ(summaries[1].label, "chair");
  EXPECT_GT(iou(summaries[1].W_box, Aabb3::fromMinMax(pl.cabinet.lo, pl.cabinet.hi)), 0.5);

  // Keyframes keep the picture of the object.
  const ObjectModel* model = pl.objects.find(chair.id);
  ASSERT_NE(model, nullptr);
  const Keyframe* kf = model->keyframe(3);
  ASSERT_NE(kf, nullptr);
  EXPECT_EQ(kf->image.cols, kf->box.width);
  EXPECT_EQ(kf->image.rows, kf->box.height);
  EXPECT_EQ(kf->image.at<cv::Vec3b>(0, 0)[0], 20 * 3);
}

struct CloudQuality {
  double completeness = 0;
  double mean_error_m = 0;
  std::size_t points = 0;
};

// §V-D on the chair: completeness = share of true surface points (the four sides the LiDAR sees,
// above the ground cut) with a reconstructed point within 2.5 cm; mean error = mean distance of
// the reconstructed points to the true surface.
CloudQuality quality(const std::vector<Vec3f>& pts, const synth::Box& b) {
  CloudQuality q;
  q.points = pts.size();
  if (pts.empty()) return q;
  double sum = 0;
  for (const Vec3f& p : pts) sum += distanceToBoxSurface(p.cast<double>(), b);
  q.mean_error_m = sum / pts.size();
  std::vector<Vec3> truth;
  for (double z = 0.06; z <= b.hi.z(); z += 0.01) {
    for (double s = 0.0; s <= 1.0; s += 0.01 / 0.6) {
      truth.emplace_back(b.lo.x() + s * (b.hi.x() - b.lo.x()), b.lo.y(), z);
      truth.emplace_back(b.lo.x() + s * (b.hi.x() - b.lo.x()), b.hi.y(), z);
      truth.emplace_back(b.lo.x(), b.lo.y() + s * (b.hi.y() - b.lo.y()), z);
      truth.emplace_back(b.hi.x(), b.lo.y() + s * (b.hi.y() - b.lo.y()), z);
    }
  }
  const RadiusIndex index(pts, 0.025);
  std::size_t covered = 0;
  for (const Vec3& g : truth) covered += index.anyWithin(g) ? 1 : 0;
  q.completeness = static_cast<double>(covered) / truth.size();
  return q;
}

TEST_F(ObjectPipeline, ObjectDenseCloudMeetsTheAccuracyTargets) {
  Pipeline& pl = *pipeline_;
  const LabelledCloud cloud = extractSceneCloud(pl.dense, pl.objects, {.planarity = 0.0});
  ASSERT_EQ(cloud.labels.size(), 2u);
  const auto summaries = pl.objects.summaries();
  ASSERT_FALSE(summaries.empty());
  const int id = summaries[0].id;
  const LabelledCloud chair = cloud.subset(id);
  const LabelledCloud background = cloud.subset(kBackgroundInstance);
  ASSERT_GT(chair.size(), 1000u);

  // The reference: every return that fell in the chair's voxels, above the ground cut.
  const auto owner = pl.objects.ownership(true);
  const double ground_z = pl.objects.find(id)->groundZ();
  std::vector<Vec3f> every;
  for (const Vec3f& p : pl.all_points) {
    const auto it = owner.find(pl.dense.keyOf(p.cast<double>()));
    if (it != owner.end() && it->second == id && p.z() >= ground_z) every.push_back(p);
  }
  const CloudQuality ref = quality(every, pl.chair);
  const CloudQuality ours = quality(chair.points, pl.chair);
  const CloudQuality flat =
      quality(extractSceneCloud(pl.dense, pl.objects).subset(id).points, pl.chair);
  for (const auto& [name, q] : {std::pair{"every point", ref}, std::pair{"reservoir", ours},
                                std::pair{"reservoir+plane", flat}}) {
    std::printf("chair dense cloud, %-16s %7zu points, completeness %.4f, mean error %.2f cm\n",
                name, q.points, q.completeness, 100 * q.mean_error_m);
  }
  RecordProperty("object_completeness", std::to_string(flat.completeness));
  RecordProperty("object_mean_error_m", std::to_string(flat.mean_error_m));
  EXPECT_GE(ours.completeness, 0.97);
  EXPECT_LE(ours.mean_error_m, 0.0175);
  EXPECT_GE(flat.completeness, 0.97);
  EXPECT_LE(flat.mean_error_m, 0.0175);
  // Equal accuracy to keeping every return.
  EXPECT_GE(ours.completeness, ref.completeness - 0.002);
  EXPECT_LE(ours.mean_error_m, ref.mean_error_m + 0.0005);
  // Planes projected (the default extraction): half the error, a few edge points lost.
  EXPECT_GE(flat.completeness, ref.completeness - 0.005);
  EXPECT_LT(flat.mean_error_m, 0.6 * ref.mean_error_m);

  // The background keeps the floor and the walls, not the chair.
  ASSERT_GT(background.size(), 10000u);
  std::size_t chair_in_background = 0;
  for (const Vec3f& p : background.points) {
    const Vec3 q = p.cast<double>();
    if (q.z() > 0.1 && distanceToBoxSurface(q, pl.chair) < 0.03) ++chair_in_background;
  }
  EXPECT_LT(chair_in_background, chair.size() / 50);
}

}  // namespace
}  // namespace vantage::mapping
