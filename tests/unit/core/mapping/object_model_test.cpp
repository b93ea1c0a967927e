// The rules of §IV-B, one test each: association by IoU, keyframe by mask score, Bernoulli
// keyframe validity, merging, re-centring and the occlusion-aware ray-cast back.
#include "core/mapping/object_model.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/mapping/object_mapper.h"
#include "tests/unit/core/mapping/synthetic_scene.h"

namespace vantage::mapping {
namespace {

// A chair-sized box whose surface points fill the voxel box [0, 0.6] × [0, 0.6] × [0, 0.9].
const Vec3 kChairLo(0.05, 0.05, 0.05);
const Vec3 kChairHi(0.55, 0.55, 0.85);
const Vec3 kChairCentre(0.3, 0.3, 0.45);

std::vector<Vec3f> surface(const Vec3& lo, const Vec3& hi) {
  return synth::boxSurface(lo, hi, 0.05);
}

// A camera position inside sector m of an object centred at c, 2 m from the centre.
Vec3 inSector(int m, const Vec3& c = kChairCentre) {
  const Vec2 d = sectorDirection(m, 8);
  return Vec3(c.x() + 2.0 * d.x(), c.y() + 2.0 * d.y(), 0.6);
}

// A measurement without mask or depth: the ray-cast back leaves its voxels alone, so these tests
// see only the rule under test.
Measurement measurement(const std::vector<Vec3f>& pts, const Vec3& from, TimeNs stamp,
                        const std::string& label = "chair", int area_px = 1000) {
  Measurement z;
  z.stamp = stamp;
  z.label = label;
  z.W_points = pts;
  z.T_W_C = Pose3::Identity();
  z.T_W_C.translation() = from;
  z.mask_area_px = area_px;
  return z;
}

ObjectMapper::FrameReport integrate(ObjectMapper& mapper, const Measurement& z) {
  return mapper.integrate(std::span<const Measurement>(&z, 1));
}

TEST(ObjectModel, AssociatesByBoxIouAndCreatesANewModelBelowTIou) {
  ObjectModelConfig cfg;
  ASSERT_DOUBLE_EQ(cfg.t_iou, 0.2);
  ObjectMapper mapper(cfg);
  auto r = integrate(mapper, measurement(surface(kChairLo, kChairHi), inSector(0), 1));
  EXPECT_EQ(r.created, 1);
  ASSERT_EQ(mapper.models().size(), 1u);
  const Aabb3 chair = mapper.models()[0].box();
  EXPECT_LT((chair.min - Vec3(0, 0, 0)).norm(), 1e-9);
  EXPECT_LT((chair.max - Vec3(0.6, 0.6, 0.9)).norm(), 1e-9);

  // Shifted by one voxel: IoU = 0.27 / 0.378 = 0.71 ≥ T_iou — the same model.
  const Vec3 dx(0.1, 0, 0);
  const auto shifted = measurement(surface(kChairLo + dx, kChairHi + dx), inSector(1), 2);
  EXPECT_NEAR(iou(voxelBoxOf(shifted.W_points, 0.1), chair), 0.714, 1e-3);
  r = integrate(mapper, shifted);
  EXPECT_EQ(r.associated, 1);
  EXPECT_EQ(r.created, 0);
  EXPECT_EQ(r.model_of[0], 0);
  ASSERT_EQ(mapper.models().size(), 1u);
  EXPECT_EQ(mapper.models()[0].observations(), 2);

  // Far away: IoU 0 — a new model.
  const Vec3 far(2.0, 0, 0);
  r = integrate(mapper, measurement(surface(kChairLo + far, kChairHi + far), inSector(0), 3));
  EXPECT_EQ(r.created, 1);
  EXPECT_EQ(r.model_of[0], 1);

  // Overlapping, but IoU = 0.108 / 0.594 = 0.18 < T_iou: a new model (and no merge: IoMin 0.33).
  const Vec3 half(0.5, 0, 0);
  const auto side = measurement(surface(kChairLo + half, kChairHi + half), inSector(0), 4);
  EXPECT_NEAR(iou(voxelBoxOf(side.W_points, 0.1), mapper.find(0)->box()), 0.1818, 1e-3);
  r = integrate(mapper, side);
  EXPECT_EQ(r.created, 1);
  EXPECT_EQ(r.merged, 0);
  EXPECT_EQ(r.model_of[0], 2);

  // Same place, another label: a model of its own.
  r = integrate(mapper, measurement(surface(kChairLo, kChairHi), inSector(0), 5, "table"));
  EXPECT_EQ(r.created, 1);
  EXPECT_EQ(r.merged, 0);
  ASSERT_EQ(mapper.models().size(), 4u);
  EXPECT_EQ(mapper.models()[3].label(), "table");
  EXPECT_EQ(mapper.models()[0].observations(), 2);
}

TEST(ObjectModel, SelectsTheKeyframeWithTheBestMaskScore) {
  ObjectModel m(0, "chair", ObjectModelConfig{}, SectorConfig{});
  ASSERT_TRUE(m.addObservation(measurement(surface(kChairLo, kChairHi), inSector(0), 1)).accepted);

  // Four views from sector 2: S / V_model = (V_mask / V_model)² for a part, 1 for the whole.
  const Vec3 from = inSector(2);
  const auto half = m.addObservation(
      measurement(surface(kChairLo, Vec3(0.25, 0.55, 0.85)), from, 10, "chair", 800));
  const auto whole =
      m.addObservation(measurement(surface(kChairLo, kChairHi), from, 11, "chair", 500));
  const auto two_thirds = m.addObservation(
      measurement(surface(kChairLo, Vec3(0.35, 0.55, 0.85)), from, 12, "chair", 900));
  const auto whole_smaller =
      m.addObservation(measurement(surface(kChairLo, kChairHi), from, 13, "chair", 400));

  EXPECT_EQ(half.sector, 2);
  EXPECT_NEAR(half.score, 0.25, 1e-9);
  EXPECT_FALSE(half.valid);    // below T_score = 0.3
  EXPECT_TRUE(half.keyframe);  // the first of its set
  EXPECT_NEAR(whole.score, 1.0, 1e-9);
  EXPECT_TRUE(whole.keyframe);
  EXPECT_NEAR(two_thirds.score, 4.0 / 9.0, 1e-9);
  EXPECT_FALSE(two_thirds.keyframe);
  EXPECT_NEAR(whole_smaller.score, 1.0, 1e-9);
  EXPECT_FALSE(whole_smaller.keyframe);  // ties go to the larger mask
  const Keyframe* k = m.keyframe(2);
  ASSERT_NE(k, nullptr);
  EXPECT_EQ(k->stamp, 11);
  EXPECT_DOUBLE_EQ(k->score, 1.0);
  EXPECT_EQ(k->mask_area_px, 500);
  EXPECT_EQ(m.sets()[2].total, 4);
  EXPECT_EQ(m.sets()[2].valid, 3);
  EXPECT_TRUE(m.keyframeKept(2));
}

// A sector is observed from where the views were taken around the model as it is now: a view
// that was in sector 0 of the part first seen is in sector 1 of the whole object.
TEST(ObjectModel, CountsEachViewInTheSectorOfTheModelAsItIsNow) {
  const ObjectModelConfig cfg;
  const SectorConfig sectors;
  ObjectModel m(0, "bench", cfg, sectors);
  const double a = 30.0 * kPi / 180.0;
  const Vec3 from(0.3 + 2.0 * std::cos(a), 0.3 + 2.0 * std::sin(a), 0.6);
  ASSERT_TRUE(m.addObservation(measurement(surface(kChairLo, kChairHi), from, 1)).accepted);
  ObjectSummary s = m.summary();
  EXPECT_TRUE(s.sectors[0].observed);
  EXPECT_FALSE(s.sectors[1].observed);
  ASSERT_EQ(s.W_observed_from.size(), 1u);
  // The rest of the bench comes into view (seen from its sector 4): it reaches to y = -1.8.
  const Vec3 lo(0.05, -1.75, 0.05), hi(0.55, 0.55, 0.85);
  const Vec3 centre(0.3, -0.6, 0.45);
  for (int i = 0; i < 3; ++i)
    m.addObservation(measurement(surface(lo, hi), inSector(4, centre), 2 + i));
  ASSERT_LT(m.box().min.y(), -1.7);
  s = m.summary();
  EXPECT_FALSE(s.sectors[0].observed);
  EXPECT_TRUE(s.sectors[1].observed);
  EXPECT_TRUE((s.sectors[1].W_from - from).norm() < 1e-9);
  EXPECT_TRUE(s.sectors[4].observed);
  // A view from just outside the observation space (the model's box is whole voxels) does not
  // count: 5 cm inside its outer radius counts as outside.
  const Vec3 edge(0.6 + sectors.radius_m - 0.05, -0.6, 0.6);
  m.addObservation(measurement(surface(lo, hi), edge, 10));
  EXPECT_EQ(observationSector(m.box(), Vec2(edge.x(), edge.y()), sectors), 0);
  EXPECT_FALSE(m.summary().sectors[0].observed);
}

// With narrow_edges, a view from 5 cm inside one of a sector's bounding rays (inside it for the
// model's box, but a box a few centimetres off puts it in the next sector) does not count;
// 0.15 m inside the ray it counts. Off (the default), the 5 cm view counts.
TEST(ObjectModel, AViewFromJustInsideASectorsRayDoesNotCount) {
  const ObjectModelConfig cfg;  // 0.1 m voxels
  for (const bool narrow : {true, false}) {
    SectorConfig sectors;
    sectors.narrow_edges = narrow;
    ObjectModel m(0, "chair", cfg, sectors);
    ASSERT_TRUE(
        m.addObservation(measurement(surface(kChairLo, kChairHi), inSector(0), 1)).accepted);
    const Vec3 c = m.box().center();
    // Sector 2 runs from 90° to 135°: 1.5 m north of the centre and 5 cm west of its ray at 90°
    // (east of that ray is sector 1).
    const Vec3 near_ray(c.x() - 0.05, c.y() + 1.5, 0.6);
    ASSERT_EQ(observationSector(m.box(), Vec2(near_ray.x(), near_ray.y()), sectors), 2);
    m.addObservation(measurement(surface(kChairLo, kChairHi), near_ray, 2));
    EXPECT_EQ(m.summary().sectors[2].observed, !narrow);
    const Vec3 inside(c.x() - 0.15, c.y() + 1.5, 0.6);
    m.addObservation(measurement(surface(kChairLo, kChairHi), inside, 3));
    EXPECT_TRUE(m.summary().sectors[2].observed);
  }
}

// By default the model counts a view only a voxel beyond min_radius_m from its box; with
// narrow_min_radius off, from min_radius_m itself (the box stands beyond the object's surface,
// so the object is at least as far). The outer radius stays narrowed either way.
TEST(ObjectModel, AViewJustBeyondTheInnerRadiusCountsWithoutItsNarrowing) {
  const ObjectModelConfig cfg;  // 0.1 m voxels
  for (const bool narrow : {true, false}) {
    SectorConfig sectors;
    sectors.narrow_min_radius = narrow;
    ObjectModel m(0, "chair", cfg, sectors);
    ASSERT_TRUE(
        m.addObservation(measurement(surface(kChairLo, kChairHi), inSector(4), 1)).accepted);
    const Aabb3 b = m.box();
    const Vec3 c = b.center();
    // Sector 0 runs from 0° to 45°: east of the box, 5 cm beyond min_radius_m from it, 0.2 m
    // north of the centre.
    const Vec3 near(b.max.x() + sectors.min_radius_m + 0.05, c.y() + 0.2, 0.6);
    ASSERT_EQ(observationSector(b, Vec2(near.x(), near.y()), sectors), 0);
    m.addObservation(measurement(surface(kChairLo, kChairHi), near, 2));
    EXPECT_EQ(m.summary().sectors[0].observed, !narrow) << "narrow " << narrow;
    // 5 cm inside the outer radius: narrowed either way.
    const Vec2 far(b.max.x() + sectors.radius_m - 0.05, c.y() + 0.2);
    EXPECT_EQ(observationSector(b, far, innerSectors(sectors, cfg.resolution_m)), -1);
  }
}

// The outer radius is narrowed by a voxel for a box up to a voxel too large. Off a corner of the
// box that takes shrinking the box (narrow_corners): a voxel off the radius is only √2 / 2 of one
// per side there, and a view from beyond the object's radius counted (the lobby's chair 7).
TEST(ObjectModel, AViewOffTheBoxsCornerCountsOnlyWithinTheRadiusOfTheBoxAVoxelSmaller) {
  const ObjectModelConfig cfg;  // 0.1 m voxels
  for (const bool corners : {true, false}) {
    SectorConfig sectors;
    sectors.radius_m = 2.0;
    sectors.narrow_corners = corners;
    ObjectModel m(0, "chair", cfg, sectors);
    ASSERT_TRUE(
        m.addObservation(measurement(surface(kChairLo, kChairHi), inSector(4), 1)).accepted);
    const Aabb3 b = m.box();  // [0, 0.6] in x and y
    ASSERT_NEAR(b.max.x(), 0.6, 1e-9);
    // North-east of the box's corner, in sector 1: 1.87 m from the box, 2.02 m from it a voxel
    // smaller on each side (the object's surface may be that far in).
    const Vec3 off_corner(b.max.x() + 1.3, b.max.y() + 1.35, 0.6);
    ASSERT_NEAR(footprintDistance(b, off_corner.head<2>()), 1.874, 1e-3);
    ASSERT_EQ(observationSector(b, off_corner.head<2>(), sectors), 1);
    m.addObservation(measurement(surface(kChairLo, kChairHi), off_corner, 2));
    EXPECT_EQ(m.summary().sectors[1].observed, !corners) << "narrow_corners " << corners;
    // Facing a side the two narrowings agree: north of the box, 1.85 m from it counts, 1.95 m
    // does not.
    const Vec3 north(0.2, b.max.y() + 1.85, 0.6), too_far(0.2, b.max.y() + 1.95, 0.6);
    const SectorConfig inner = innerSectors(sectors, cfg.resolution_m);
    EXPECT_EQ(observationSector(b, north.head<2>(), inner), 2);
    EXPECT_EQ(observationSector(b, too_far.head<2>(), inner), -1);
    EXPECT_NEAR(sectorMargin(b, north.head<2>(), 2, inner), 0.05, 1e-9);
    m.addObservation(measurement(surface(kChairLo, kChairHi), north, 3));
    EXPECT_TRUE(m.summary().sectors[2].observed);
  }
}

TEST(ObjectModel, RejectsAFalsePositiveKeyframeByTheBernoulliTest) {
  ObjectModelConfig cfg;
  ASSERT_DOUBLE_EQ(cfg.t_p, 0.5);
  const SectorConfig sectors;
  ObjectModel m(0, "chair", cfg, sectors);
  m.addObservation(measurement(surface(kChairLo, kChairHi), inSector(0), 1));

  // Sector 4: one detection that fits the model (with a mask that covers it), then three that
  // do not (clutter overlapping the model's corner: S / V_model = 0.066).
  const PanoramaModel cam;
  Measurement fp = measurement(surface(kChairLo, kChairHi), inSector(4), 2);
  const Detection d = synth::boxDetection(fp.W_points, fp.T_W_C, cam, "chair", 3);
  fp.box = d.box;
  fp.mask = d.mask;
  fp.mask_area_px = d.area();
  fp.camera = cam;
  const auto fp_update = m.addObservation(fp);
  EXPECT_TRUE(fp_update.accepted);  // 1 of 1 valid so far
  const auto clutter = surface(Vec3(0.45, 0.05, 0.05), Vec3(0.95, 0.55, 0.35));
  for (int i = 0; i < 3; ++i) {
    const auto u = m.addObservation(measurement(clutter, inSector(4), 3 + i));
    EXPECT_EQ(u.sector, 4);
    EXPECT_NEAR(u.score, 0.0658, 1e-3);
    EXPECT_FALSE(u.valid);
  }
  // Sector 6: three valid, one not.
  for (int i = 0; i < 3; ++i)
    m.addObservation(measurement(surface(kChairLo, kChairHi), inSector(6), 10 + i));
  m.addObservation(measurement(clutter, inSector(6), 13));

  EXPECT_DOUBLE_EQ(m.sets()[4].truePositive(), 0.25);
  ASSERT_NE(m.keyframe(4), nullptr);
  EXPECT_EQ(m.keyframe(4)->stamp, 2);  // the best mask score is still the keyframe ...
  EXPECT_FALSE(m.keyframeKept(4));     // ... but p = 0.25 ≤ T_p: rejected
  EXPECT_DOUBLE_EQ(m.sets()[6].truePositive(), 0.75);
  EXPECT_TRUE(m.keyframeKept(6));
  const ObjectSummary s = m.summary();
  EXPECT_EQ(s.sectors[4].keyframe, -1);
  EXPECT_FALSE(s.sectors[4].observed);
  EXPECT_EQ(s.sectors[6].keyframe, 6);
  EXPECT_TRUE(s.sectors[6].observed);

  // A rejected keyframe takes no part in the ray-cast back: its mask (covering the whole model)
  // would raise every voxel by p_inc.
  for (const auto& [key, p] : ObjectModel::VoxelMap(m.voxels())) m.setProbability(key, 0.6f);
  const auto before = m.voxels();
  m.raycastBack();
  EXPECT_EQ(m.voxels(), before);
  // Control: once its set is mostly valid, the same keyframe does act.
  ObjectModel control = m;
  for (int i = 0; i < 3; ++i)
    control.addObservation(measurement(surface(kChairLo, kChairHi), inSector(4), 20 + i));
  ASSERT_TRUE(control.keyframeKept(4));  // 4 of 7
  for (const auto& [key, p] : ObjectModel::VoxelMap(control.voxels()))
    control.setProbability(key, 0.6f);
  control.raycastBack();
  for (const auto& [key, p] : control.voxels()) EXPECT_FLOAT_EQ(p, 0.65f);
}

TEST(ObjectModel, MergesASplitObject) {
  ObjectMapper mapper;
  integrate(mapper, measurement(surface(kChairLo, kChairHi), inSector(0), 1));
  // The detector splits the chair into seat and backrest in one frame: the seat joins the model,
  // the backrest (the model being taken in this frame) starts a new one, fully inside the first.
  const std::vector<Measurement> frame = {
      measurement(surface(kChairLo, Vec3(0.55, 0.55, 0.45)), inSector(1), 2),
      measurement(surface(Vec3(0.45, 0.05, 0.45), kChairHi), inSector(1), 2)};
  const auto r = mapper.integrate(frame);
  EXPECT_EQ(r.associated, 1);
  EXPECT_EQ(r.created, 1);
  EXPECT_EQ(r.merged, 1);  // IoMin = 1 > T_IOM
  ASSERT_EQ(mapper.models().size(), 1u);
  const ObjectModel& m = mapper.models()[0];
  EXPECT_EQ(m.id(), 0);
  EXPECT_EQ(m.observations(), 3);
  EXPECT_EQ(m.sets()[1].total, 2);
  EXPECT_TRUE(m.box().max.isApprox(Vec3(0.6, 0.6, 0.9)));
}

TEST(ObjectModel, MergingAveragesProbabilitiesAndConcatenatesSets) {
  const ObjectModelConfig cfg;
  ObjectModel a(0, "chair", cfg, SectorConfig{});
  ObjectModel b(1, "chair", cfg, SectorConfig{});
  a.addObservation(measurement(surface(kChairLo, kChairHi), inSector(0), 1, "chair", 1000));
  const Vec3 up(0, 0, 0.1);
  b.addObservation(
      measurement(surface(kChairLo + up, kChairHi + up), inSector(0), 2, "chair", 2000));
  b.addObservation(measurement(surface(kChairLo + up, kChairHi + up), inSector(3), 3));
  const CellKey only_a(0, 0, 0), shared(0, 0, 5), only_b(0, 0, 9);
  ASSERT_EQ(b.probability(only_a), 0.0f);
  ASSERT_EQ(a.probability(only_b), 0.0f);
  a.setProbability(shared, 0.9f);
  b.setProbability(shared, 0.6f);
  b.setProbability(only_b, 0.8f);
  EXPECT_NEAR(ioMin(a.box(), b.box()), 0.8 / 0.9, 1e-9);

  a.absorb(b);
  EXPECT_FLOAT_EQ(a.probability(shared), 0.75f);
  EXPECT_FLOAT_EQ(a.probability(only_a), 0.7f);
  EXPECT_FLOAT_EQ(a.probability(only_b), 0.8f);
  EXPECT_EQ(a.sets()[0].total, 2);
  EXPECT_EQ(a.sets()[3].total, 1);
  EXPECT_EQ(a.keyframe(0)->stamp, 2);  // same score, the larger mask
  EXPECT_EQ(a.keyframe(3)->stamp, 3);
  EXPECT_EQ(a.observations(), 3);
  EXPECT_TRUE(a.box().max.isApprox(Vec3(0.6, 0.6, 1.0)));
}

TEST(ObjectModel, PullsAModelBackByRecentringAfterAWrongAssociation) {
  ObjectMapper mapper;
  for (int i = 0; i < 6; ++i) {
    const auto r = integrate(mapper, measurement(surface(kChairLo, kChairHi), inSector(i), i));
    EXPECT_EQ(r.recentred, 0);
  }
  // One measurement that also took a bin 0.6 m away (IoU 0.4: associated).
  auto pts = surface(kChairLo, kChairHi);
  const auto bin = surface(Vec3(1.25, 0.15, 0.05), Vec3(1.45, 0.35, 0.25));
  pts.insert(pts.end(), bin.begin(), bin.end());
  const Measurement wrong = measurement(pts, inSector(6), 6);
  EXPECT_NEAR(iou(voxelBoxOf(wrong.W_points, 0.1), mapper.models()[0].box()), 0.4, 1e-9);
  const auto r = integrate(mapper, wrong);
  EXPECT_EQ(r.associated, 1);
  EXPECT_EQ(r.recentred, 1);
  ASSERT_EQ(mapper.models().size(), 1u);
  const ObjectModel& m = mapper.models()[0];
  EXPECT_LT((m.box().min - Vec3(0, 0, 0)).norm(), 1e-9);
  EXPECT_LT((m.box().max - Vec3(0.6, 0.6, 0.9)).norm(), 1e-9);
  for (const auto& [key, p] : m.voxels()) EXPECT_LT(m.centerOf(key).x(), 0.6);
  EXPECT_NEAR(m.centerOfMass().x(), 0.3, 0.02);
}

TEST(ObjectModel, RaycastBackRaisesInsideLowersVisibleOutsideAndSparesOccluded) {
  const ObjectModelConfig cfg;
  ObjectModel m(0, "chair", cfg, SectorConfig{});
  const PanoramaModel cam;
  const Pose3 T_W_C = Pose3::Identity();
  // Four voxels 3 m in front of the camera, 0.5 m apart sideways (≈ 25 px).
  const CellKey in_mask(30, 0, 0), visible(30, 5, 0), occluded(30, -5, 0), unseen(30, 10, 0);
  std::vector<Vec3f> pts;
  std::vector<Vec2> px;
  for (const CellKey& k : {in_mask, visible, occluded, unseen}) {
    pts.push_back(m.centerOf(k).cast<float>());
    px.push_back(*cam.project(m.centerOf(k)));
  }
  Measurement z = measurement(pts, Vec3::Zero(), 1);
  z.camera = cam;
  z.T_W_C = T_W_C;
  const Detection d = synth::boxDetection(pts, T_W_C, cam, "chair", 6);
  z.box = d.box;
  z.mask = cv::Mat(d.box.height, d.box.width, CV_8U, cv::Scalar(0));
  cv::circle(
      z.mask,
      cv::Point(static_cast<int>(px[0].x()) - d.box.x, static_cast<int>(px[0].y()) - d.box.y), 3,
      cv::Scalar(255), -1);
  z.mask_area_px = cv::countNonZero(z.mask);
  z.depth = DepthGrid::around(z.box, cam.width, cam.height, 4, 0.5);
  z.depth.add(px[0].x(), px[0].y(), static_cast<float>(m.centerOf(in_mask).norm()));
  z.depth.add(px[1].x(), px[1].y(), static_cast<float>(m.centerOf(visible).norm()));
  z.depth.add(px[2].x(), px[2].y(), 1.5f);  // something 1.5 m away hides that voxel
  ASSERT_FALSE(z.depth.at(px[3].x(), px[3].y()).has_value());

  const auto u = m.addObservation(z);
  ASSERT_TRUE(u.accepted);
  ASSERT_TRUE(m.keyframeKept(u.sector));
  for (const CellKey& k : {in_mask, visible, occluded, unseen})
    ASSERT_FLOAT_EQ(m.probability(k), 0.7f);

  m.raycastBack();
  EXPECT_FLOAT_EQ(m.probability(in_mask), 0.7f + 0.05f);  // + p_inc
  EXPECT_FLOAT_EQ(m.probability(visible), 0.7f - 0.1f);   // − p_dec
  EXPECT_FLOAT_EQ(m.probability(occluded), 0.7f);         // hidden: unchanged
  EXPECT_FLOAT_EQ(m.probability(unseen), 0.7f);           // no depth: unchanged

  // Repeated every frame, the visible voxel outside the mask falls below p_prune and is dropped.
  for (int i = 0; i < 5; ++i) m.raycastBack();
  EXPECT_EQ(m.voxels().count(visible), 0u);
  EXPECT_FLOAT_EQ(m.probability(in_mask), 0.97f);  // p_max
  EXPECT_FLOAT_EQ(m.probability(occluded), 0.7f);
}

TEST(ObjectModel, RaycastBackLowersVoxelsInFrontOfTheSurfaceSeenInsideTheMask) {
  ObjectModel m(0, "chair", ObjectModelConfig{}, SectorConfig{});
  const PanoramaModel cam;
  const CellKey surface_voxel(30, 0, 0), floating(15, 0, 0);  // at 3.05 m and 1.55 m
  const std::vector<Vec3f> pts = {m.centerOf(surface_voxel).cast<float>(),
                                  m.centerOf(floating).cast<float>()};
  Measurement z = measurement(pts, Vec3::Zero(), 1);
  z.camera = cam;
  const Detection d = synth::boxDetection(pts, Pose3::Identity(), cam, "chair", 4);
  z.box = d.box;
  z.mask = d.mask;  // all inside
  z.mask_area_px = d.area();
  z.depth = DepthGrid::around(z.box, cam.width, cam.height, 4, 0.5);
  for (const Vec3f& p : pts) {
    const Vec2 px = *cam.project(p.cast<double>());
    z.depth.add(px.x(), px.y(), 3.05f);  // the LiDAR saw the surface at 3.05 m through both
  }
  m.addObservation(z);
  m.raycastBack();
  EXPECT_FLOAT_EQ(m.probability(surface_voxel), 0.75f);
  EXPECT_FLOAT_EQ(m.probability(floating), 0.6f);
}

TEST(ObjectModel, ConfirmsAfterEnoughAcceptedObservations) {
  ObjectModel m(0, "chair", ObjectModelConfig{}, SectorConfig{});
  for (int i = 0; i < 2; ++i)
    m.addObservation(measurement(surface(kChairLo, kChairHi), inSector(i), i));
  EXPECT_FALSE(m.confirmed());
  m.addObservation(measurement(surface(kChairLo, kChairHi), inSector(2), 2));
  EXPECT_TRUE(m.confirmed());
  const ObjectSummary s = m.summary();
  EXPECT_EQ(s.id, 0);
  EXPECT_EQ(s.observations, 3);
  EXPECT_EQ(s.sectors.size(), 8u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(s.sectors[i].observed) << i;
    EXPECT_EQ(s.sectors[i].best_score, 1000);
    EXPECT_TRUE(s.sectors[i].W_from.isApprox(inSector(i)));
  }
  EXPECT_FALSE(s.sectors[3].observed);
  EXPECT_TRUE(s.W_box.max.isApprox(Vec3(0.6, 0.6, 0.9)));
  EXPECT_NEAR(s.W_center.x(), 0.3, 1e-9);
  EXPECT_EQ(s.W_voxels.size(), m.voxels().size());
}

TEST(ObjectModel, IgnoresMeasurementsWithoutUsablePoints) {
  ObjectMapper mapper;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Measurement> zs = {measurement({}, inSector(0), 0),
                                       measurement({{nan, 0, 0}, {1e30f, 0, 0}}, inSector(0), 0)};
  const auto r = mapper.integrate(zs);
  EXPECT_EQ(r.created, 0);
  EXPECT_EQ(r.model_of, (std::vector<int>{-1, -1}));
  EXPECT_TRUE(mapper.models().empty());
  // A stray non-finite point next to good ones is dropped, the rest is used.
  auto pts = surface(kChairLo, kChairHi);
  pts.emplace_back(nan, nan, nan);
  const auto r2 = integrate(mapper, measurement(pts, inSector(0), 1));
  EXPECT_EQ(r2.created, 1);
  EXPECT_LT((mapper.models()[0].box().max - Vec3(0.6, 0.6, 0.9)).norm(), 1e-9);
}

TEST(ObjectModel, ObservationFromTooCloseIsFiledButDoesNotObserveTheSector) {
  ObjectModel m(0, "chair", ObjectModelConfig{}, SectorConfig{});
  m.addObservation(measurement(surface(kChairLo, kChairHi), inSector(0), 0));
  // 0.3 m from the footprint: inside min_radius_m = 0.5.
  const auto u = m.addObservation(
      measurement(surface(kChairLo, kChairHi), Vec3(0.9, 0.35, 0.6), 1, "chair", 5000));
  EXPECT_TRUE(u.accepted);
  EXPECT_EQ(u.sector, 0);
  EXPECT_EQ(m.sets()[0].total, 2);
  EXPECT_EQ(m.summary().sectors[0].stamp, 0);  // the best view is still the first one
}

}  // namespace
}  // namespace vantage::mapping

