// Negative evidence against object models (ObjectMapper::noteAbsences): a model built from a
// spurious detection is rejected once the camera has it in clear view, frame after frame, with no
// detection of its label over it; a real object is never rejected, neither while it is detected
// nor while it is hidden behind something the occupancy map holds, nor while another object's
// mask of its label covers it. The scene is synthetic: LiDAR sweeps with 1.5 cm range noise into
// a real occupancy map, occlusion-aware instance masks, the real fusion.
#include <gtest/gtest.h>

#include <set>

#include "core/mapping/fusion.h"
#include "core/mapping/object_mapper.h"
#include "core/mapping/occupancy_map.h"
#include "tests/unit/core/mapping/synthetic_scene.h"

namespace vantage::mapping {
namespace {

constexpr int kChair = 0;  // a real chair
constexpr int kCrate = 1;  // background, but the detector calls it a chair while `spurious`
constexpr int kPanel = 2;  // background: a tall panel that hides the chair from the far side

struct Rig {
  synth::Scene scene;
  synth::Box chair{Vec3(1.03, -0.27, 0.0), Vec3(1.63, 0.33, 0.87), kChair};
  synth::Box crate{Vec3(-1.55, 1.45, 0.0), Vec3(-0.95, 2.05, 0.7), kCrate};
  synth::Box panel{Vec3(2.2, -0.8, 0.0), Vec3(2.3, 0.9, 2.0), kPanel};
  Pose3 T_B_S = poseFromXyzRpy(0.0, 0.0, 0.6, 0, 0, 0);
  Pose3 T_B_C = poseFromXyzRpy(0.05, 0.0, 0.45, 0, 0, 0);
  PanoramaModel cam;
  FusionConfig fusion;
  OccupancyMap occupancy;
  ObjectMapper objects;
  bool spurious = false;
  std::vector<int> rejected;  // ids, in the order they were rejected
  int k = 0;

  Rig() {
    cam.width = 720;
    cam.height = 330;
    scene.boxes = {chair, crate, panel};
    scene.boxes.push_back({Vec3(-5.1, -5.1, 0), Vec3(5.1, -5.0, 3), -1});
    scene.boxes.push_back({Vec3(-5.1, 5.0, 0), Vec3(5.1, 5.1, 3), -1});
    scene.boxes.push_back({Vec3(-5.1, -5.1, 0), Vec3(-5.0, 5.1, 3), -1});
    scene.boxes.push_back({Vec3(5.0, -5.1, 0), Vec3(5.1, 5.1, 3), -1});
  }

  // One stop at p: a sweep into the map, then a frame with the masks of what the detector
  // reports (`chair_seen`: the chair's, when it is visible; the crate's while `spurious`, or
  // `crate_under` — the crate's pixels reported as a chair detection — when asked).
  void stop(const Vec3& p, double yaw, bool chair_seen = true) {
    const Pose3 T_W_B = poseFromXyzRpy(p.x(), p.y(), 0.0, 0, 0, yaw);
    const TimeNs t0 = (++k) * kNsPerSec;
    const PoseHistory poses = synth::staticPoses(T_W_B, t0 - kNsPerSec / 2, t0 + kNsPerSec / 2);
    const LidarScan scan = synth::scanScene(
        scene, [&](TimeNs) { return T_W_B; }, T_B_S, synth::LidarModel{}, t0, 0.015, 300 + k);
    const RegisteredScan reg = registerScan(scan, poses, T_B_S);
    occupancy.insertScan(reg.W_origins, reg.W_points);

    CameraFrame frame;
    frame.stamp = t0 + 50 * kNsPerMs;
    frame.model = cam;
    frame.T_B_C = T_B_C;
    DetectionFrame dets{frame.stamp, {}};
    const Pose3 T_W_C = T_W_B * T_B_C;
    if (chair_seen) {
      if (auto d = synth::renderDetection(scene, kChair, T_W_C, cam, "chair"))
        dets.detections.push_back(*d);
    }
    if (spurious) {
      if (auto d = synth::renderDetection(scene, kCrate, T_W_C, cam, "chair"))
        dets.detections.push_back(*d);
    }
    const FusionResult r = fuse(reg, frame, dets, poses, fusion);
    ASSERT_EQ(r.status, FusionStatus::Ok) << r.message;
    const auto rep = objects.integrate(r.measurements);
    ObjectMapper::FrameView view;
    view.camera = &cam;
    view.T_W_C = T_W_C;
    view.detections = dets.detections;
    view.updated = rep.model_of;
    view.max_range_m = fusion.max_range_m;
    for (int id : objects.noteAbsences(view, occupancyLineOfSight(occupancy)))
      rejected.push_back(id);
  }

