// summary.json's "vp_sectors" and the report's table of the sectors a mission left unobserved.
#include <gtest/gtest.h>

#include <limits>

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
  const double nan = std::numeric_limits<double>::quiet_NaN();
  o.sector_witness.assign(8, Vec2(nan, nan));
  o.sector_witness_seen.assign(8, 0);
  o.sector_witness[4] = Vec2(-1.0, 0.5);  // where the ground truth saw sector 4 from
  o.sector_witness_seen[4] = 40;
  o.sector_witness_pixels.assign(8, 0);
  o.sector_witness_returns.assign(8, 0);
  o.sector_witness_pixels[4] = 212;
  o.sector_witness_returns[4] = 57;
  o.sector_samples = 160;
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
  EXPECT_EQ(m4["witness"]["at"], nlohmann::json({-1.0, 0.5}));
  EXPECT_EQ(m4["witness"]["sees"], 40);
  EXPECT_EQ(m4["witness"]["of"], 160);
  EXPECT_EQ(m4["witness"]["pixels"], 212);
  EXPECT_EQ(m4["witness"]["returns"], 57);
  EXPECT_DOUBLE_EQ(m4["witness"]["closest_m"].get<double>(), 3.0);  // from (2.0, 0.5)
  EXPECT_DOUBLE_EQ(m4["witness"]["closest_t_s"].get<double>(), 0.0);
  EXPECT_FALSE(m0.contains("witness"));  // sector 0 has none recorded

  out::ReportData r;
  r.summary = {{"scene", "lobby"}, {"status", "complete"}, {"vp_sectors", j}};
  const std::string html = out::renderReportHtml(r, ".");
  EXPECT_NE(html.find("Sectors not observed (2)"), std::string::npos);
  EXPECT_NE(html.find("inside 1×, 10.0 s"), std::string::npos);
  EXPECT_NE(html.find(" m away at t = 0.0 s"), std::string::npos) << html;
  EXPECT_NE(html.find("(-1.00, 0.50) sees 40 of 160 samples, 212 px, 57 LiDAR returns; the robot "
                      "came within 3.00 m of it"),
            std::string::npos)
      << html;
}

}  // namespace
}  // namespace vantage