namespace vantage::mapping {
namespace {

// A window frame (thin, tall) seen edge-on: the LiDAR returns only its nearest post, so the
// measurement's box is a sliver of the model's and the volumes of §IV-B score it far below
// T_score; the detector's mask, though, covers the frame's whole silhouette, and in the image
// the view is as complete as it gets. It counts as a valid observation of that sector.
// A measurement of the points `pts` whose mask is the box of the points `silhouette` seen in
// the default panorama from `from` (padded by `pad` px).
Measurement withMask(const std::vector<Vec3f>& pts, const std::vector<Vec3f>& silhouette,
                     const Vec3& from, TimeNs t, const std::string& label, int pad) {
  const PanoramaModel cam;
  Measurement z = measurement(pts, from, t, label);
  const Detection d = synth::boxDetection(silhouette, z.T_W_C, cam, label, pad);
  z.box = d.box;
  z.mask = d.mask;
  z.mask_area_px = d.area();
  z.camera = cam;
  return z;
}

TEST(ObjectModel, AThinObjectSeenEdgeOnIsAValidObservation) {
  const Vec3 lo(1.05, 1.05, 0.05), hi(1.15, 2.35, 1.75);  // 0.1 × 1.3 × 1.7 m
  const Vec3 centre = 0.5 * (lo + hi);
  ObjectModel m(0, "window_frame", ObjectModelConfig{}, SectorConfig{});
  auto withMask = [&](const std::vector<Vec3f>& pts, const std::vector<Vec3f>& silhouette,
                      const Vec3& from, TimeNs t) {
    return vantage::mapping::withMask(pts, silhouette, from, t, "window_frame", 3);
  };
  const auto frame = surface(lo, hi);
  // Face-on first (sector 0 is +x): the whole frame.
  ASSERT_TRUE(m.addObservation(withMask(frame, frame, Vec3(centre.x() + 2.0, centre.y(), 0.7), 1))
                  .accepted);
  // Edge-on from +y, 1.5 m beyond the frame's end: only the end post has returns.
  const auto post = surface(Vec3(lo.x(), hi.y() - 0.1, lo.z()), hi);
  const Vec3 from(centre.x(), hi.y() + 1.5, 0.7);
  const Measurement edge_on = withMask(post, frame, from, 2);
  const Aabb3 post_box = voxelBoxOf(post, 0.1);  // what the volumes compare
  const Aabb3 model_box = m.box();
  EXPECT_LT(ioMax(post_box, model_box) * post_box.volume() / model_box.volume(), 0.3);
  const auto u = m.addObservation(edge_on);
  EXPECT_EQ(u.sector, 2);  // +y is sector 2 of 8
  EXPECT_GT(u.score, 0.5);
  EXPECT_TRUE(u.valid);
  EXPECT_TRUE(u.accepted);
  // A detection whose mask covers only a corner of the frame's silhouette stays invalid.
  const auto corner = surface(Vec3(lo.x(), hi.y() - 0.3, lo.z()), Vec3(hi.x(), hi.y(), 0.4));
  const auto c = m.addObservation(withMask(corner, corner, from, 3));
  EXPECT_LT(c.score, 0.3);
  EXPECT_FALSE(c.valid);
}

}  // namespace
}  // namespace vantage::mapping