  // The model whose box holds the centre of box b, or null.
  const ObjectModel* modelAt(const synth::Box& b) const {
    const Vec3 c = 0.5 * (b.lo + b.hi);
    for (const ObjectModel& m : objects.models()) {
      if (m.box().inflated(0.05).contains(c)) return &m;
    }
    return nullptr;
  }
};

double yawTo(const Vec3& from, const synth::Box& b) {
  const Vec3 c = 0.5 * (b.lo + b.hi);
  return std::atan2(c.y() - from.y(), c.x() - from.x());
}

// Three stops south-west of the crate with the detector calling it a chair: enough to confirm
// a "chair" model of it (confirm_observations = 3). Leaves the detector in that state.
void spuriousViews(Rig& rig) {
  rig.spurious = true;
  for (const Vec3& p : {Vec3(-2.5, 0.0, 0), Vec3(-2.2, -0.2, 0), Vec3(-1.9, -0.4, 0)})
    rig.stop(p, yawTo(p, rig.crate));
}

// The spurious detections confirm a crate "chair" from the south-west; from then on the detector
// reports only the real chair, and four stops round the crate show it in clear view.
TEST(ObjectAbsence, AModelTheDetectorNoLongerConfirmsInClearViewIsRejected) {
  Rig rig;
  spuriousViews(rig);
  const ObjectModel* crate = rig.modelAt(rig.crate);
  ASSERT_NE(crate, nullptr);
  const int crate_id = crate->id();
  EXPECT_TRUE(crate->confirmed());
  rig.spurious = false;
  const Vec3 around[] = {Vec3(0.5, 1.7, 0),  Vec3(0.5, 2.6, 0),  Vec3(-1.2, 3.6, 0),
                         Vec3(-0.2, 3.4, 0), Vec3(-2.8, 2.9, 0), Vec3(-3.0, 1.8, 0),
                         Vec3(-2.6, 0.7, 0), Vec3(0.3, 0.9, 0)};
  std::vector<int> misses;
  for (const Vec3& p : around) {
    rig.stop(p, yawTo(p, rig.crate));
    misses.push_back(rig.objects.find(crate_id)->misses());
    if (!rig.rejected.empty()) break;
  }
  ASSERT_EQ(rig.rejected, std::vector<int>{crate_id});
  // From the north (stops 3 and 4) the camera sees the crate's north face, which the model —
  // built from the south-west — does not hold: its voxels are hidden behind it, no evidence.
  EXPECT_EQ(misses, (std::vector<int>{1, 2, 2, 2, 3, 4, 5, 6}));
  EXPECT_EQ(rig.objects.config().reject_misses, 6);
  crate = rig.objects.find(crate_id);
  ASSERT_NE(crate, nullptr);
  EXPECT_TRUE(crate->rejected());
  EXPECT_FALSE(crate->confirmed());
  // The summaries say so (the planner and the outputs skip unconfirmed models).
  bool found = false;
  for (const ObjectSummary& s : rig.objects.summaries()) {
    if (s.id != crate_id) continue;
    found = true;
    EXPECT_TRUE(s.rejected);
    EXPECT_FALSE(s.confirmed);
  }
  EXPECT_TRUE(found);
  // Nor does it own voxels of the scene cloud any more.
  for (const auto& [key, id] : rig.objects.ownership(/*confirmed_only=*/true))
    EXPECT_NE(id, crate_id);

  // The real chair, detected in every one of those frames, is an object throughout.
  const ObjectModel* chair = rig.modelAt(rig.chair);
  ASSERT_NE(chair, nullptr);
  EXPECT_FALSE(chair->rejected());
  EXPECT_EQ(chair->misses(), 0);
}

// Hidden behind the panel (which the map holds), the undetected chair gathers no misses; in
// clear view but undetected it does — the same stops with the panel's side swapped show that the
// test tells the two apart.
TEST(ObjectAbsence, AnObjectHiddenBehindWhatTheMapHoldsIsNoEvidence) {
  Rig rig;
  for (const Vec3& p : {Vec3(-1.0, 0.0, 0), Vec3(-0.8, -1.0, 0), Vec3(-0.8, 1.0, 0)})
    rig.stop(p, yawTo(p, rig.chair));
  const ObjectModel* chair = rig.modelAt(rig.chair);
  ASSERT_NE(chair, nullptr);
  ASSERT_TRUE(chair->confirmed());
  const int chair_id = chair->id();
  // Behind the panel, east of it: the detector (occlusion-aware) does not see the chair.
  for (int i = 0; i < 10; ++i) {
    const Vec3 p(3.6, -0.3 + 0.06 * i, 0);
    rig.stop(p, yawTo(p, rig.chair), /*chair_seen=*/false);
  }
  chair = rig.objects.find(chair_id);
  ASSERT_NE(chair, nullptr);
  EXPECT_EQ(chair->misses(), 0);
  EXPECT_TRUE(rig.rejected.empty());
  EXPECT_TRUE(chair->confirmed());
  // In clear view from the west, the same "detector failure" does count.
  for (int i = 0; i < 3; ++i) {
    const Vec3 p(-1.0, -0.3 + 0.3 * i, 0);
    rig.stop(p, yawTo(p, rig.chair), /*chair_seen=*/false);
  }
  chair = rig.objects.find(chair_id);
  ASSERT_NE(chair, nullptr);
  EXPECT_EQ(chair->misses(), 3);
  EXPECT_FALSE(chair->rejected());  // 3 < reject_misses
  // One accepted observation clears the count.
  rig.stop(Vec3(-1.0, 0.0, 0), yawTo(Vec3(-1.0, 0.0, 0), rig.chair));
  EXPECT_EQ(rig.objects.find(chair_id)->misses(), 0);
}

// A mask of the model's label over it is no evidence against it, even when no measurement of
// the frame updated the model (here: the fusion asks for more points than any cluster has, as
// when the detection's points went to another model or failed the fusion's tests).
TEST(ObjectAbsence, AModelUnderAMaskOfItsLabelIsNoEvidence) {
  Rig rig;
  spuriousViews(rig);
  const ObjectModel* crate = rig.modelAt(rig.crate);
  ASSERT_NE(crate, nullptr);
  const int crate_id = crate->id();
  ASSERT_EQ(crate->misses(), 0);
  rig.fusion.min_points = 1000000;
  for (int i = 0; i < 8; ++i) {
    const Vec3 p(0.5, 1.2 + 0.25 * i, 0);
    rig.stop(p, yawTo(p, rig.crate));
  }
  EXPECT_EQ(rig.objects.find(crate_id)->misses(), 0);
  EXPECT_TRUE(rig.rejected.empty());
  // The same stops without the crate's mask: misses.
  rig.spurious = false;
  for (int i = 0; i < 3; ++i) {
    const Vec3 p(0.5, 1.2 + 0.25 * i, 0);
    rig.stop(p, yawTo(p, rig.crate));
  }
  EXPECT_EQ(rig.objects.find(crate_id)->misses(), 3);
}

// After a rejection, accepted observations from restore_sectors different sectors bring the
// model back; observations from one direction (the spurious view again) do not.
TEST(ObjectAbsence, AcceptedObservationsFromSeveralSectorsRestoreARejectedModel) {
  Rig rig;
  spuriousViews(rig);
  const int crate_id = rig.modelAt(rig.crate)->id();
  rig.spurious = false;
  for (int i = 0; i < 12 && rig.rejected.empty(); ++i) {
    const Vec3 p(0.5, 1.2 + 0.25 * i, 0);
    rig.stop(p, yawTo(p, rig.crate));
  }
  ASSERT_EQ(rig.rejected, std::vector<int>{crate_id});
  // The spurious view again, from the same side: still rejected.
  spuriousViews(rig);
  EXPECT_TRUE(rig.objects.find(crate_id)->rejected());
  // Detected from all round: the "crate chair" is a chair after all.
  const Vec3 c = 0.5 * (rig.crate.lo + rig.crate.hi);
  for (int m = 0; m < 8; ++m) {
    const Vec2 d = sectorDirection(m, 8);
    const Vec3 p(c.x() + 1.5 * d.x(), c.y() + 1.5 * d.y(), 0);
    rig.stop(p, yawTo(p, rig.crate));
  }
  const ObjectModel* crate = rig.objects.find(crate_id);
  ASSERT_NE(crate, nullptr);
  EXPECT_FALSE(crate->rejected());
  EXPECT_TRUE(crate->confirmed());
}

TEST(ObjectAbsence, RejectMissesZeroTurnsTheTestOff) {
  ObjectModelConfig cfg;
  cfg.reject_misses = 0;
  ObjectModel m(0, "chair", cfg, SectorConfig{});
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(m.noteMiss());
  EXPECT_FALSE(m.rejected());
}

TEST(MaskNear, FindsMaskPixelsWithinTheSquareAcrossTheWrap) {
  cv::Mat mask(4, 6, CV_8U, cv::Scalar(0));
  mask.at<std::uint8_t>(2, 5) = 255;  // image x = (98 + 5) mod 100 = 3, y = 12
  const cv::Rect box(98, 10, 6, 4);
  EXPECT_TRUE(maskNear(box, mask, 100, 3.5, 12.5, 0.0));
  EXPECT_TRUE(maskNear(box, mask, 100, 5.2, 12.5, 2.0));
  EXPECT_FALSE(maskNear(box, mask, 100, 6.5, 12.5, 2.0));
  EXPECT_FALSE(maskNear(box, mask, 100, 3.5, 15.5, 2.0));
  EXPECT_TRUE(maskNear(box, mask, 100, 3.5, 14.5, 2.0));
}

}  // namespace
}  // namespace vantage::mapping
