#include "tools/sim/camera.h"

#include <gtest/gtest.h>

#include "tests/unit/sim/sim_test_util.h"
#include "tools/sim/render.h"

namespace vantage::sim {
namespace {

struct Scene {
  World world;
  int chair = 0, cone = 0;
};

Scene scene() {
  Scene s;
  s.world = test::boxRoom(8, 6, 3);
  Rng rng(1);
  s.chair = addChair(s.world, "chair_01", Pose2{6.0, 3.0, 0.0}, ChairDesign::Office, rng);
  s.cone = addTrafficCone(s.world, "cone_01", Pose2{3.0, 5.0, 0.0});
  s.world.finalize();
  return s;
}

PanoramaModel smallModel() {
  PanoramaModel m;
  m.width = 960;
  m.height = 440;
  return m;
}

int pixelsOf(const cv::Mat& inst, int id) { return cv::countNonZero(inst == id); }

const Detection* find(const DetectionFrame& f, int id) {
  for (const Detection& d : f.detections) {
    if (d.track_id == id) return &d;
  }
  return nullptr;
}

TEST(SimCamera, GroundTruthDetectorReportsEachVisibleTargetWithBoxMaskAndLabel) {
  const Scene s = scene();
  const Panorama p = renderPanorama(s.world, smallModel(), poseFromXyzRpy(3, 3, 0.9, 0, 0, 0));
  const DetectionFrame f = detectInstances(s.world, p.instances, DetectorConfig{}, 1, 0, 42);
  EXPECT_EQ(f.stamp, 42);
  ASSERT_EQ(f.detections.size(), 2u);
  const Detection* chair = find(f, s.chair);
  ASSERT_NE(chair, nullptr);
  EXPECT_EQ(chair->label, "chair");
  EXPECT_GE(chair->score, 0.9f);
  EXPECT_EQ(chair->area(), pixelsOf(p.instances, s.chair));
  // Straight ahead (azimuth 0) is the middle column (Eq. 1).
  EXPECT_NEAR(chair->box.x + chair->box.width / 2.0, 480.0, 6.0);
  for (int y = 0; y < p.instances.rows; ++y) {
    for (int x = 0; x < p.instances.cols; ++x) {
      if (p.instances.at<std::int32_t>(y, x) == s.chair) {
        ASSERT_TRUE(chair->contains(x, y));
      }
    }
  }
  EXPECT_EQ(find(f, s.cone)->label, "traffic_cone");
  // The walls are instances in the image but not targets.
  for (const Instance& inst : s.world.instances()) {
    if (inst.label == "wall") {
      EXPECT_GT(pixelsOf(p.instances, inst.id), 0);
    }
  }
}

TEST(SimCamera, BoxOfAnObjectBehindTheCameraWrapsAcrossTheSeam) {
  const Scene s = scene();
  const Panorama p = renderPanorama(s.world, smallModel(), poseFromXyzRpy(3, 3, 0.9, 0, 0, kPi));
  const DetectionFrame f = detectInstances(s.world, p.instances, DetectorConfig{}, 1, 0, 0);
  const Detection* chair = find(f, s.chair);
  ASSERT_NE(chair, nullptr);
  EXPECT_GT(chair->box.x + chair->box.width, p.instances.cols);
  EXPECT_LT(chair->box.width, p.instances.cols / 4);
  EXPECT_EQ(chair->area(), pixelsOf(p.instances, s.chair));
}

TEST(SimCamera, DetectorDegradationsDoWhatTheySay) {
  const Scene s = scene();
  const Panorama p = renderPanorama(s.world, smallModel(), poseFromXyzRpy(3, 3, 0.9, 0, 0, 0));
  const int area = pixelsOf(p.instances, s.chair);
  DetectorConfig miss;
  miss.false_negative_rate = 1.0;
  EXPECT_TRUE(detectInstances(s.world, p.instances, miss, 1, 0, 0).detections.empty());
  DetectorConfig grow;
  grow.mask_dilate_px = 2;
  EXPECT_GT(find(detectInstances(s.world, p.instances, grow, 1, 0, 0), s.chair)->area(), area);
  DetectorConfig shrink;
  shrink.mask_dilate_px = -2;
  EXPECT_LT(find(detectInstances(s.world, p.instances, shrink, 1, 0, 0), s.chair)->area(), area);
  DetectorConfig confuse;
  confuse.label_confusion_rate = 1.0;
  const DetectionFrame c = detectInstances(s.world, p.instances, confuse, 1, 0, 0);
  EXPECT_EQ(find(c, s.chair)->label, "traffic_cone");
  EXPECT_EQ(find(c, s.cone)->label, "chair");
  DetectorConfig spurious;
  spurious.false_positives_per_frame = 2.0;
  int fp = 0;
  for (int frame = 0; frame < 30; ++frame) {
    for (const Detection& d :
         detectInstances(s.world, p.instances, spurious, 1, frame, 0).detections) {
      if (d.track_id < 0) {
        ++fp;
        EXPECT_GT(d.area(), 0);
      }
    }
  }
  EXPECT_GT(fp, 30);
  EXPECT_LT(fp, 100);
}

TEST(SimCamera, PanoramaColoursFollowLabelsAndShading) {
  const Scene s = scene();
  const Panorama p = renderPanorama(s.world, smallModel(), poseFromXyzRpy(3, 3, 0.9, 0, 0, 0));
  // Every pixel hits something in a closed room, with a depth that fits in it.
  EXPECT_EQ(cv::countNonZero(p.instances == kNoInstance), 0);
  double lo = 0, hi = 0;
  cv::minMaxLoc(p.depth, &lo, &hi);
  EXPECT_GT(lo, 0.05);
  EXPECT_LT(hi, 10.0);
  // The chair is reddish: red channel dominates on its pixels.
  const cv::Scalar mean = cv::mean(p.bgr, p.instances == s.chair);
  EXPECT_GT(mean[2], mean[0] + 30);
}

}  // namespace
}  // namespace vantage::sim
