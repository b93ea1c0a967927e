// Tests of map completeness, object matching and VP completeness with known answers.
#include <gtest/gtest.h>

#include <cmath>

#include "core/metrics/map_completeness.h"
#include "core/metrics/object_metrics.h"

namespace vantage::metrics {
namespace {

using mapping::CellKey;
using mapping::ObjectSummary;
using mapping::OccupancyMap;

TEST(MapCompleteness, IsTheShareOfObservableVoxelsTheMapKnows) {
  OccupancyMap map;
  // One ray along +x: cells (0..9, 0, 0) free, (10, 0, 0) occupied.
  map.insertScan(std::vector<Vec3f>{Vec3f(0.05f, 0.05f, 0.05f)},
                 std::vector<Vec3f>{Vec3f(1.05f, 0.05f, 0.05f)});
  std::vector<CellKey> observable;
  for (int x = 0; x < 20; ++x) observable.emplace_back(x, 0, 0);  // 11 of 20 known
  for (int y = 1; y <= 5; ++y) observable.emplace_back(3, y, 0);  // 5 unknown
  observable.emplace_back(3, 0, 0);                               // a duplicate
  const MapCompleteness c = mapCompleteness(map, observable);
  EXPECT_EQ(c.observable, 25u);
  EXPECT_EQ(c.known, 11u);
  EXPECT_DOUBLE_EQ(c.ratio(), 11.0 / 25.0);

  std::vector<Vec3f> centres;
  for (const CellKey& k : observable) centres.push_back(map.centerOf(k).cast<float>());
  EXPECT_EQ(mapCompleteness(map, centres).known, 11u);
  EXPECT_DOUBLE_EQ(mapCompleteness(map, std::span<const CellKey>{}).ratio(), 0.0);
}

GtObject gtObject(int id, const std::string& label, Vec3 lo, Vec3 hi, std::vector<int> sectors) {
  GtObject o;
  o.id = id;
  o.label = label;
  o.W_box = Aabb3::fromMinMax(lo, hi);
  o.expected_sectors = std::move(sectors);
  return o;
}

ObjectSummary model(int id, const std::string& label, Vec3 lo, Vec3 hi, bool confirmed = true) {
  ObjectSummary s;
  s.id = id;
  s.label = label;
  s.W_box = Aabb3::fromMinMax(lo, hi);
  s.W_center = s.W_box.center();
  s.confirmed = confirmed;
  s.sectors.resize(8);
  return s;
}

TEST(ObjectMatching, CountsMatchesFragmentsMissesAndFalsePositives) {
  const std::vector<GtObject> gt = {
      gtObject(0, "chair", Vec3(0, 0, 0), Vec3(1, 1, 1), {}),
      gtObject(1, "chair", Vec3(5, 0, 0), Vec3(6, 1, 1), {}),
      gtObject(2, "forklift", Vec3(10, 0, 0), Vec3(12, 2, 2), {}),  // never mapped
  };
  const std::vector<ObjectSummary> mapped = {
      model(10, "chair", Vec3(0.1, 0, 0), Vec3(1.1, 1, 1)),          // chair 0 (IoU 0.82)
      model(11, "chair", Vec3(5, 0, 0), Vec3(5.6, 1, 1)),            // chair 1 (IoU 0.6)
      model(12, "chair", Vec3(5.7, 0.2, 0.2), Vec3(5.9, 0.4, 0.4)),  // piece of chair 1
      model(13, "chair", Vec3(20, 0, 0), Vec3(21, 1, 1)),            // nothing there
      model(14, "forklift", Vec3(0, 0, 0), Vec3(1, 1, 1)),           // wrong label on chair 0
      model(15, "chair", Vec3(10, 0, 0), Vec3(11, 1, 1), false),     // unconfirmed: not counted
  };
  const ObjectMatching m = matchObjects(gt, mapped);
  EXPECT_EQ(m.gt, 3u);
  EXPECT_EQ(m.mapped, 5u);
  EXPECT_EQ(m.matched, 2u);
  EXPECT_EQ(m.missed, 1u);
  EXPECT_EQ(m.fragments, 1u);
  EXPECT_EQ(m.false_positive, 2u);  // models 13 and 14
  EXPECT_EQ(m.gt_to_mapped, (std::vector<int>{0, 1, -1}));
  EXPECT_EQ(m.gt_fragments[1], (std::vector<int>{2}));
  EXPECT_EQ(m.mapped_to_gt, (std::vector<int>{0, 1, 1, -1, -1, -2}));

  ObjectMatchConfig any_label;
  any_label.require_same_label = false;
  any_label.only_confirmed = false;
  const ObjectMatching loose = matchObjects(gt, mapped, any_label);
  EXPECT_EQ(loose.mapped, 6u);
  EXPECT_EQ(loose.matched, 3u);    // model 15 overlaps the forklift box
  EXPECT_EQ(loose.fragments, 2u);  // 12 on chair 1, 14 on chair 0
  EXPECT_EQ(loose.false_positive, 1u);
}

TEST(ObjectMatching, PicksTheBestOverlapOneToOne) {
  const std::vector<GtObject> gt = {gtObject(0, "chair", Vec3(0, 0, 0), Vec3(1, 1, 1), {}),
                                    gtObject(1, "chair", Vec3(0.8, 0, 0), Vec3(1.8, 1, 1), {})};
  const std::vector<ObjectSummary> mapped = {model(0, "chair", Vec3(0.7, 0, 0), Vec3(1.7, 1, 1)),
                                             model(1, "chair", Vec3(0, 0, 0), Vec3(0.9, 1, 1))};
  const ObjectMatching m = matchObjects(gt, mapped);
  EXPECT_EQ(m.gt_to_mapped, (std::vector<int>{1, 0}));
  EXPECT_EQ(m.matched, 2u);
}

TEST(VpCompleteness, CountsExpectedSectorsObservedFromInside) {
  SectorConfig sectors;  // 8 sectors, 0.5–3 m from the footprint
  const std::vector<GtObject> gt = {
      gtObject(0, "chair", Vec3(-0.5, -0.5, 0), Vec3(0.5, 0.5, 1), {0, 1, 2, 4, 5, 6, 7}),
      gtObject(1, "chair", Vec3(9.5, -0.5, 0), Vec3(10.5, 0.5, 1), {0, 4}),
  };
  std::vector<ObjectSummary> mapped = {
      // A model of chair 0 whose box is shifted: the sectors come from the ground-truth box.
      model(0, "chair", Vec3(-0.4, -0.5, 0), Vec3(0.6, 0.5, 1)),
      model(1, "chair", Vec3(-0.2, -0.2, 0), Vec3(0.2, 0.2, 0.5)),  // a fragment of chair 0
      model(2, "chair", Vec3(9.5, -0.5, 0), Vec3(10.5, 0.5, 1)),
  };
  auto observe = [](ObjectSummary& s, int slot, double azimuth_deg, double distance_m) {
    const double a = azimuth_deg * kPi / 180.0;
    s.sectors[slot].observed = true;
    s.sectors[slot].W_from = Vec3(distance_m * std::cos(a), distance_m * std::sin(a), 0.6);
  };
  observe(mapped[0], 0, 20, 2.0);                  // sector 0
  observe(mapped[0], 1, 65, 2.0);                  // sector 1
  observe(mapped[0], 2, 160, 2.0);                 // sector 3: observed but not expected
  observe(mapped[0], 3, 200, 8.0);                 // too far: in no sector
  observe(mapped[1], 5, 250, 1.5);                 // sector 5, through the fragment
  mapped[1].sectors[6].W_from = Vec3(0, -2, 0.6);  // not a valid observation
  observe(mapped[2], 0, 0, 0.0);
  mapped[2].sectors[0].W_from = Vec3(8.0, 0.1, 0.6);  // west of chair 1: sector 3 (not expected)
  const ObjectMatching m = matchObjects(gt, mapped);
  ASSERT_EQ(m.gt_fragments[0], (std::vector<int>{1}));
  const VpCompleteness vp = vpCompleteness(gt, mapped, m, sectors);
  EXPECT_EQ(vp.expected, 9u);
  EXPECT_EQ(vp.observed, 3u);  // chair 0: sectors 0, 1, 5
  EXPECT_EQ(vp.observed_per_object, (std::vector<std::size_t>{3, 0}));
  EXPECT_DOUBLE_EQ(vp.ratio(), 3.0 / 9.0);
  // Every accepted observation counts, not only each model sector's best one: chair 0 seen from
  // its sector 7 and chair 1 from its sector 4 (the model's own sectors, around a box of its
  // own, keep other positions).
  mapped[0].W_observed_from = {Vec3(2.0 * std::cos(-0.35), 2.0 * std::sin(-0.35), 0.6),
                               Vec3(0.2, 0.1, 0.6)};  // inside the box: in no sector
  mapped[2].W_observed_from = {Vec3(10.0 + 2.0 * std::cos(3.5), 2.0 * std::sin(3.5), 0.6)};
  const VpCompleteness all = vpCompleteness(gt, mapped, m, sectors);
  EXPECT_EQ(all.observed, 5u);
  EXPECT_EQ(all.observed_per_object, (std::vector<std::size_t>{4, 1}));
}

}  // namespace
}  // namespace vantage::metrics
