#include "firmware/config/config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/robot/profile.h"
#include "firmware/settings.h"

namespace vantage::cfg {
namespace {

struct Inner {
  double max_range_m = 8.0;
  int beams = 128;
  template <class V>
  void visit(V& v) {
    v.field("max_range_m", max_range_m, "range", Range{0.5, 200}, "m");
    v.field("beams", beams, "beams", Range{1, 256}, "");
  }
};

struct Item {
  std::string pattern;
  std::string label;
  template <class V>
  void visit(V& v) {
    v.field("pattern", pattern, "model name pattern");
    v.field("label", label, "label", Choices{"chair", "forklift"});
  }
};

struct Outer {
  std::string mode = "fast";
  bool enabled = false;
  std::vector<double> weights{1.0};
  std::map<std::string, double> gains;
  Inner lidar;
  std::vector<Item> items;
  double lo_m = 0, hi_m = 1;
  template <class V>
  void visit(V& v) {
    v.field("mode", mode, "mode", Choices{"fast", "slow"});
    v.field("enabled", enabled, "on/off");
    v.field("weights", weights, "weights", Range{0, 10}, "");
    v.field("gains", gains, "gains", Range{0, 5}, "");
    v.section("lidar", lidar);
    v.list("items", items);
    v.field("lo_m", lo_m, "low", Range{}, "m");
    v.field("hi_m", hi_m, "high", Range{}, "m");
  }
  std::string validate() const { return lo_m < hi_m ? "" : "lo_m must be below hi_m"; }
};

std::string errorOf(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    Source src = Source::fromString(yaml, "F.yaml");
    for (const auto& s : sets) src.set(s);
    Outer o;
    load(src, o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Config, ReadsEveryFieldKind) {
  Source src = Source::fromString(
      "mode: slow\nenabled: true\nweights: [1, 2.5]\ngains: {a: 1.5}\nlidar:\n  max_range_m: 12\n"
      "items:\n  - {pattern: 'chair*', label: chair}\n",
      "F.yaml");
  Outer o;
  load(src, o);
  EXPECT_EQ(o.mode, "slow");
  EXPECT_TRUE(o.enabled);
  EXPECT_EQ(o.weights, (std::vector<double>{1.0, 2.5}));
  EXPECT_DOUBLE_EQ(o.gains.at("a"), 1.5);
  EXPECT_DOUBLE_EQ(o.lidar.max_range_m, 12.0);
  EXPECT_EQ(o.lidar.beams, 128);  // default kept
  ASSERT_EQ(o.items.size(), 1u);
  EXPECT_EQ(o.items[0].label, "chair");
}

TEST(Config, UnknownKeyNamesFileLineAndClosestKey) {
  EXPECT_EQ(errorOf("mode: fast\nlidar:\n  beams: 64\n  max_rnage_m: 9\n"),
            "F.yaml:4: unknown key 'max_rnage_m' in 'lidar' (did you mean 'max_range_m'?)");
}

TEST(Config, UnknownKeyWithoutCloseMatchHasNoSuggestion) {
  EXPECT_EQ(errorOf("zzzzzz: 1\n"), "F.yaml:1: unknown key 'zzzzzz'");
}

TEST(Config, OutOfRangeNamesAllowedRangeAndUnit) {
  EXPECT_EQ(errorOf("lidar:\n  max_range_m: 500\n"),
            "F.yaml:2: max_range_m = 500 is out of range: allowed 0.5 to 200 m");
}

TEST(Config, WrongTypeNamesTheExpectedType) {
  EXPECT_EQ(errorOf("lidar:\n  max_range_m: far\n"),
            "F.yaml:2: max_range_m: expected a number (m), got 'far'");
  EXPECT_EQ(errorOf("lidar:\n  beams: 12.5\n"),
            "F.yaml:2: beams: expected a whole number, got '12.5'");
  EXPECT_EQ(errorOf("enabled: maybe\n"), "F.yaml:1: enabled: expected true or false, got 'maybe'");
  EXPECT_EQ(errorOf("lidar: 3\n"), "F.yaml:1: lidar: expected a mapping");
}

TEST(Config, StringOutsideChoicesListsTheChoices) {
  EXPECT_EQ(errorOf("mode: fsat\n"),
            "F.yaml:1: mode = 'fsat' is not allowed: use one of fast, slow (did you mean 'fast'?)");
  EXPECT_EQ(errorOf("items:\n  - {pattern: x, label: table}\n"),
            "F.yaml:2: label = 'table' is not allowed: use one of chair, forklift");
}

TEST(Config, CrossFieldValidateNamesTheProblem) {
  EXPECT_EQ(errorOf("lo_m: 3\nhi_m: 2\n"), "F.yaml:1: lo_m must be below hi_m");
}

TEST(Config, SetOverridesAValueAndIsNamedInErrors) {
  Source src = Source::fromString("lidar:\n  max_range_m: 12\n", "F.yaml");
  src.set("lidar.max_range_m=20");
  src.set("mode=slow");
  Outer o;
  load(src, o);
  EXPECT_DOUBLE_EQ(o.lidar.max_range_m, 20.0);
  EXPECT_EQ(o.mode, "slow");
  EXPECT_EQ(
      errorOf("", {"lidar.max_range_m=1000"}),
      "--set lidar.max_range_m=1000: max_range_m = 1000 is out of range: allowed 0.5 to 200 m");
  EXPECT_EQ(errorOf("", {"lidar.beamz=3"}),
            "--set lidar.beamz=3: unknown key 'beamz' in 'lidar' (did you mean 'beams'?)");
  EXPECT_THROW(Source().set("novalue"), Error);
}

TEST(Config, SyntaxErrorNamesFileAndLine) {
  EXPECT_EQ(errorOf("mode: [fast\n").rfind("F.yaml:", 0), 0u);
  EXPECT_NE(errorOf("mode: [fast\n").find("YAML syntax error"), std::string::npos);
}

TEST(Config, MissingFileIsNamed) {
  try {
    Source::fromFile("/nonexistent/x.yaml");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/x.yaml: cannot open the file");
  }
}

TEST(Config, DumpRoundTrips) {
  Outer o;
  o.mode = "slow";
  o.lidar.max_range_m = 3.5;
  o.items.push_back({"fork*", "forklift"});
  o.gains["x"] = 2;
  const std::string text = dump(o);
  Source src = Source::fromString(text, "dump");
  Outer back;
  load(src, back);
  EXPECT_EQ(back.mode, "slow");
  EXPECT_DOUBLE_EQ(back.lidar.max_range_m, 3.5);
  ASSERT_EQ(back.items.size(), 1u);
  EXPECT_EQ(back.items[0].pattern, "fork*");
  EXPECT_DOUBLE_EQ(back.gains.at("x"), 2.0);
}

TEST(Config, ClosestMatchHandlesTranspositions) {
  EXPECT_EQ(closestMatch("max_rnage_m", {"max_range_m", "min_range_m"}), "max_range_m");
  EXPECT_EQ(closestMatch("qqq", {"max_range_m"}), "");
}

class MissionFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = std::filesystem::temp_directory_path() /
            ("vantage_cfg_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
             "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(root_ / "config/robots");
    std::filesystem::create_directories(root_ / "config/missions");
    write("config/robots/bot.yaml", "name: bot\nlength_m: 1.0\nwidth_m: 0.5\nlidar: {z_m: 0.7}\n");
    write("config/robots/big.yaml", "name: big\nlength_m: 2.0\nwidth_m: 1.0\nlidar: {z_m: 0.9}\n");
  }
  void TearDown() override { std::filesystem::remove_all(root_); }
  void write(const std::string& rel, const std::string& text) {
    std::ofstream(root_ / rel) << text;
  }
  std::string path(const std::string& rel) const { return (root_ / rel).string(); }
  std::filesystem::path root_;
};

TEST_F(MissionFiles, ResolvesTheRobotReferenceAndAppliesOverrides) {
  write("config/missions/m.yaml", "mission:\n  name: m\nrobot: bot\n");
  const VantageConfig c =
      loadVantageConfig(path("config/missions/m.yaml"), {"robot.width_m=0.6", "seed=7"});
  EXPECT_EQ(c.robot.name, "bot");
  EXPECT_DOUBLE_EQ(c.robot.width_m, 0.6);
  EXPECT_EQ(c.seed, 7u);
  const VantageConfig d = loadVantageConfig(path("config/missions/m.yaml"), {"robot=big"});
  EXPECT_EQ(d.robot.name, "big");
}

TEST_F(MissionFiles, ErrorsInsideTheRobotFileNameThatFile) {
  write("config/robots/bad.yaml", "name: bad\nlenght_m: 1.0\n");
  write("config/missions/m.yaml", "robot: bad\n");
  try {
    loadVantageConfig(path("config/missions/m.yaml"), {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), path("config/robots/bad.yaml") +
                                         ":2: unknown key 'lenght_m' in 'robot' (did you mean "
                                         "'length_m'?)");
  }
}

TEST_F(MissionFiles, UnknownRobotIsNamed) {
  write("config/missions/m.yaml", "robot: nosuch\n");
  try {
    loadVantageConfig(path("config/missions/m.yaml"), {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("robot 'nosuch' not found"), std::string::npos)
        << e.what();
  }
}

TEST_F(MissionFiles, ASectorGoalToleranceBelowTheFollowersIsRefused) {
  write("config/missions/m.yaml", "robot: bot\n");
  const std::string m = path("config/missions/m.yaml");
  EXPECT_DOUBLE_EQ(loadVantageConfig(m, {"planning.semantic.goal_tolerance_m=0.15"})
                       .planning.semantic.goal_tolerance_m,
                   0.15);
  try {
    loadVantageConfig(m, {"planning.semantic.goal_tolerance_m=0.1"});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), m + ": planning.semantic.goal_tolerance_m (0.1 m) must not "
                                         "be below safety.follower.goal_tolerance_m (0.15 m)");
  }
}

// Where a model counts a view and where the planner looks for one agree: the planner's sectors
// take sectors.narrow_edges (off by default); set there as well, it must be the same.
TEST_F(MissionFiles, SectorEdgesAreNarrowedForModelAndPlannerAlike) {
  write("config/missions/m.yaml", "robot: bot\n");
  const std::string m = path("config/missions/m.yaml");
  const VantageConfig off = loadVantageConfig(m, {});
  EXPECT_FALSE(off.sectors.narrow_edges);
  EXPECT_FALSE(off.planning.semantic.sectors.narrow_edges);
  const VantageConfig on = loadVantageConfig(m, {"sectors.narrow_edges=true"});
  EXPECT_TRUE(on.sectors.narrow_edges);
  EXPECT_TRUE(on.planning.semantic.sectors.narrow_edges);
  EXPECT_TRUE(loadVantageConfig(
                  m, {"sectors.narrow_edges=true", "planning.semantic.sectors.narrow_edges=true"})
                  .planning.semantic.sectors.narrow_edges);
  // The same for the inner radius (narrowed by default).
  EXPECT_TRUE(off.sectors.narrow_min_radius);
  EXPECT_TRUE(off.planning.semantic.sectors.narrow_min_radius);
  const VantageConfig wide = loadVantageConfig(m, {"sectors.narrow_min_radius=false"});
  EXPECT_FALSE(wide.sectors.narrow_min_radius);
  EXPECT_FALSE(wide.planning.semantic.sectors.narrow_min_radius);
  try {
    loadVantageConfig(m, {"planning.semantic.sectors.narrow_edges=true"});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("set sectors.narrow_edges instead"), std::string::npos)
        << e.what();
  }
}

