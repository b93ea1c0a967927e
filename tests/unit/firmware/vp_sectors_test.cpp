// summary.json's "vp_sectors" and the report's table of the sectors a mission left unobserved.
#include <gtest/gtest.h>

#include "firmware/mission/outputs.h"
#include "firmware/output/report.h"

namespace vantage {
namespace {

TEST(VpSectors, ListsExpectedObservedAndHowNearThePathCameToTheRest) {
  sim::GroundTruth gt;
  sim::GroundTruthObject o;
  o.instance = 4;
  o.name = "chair_02";
  o.label = "chair";
  o.W_box = Aabb3(Vec3(0, 0, 0), Vec3(1, 1, 1));
  o.sector_expected = {1, 1, 0, 0, 1, 0, 0, 0};  // sectors 0, 1 and 4
  gt.objects.push_back(o);
  VpStatus vp;
  vp.observed.insert({4, 1});
  vp.expected = 3;
  // East of the box on its centre line for 10 s (sector 0, never validly observed).
  std::vector<TrajectoryRow> tr;
  for (int i = 0; i <= 10; ++i) tr.push_back({fromSec(i), 2.0 + 0.1 * i, 0.5, 0, 0, 0, "x"});
  SectorConfig s;
  s.count = 8;
  s.radius_m = 2.0;
  s.min_radius_m = 0.5;

  const nlohmann::json j = vpSectors(gt, vp, tr, s);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["name"], "chair_02");
  EXPECT_EQ(j[0]["expected"], nlohmann::json({0, 1, 4}));
  EXPECT_EQ(j[0]["observed"], nlohmann::json({1}));
  ASSERT_EQ(j[0]["missed"].size(), 2u);
  const auto& m0 = j[0]["missed"][0];
  EXPECT_EQ(m0["sector"], 0);
  EXPECT_EQ(m0["entries"], 1);
  EXPECT_DOUBLE_EQ(m0["time_inside_s"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(m0["closest_m"].get<double>(), 0.0);
  const auto& m4 = j[0]["missed"][1];
  EXPECT_EQ(m4["sector"], 4);
  EXPECT_EQ(m4["entries"], 0);
  EXPECT_NEAR(m4["closest_m"].get<double>(), 2.5, 0.04);  // from (2.0, 0.5) to (-0.5, 0.5)
  EXPECT_EQ(m4["closest_at"], nlohmann::json({2.0, 0.5}));

  out::ReportData r;
  r.summary = {{"scene", "lobby"}, {"status", "complete"}, {"vp_sectors", j}};
  const std::string html = out::renderReportHtml(r, ".");
  EXPECT_NE(html.find("Sectors not observed (2)"), std::string::npos);
  EXPECT_NE(html.find("inside 1×, 10.0 s"), std::string::npos);
  EXPECT_NE(html.find(" m away at t = 0.0 s"), std::string::npos) << html;
}

}  // namespace
}  // namespace vantage
