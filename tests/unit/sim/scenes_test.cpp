#include <gtest/gtest.h>

#include <map>
#include <set>

#include "core/geometry/sectors.h"
#include "tools/sim/ground_truth.h"
#include "tools/sim/robots.h"
#include "tools/sim/scene.h"

namespace vantage::sim {
namespace {

struct Expect {
  const char* scene;
  std::map<std::string, int> targets;  // label → count
};

class SimScenes : public ::testing::TestWithParam<Expect> {};

// Every scene builds with its targets, its start is free, and every target can be approached
// by the scene's robot from at least three of its eight sectors.
TEST_P(SimScenes, BuildsWithReachableTargetsApproachableFromSeveralSides) {
  const Expect& e = GetParam();
  const LoadedScene scene = loadScene(e.scene);
  const World w = buildWorld(scene);
  std::map<std::string, int> got;
  for (int id : w.targets()) ++got[w.instance(id).label];
  EXPECT_EQ(got, e.targets);
  int total = 0;
  for (auto& [l, n] : e.targets) total += n;
  EXPECT_EQ(total, scene.config.target_count);
  // The world fills its declared bounds.
  EXPECT_NEAR(w.bounds().max.x() - w.bounds().min.x(), scene.config.size_x_m + 0.4, 1e-9);
  const RobotProfile robot = loadRobotProfile(scene.config.robot);
  GroundTruthSettings s;
  s.body_length_m = robot.length_m;
  s.body_width_m = robot.width_m;
  s.body_height_m = robot.height_m;
  s.ground_clearance_m = robot.ground_clearance_m;
  const ReachableFloor f = computeReachableFloor(w, s);
  ASSERT_TRUE(f.start_free) << e.scene;
  SectorConfig sectors;
  for (int id : w.targets()) {
    const Instance& inst = w.instance(id);
    std::set<int> reached;
    for (int r = 0; r < f.rows; r += 2) {
      for (int c = 0; c < f.cols; c += 2) {
        if (!f.reachable[static_cast<std::size_t>(r) * f.cols + c]) continue;
        const Vec2 p(f.origin_x + (c + 0.5) * f.resolution_m,
                     f.origin_y + (r + 0.5) * f.resolution_m);
        const int m = observationSector(inst.W_box, p, sectors);
        if (m >= 0) reached.insert(m);
      }
    }
    EXPECT_GE(reached.size(), 3u) << e.scene << ": " << inst.name;
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllFive, SimScenes,
    ::testing::Values(Expect{"office", {{"chair", 13}}}, Expect{"warehouse", {{"forklift", 9}}},
                      Expect{"factory", {{"robot_arm", 7}, {"forklift", 4}}},
                      Expect{"construction",
                             {{"window_frame", 3}, {"work_platform", 1}, {"traffic_cone", 1}}},
                      Expect{"lobby", {{"chair", 11}}}),
    [](const ::testing::TestParamInfo<Expect>& i) { return std::string(i.param.scene); });

// Every room of the office can be entered by the Husky (doors ≥ 1.4 m, furniture clear of them).
TEST(SimScene, EveryOfficeRoomIsReachableByTheHusky) {
  const World w = buildWorld(loadScene("office"));
  const RobotProfile robot = huskyProfile();
  GroundTruthSettings s;
  s.body_length_m = robot.length_m;
  s.body_width_m = robot.width_m;
  s.body_height_m = robot.height_m;
  s.ground_clearance_m = robot.ground_clearance_m;
  const ReachableFloor f = computeReachableFloor(w, s);
  auto near = [&](double x, double y) {  // any reachable cell within 1 m
    for (int r = 0; r < f.rows; ++r) {
      for (int c = 0; c < f.cols; ++c) {
        const double cx = f.origin_x + (c + 0.5) * f.resolution_m;
        const double cy = f.origin_y + (r + 0.5) * f.resolution_m;
        if (std::hypot(cx - x, cy - y) < 1.0 &&
            f.reachable[static_cast<std::size_t>(r) * f.cols + c]) {
          return true;
        }
      }
    }
    return false;
  };
  const std::vector<std::pair<const char*, Vec2>> rooms = {
      {"open plan SW", {9, 16}}, {"open plan SE", {30, 16}},   {"print room", {36.5, 3}},
      {"meeting", {4.7, 28.5}},  {"private office", {14, 29}}, {"storage", {4.7, 35}},
      {"kitchen", {14, 33}},     {"conference", {30, 34}},     {"office A", {26, 26.5}},
      {"office B", {35, 26.5}},  {"corridor N", {20, 38}},     {"corridor W", {2, 20}}};
  for (const auto& [name, p] : rooms) EXPECT_TRUE(near(p.x(), p.y())) << name;
}

TEST(SimScene, UnknownSceneNameIsAnErrorListingWhereItLooked) {
  try {
    loadScene("no_such_scene");
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_scene.yaml"), std::string::npos);
  }
}

TEST(SimScene, ScenesAreDeterministicForTheirSeed) {
  const World a = buildWorld(loadScene("lobby"));
  const World b = buildWorld(loadScene("lobby"));
  const World c = buildWorld(loadScene("lobby", {"seed=99"}));
  EXPECT_EQ(a.contentHash(), b.contentHash());
  EXPECT_NE(a.contentHash(), c.contentHash());
}

}  // namespace
}  // namespace vantage::sim