// The ground truth expects a sector where fusion can measure: it takes fusion's fewest points and
// ground band; set there as well, they must be the same.
TEST_F(MissionFiles, TheGroundTruthAsksWhatFusionNeeds) {
  write("config/missions/m.yaml", "robot: bot\n");
  const std::string m = path("config/missions/m.yaml");
  const VantageConfig d = loadVantageConfig(m, {});
  EXPECT_EQ(d.sim.ground_truth.min_lidar_points, d.mapping.fusion.min_points);
  EXPECT_DOUBLE_EQ(d.sim.ground_truth.ground_height_m, d.mapping.fusion.ground_height_m);
  const VantageConfig c =
      loadVantageConfig(m, {"mapping.fusion.min_points=7", "mapping.fusion.ground_height_m=0.08"});
  EXPECT_EQ(c.sim.ground_truth.min_lidar_points, 7);
  EXPECT_DOUBLE_EQ(c.sim.ground_truth.ground_height_m, 0.08);
  try {
    loadVantageConfig(m, {"mapping.fusion.min_points=7", "sim.ground_truth.min_lidar_points=5"});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("set mapping.fusion.min_points instead"),
              std::string::npos)
        << e.what();
  }
}

TEST(RobotProfiles, ShippedProfilesCarryThePapersSpeeds) {
  const std::string dir = std::string(VANTAGE_SOURCE_DIR) + "/config/robots/";
  const auto spot = loadFile<RobotProfile>(dir + "spot.yaml");
  EXPECT_DOUBLE_EQ(spot.linear_speed_min_mps, 0.7);
  EXPECT_DOUBLE_EQ(spot.linear_speed_max_mps, 0.9);
  EXPECT_DOUBLE_EQ(spot.angular_speed_min_radps, 0.4);
  EXPECT_DOUBLE_EQ(spot.angular_speed_max_radps, 0.6);
  const auto husky = loadFile<RobotProfile>(dir + "husky.yaml");
  EXPECT_DOUBLE_EQ(husky.linear_speed_min_mps, 0.5);
  EXPECT_DOUBLE_EQ(husky.linear_speed_max_mps, 2.2);
  EXPECT_GT(husky.lidar.z_m, husky.ground_clearance_m);
}

}  // namespace
}  // namespace vantage::cfg

namespace vantage::cfg {
namespace {

TEST(Config, LookingUpAndLoadingDoNotInsertKeys) {
  Source src = Source::fromString("mode: fast\n", "F.yaml");
  EXPECT_FALSE(src.has("lidar.max_range_m"));
  Outer o;
  load(src, o);
  EXPECT_FALSE(src.has("lidar"));
  EXPECT_FALSE(src.has("lidar.max_range_m"));
  EXPECT_TRUE(src.has("mode"));
}

}  // namespace
}  // namespace vantage::cfg