namespace vantage::mapping {
namespace {

// An armchair turned 35° to the world's axes (a seat block and a backrest), seen from 0.7 m:
// the LiDAR sees its near half, the mask outlines all of it. The corners of its axis-aligned
// box stand far out of its outline from that close, so the box's silhouette scores the view
// as a partial one; the silhouette of the model's voxels is the chair's own outline, and the
// view is as complete as a view of the chair gets (mapping.objects.image_score_voxels).
TEST(ObjectModel, AChairAskewSeenFromCloseByIsACompleteViewOfItsVoxels) {
  const double yaw = 35.0 * kPi / 180.0;
  const Vec3 at(5.0, 5.0, 0.0);
  auto place = [&](const std::vector<Vec3f>& local) {
    std::vector<Vec3f> out;
    for (const Vec3f& q : local) {
      const double c = std::cos(yaw), s = std::sin(yaw);
      out.push_back(Vec3(at.x() + c * q.x() - s * q.y(), at.y() + s * q.x() + c * q.y(), q.z())
                        .cast<float>());
    }
    return out;
  };
  std::vector<Vec3f> local = surface(Vec3(-0.4, -0.41, 0.05), Vec3(0.4, 0.41, 0.44));  // seat
  const auto back = surface(Vec3(-0.4, -0.41, 0.44), Vec3(-0.22, 0.41, 0.85));
  local.insert(local.end(), back.begin(), back.end());
  const std::vector<Vec3f> chair = place(local);
  auto view = [&](const std::vector<Vec3f>& pts, const Vec3& from, TimeNs t) {
    return withMask(pts, chair, from, t, "chair", 1);
  };
  // From the front, 1.2 m off its surface (its seat faces +x turned by yaw): the near half.
  const Vec3 dir(std::cos(yaw), std::sin(yaw), 0.0);
  const Vec3 near_from = at + 1.1 * dir + Vec3(0, 0, 0.6);
  std::vector<Vec3f> near_half;
  for (const Vec3f& p : chair) {
    if ((p.cast<double>() - at).dot(dir) > 0.0) near_half.push_back(p);
  }
  double score[2] = {0, 0};
  bool valid[2] = {false, false};
  for (int voxels = 0; voxels < 2; ++voxels) {
    ObjectModelConfig cfg;
    cfg.image_score_voxels = voxels == 1;
    ObjectModel m(0, "chair", cfg, SectorConfig{});
    // The model as a few views from 3 m around it have made it: the whole chair.
    for (int k = 0; k < 4; ++k) {
      const double a = yaw + k * kPi / 2;
      ASSERT_TRUE(
          m.addObservation(view(chair, at + Vec3(3 * std::cos(a), 3 * std::sin(a), 0.6), k + 1))
              .accepted);
    }
    const auto u = m.addObservation(view(near_half, near_from, 10));
    score[voxels] = u.score;
    valid[voxels] = u.valid;
  }
  EXPECT_FALSE(valid[0]) << "box silhouette: " << score[0];
  EXPECT_LT(score[0], 0.3);
  EXPECT_TRUE(valid[1]) << "voxel silhouette: " << score[1];
  EXPECT_GT(score[1], 0.8);
}

}  // namespace
}  // namespace vantage::mapping
