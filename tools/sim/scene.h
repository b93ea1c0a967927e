// Scenes: config/scenes/<name>.yaml describes a world — a seeded procedural generator (office,
// warehouse, factory, construction, lobby, box_room) or a Gazebo SDF world with a label map —
// plus the mission defaults the vantage-sim CLI uses for it.
#pragma once

#include <string>
#include <vector>

#include "core/common/config_fields.h"
#include "tools/sim/world.h"

namespace vantage::sim {

// Which SDF models become which labels: the first rule whose glob pattern (*, ?) matches the
// model name (case-insensitively) wins.
struct LabelRule {
  std::string pattern;
  std::string label;
  bool target = true;

  template <class V>
  void visit(V& v) {
    v.field("pattern", pattern, "glob on the SDF model name, e.g. 'chair*'");
    v.field("label", label, "semantic label given to matching models");
    v.field("target", target, "whether matching models are target objects");
  }
  std::string validate() const {
    if (pattern.empty()) return "pattern must not be empty";
    if (label.empty()) return "label must not be empty";
    return "";
  }
};

struct SdfSceneConfig {
  std::string world_file;                // relative to the scene YAML's folder
  std::vector<std::string> model_paths;  // searched for model://NAME, relative likewise
  std::vector<LabelRule> label_map;
  double far_outside_m = 50.0;  // models farther than this outside the bounds are ignored

  template <class V>
  void visit(V& v) {
    v.field("world_file", world_file, "the .world/.sdf file");
    v.field("model_paths", model_paths, "folders searched for model://NAME");
    v.list("label_map", label_map);
    v.field("far_outside_m", far_outside_m, "ignore models this far outside the bounds",
            cfg::Range{0, 1e4}, "m");
  }
};

struct StartConfig {
  double x_m = 1.0, y_m = 1.0, yaw_deg = 0.0;
  template <class V>
  void visit(V& v) {
    v.field("x_m", x_m, "start x", cfg::Range{-1e4, 1e4}, "m");
    v.field("y_m", y_m, "start y", cfg::Range{-1e4, 1e4}, "m");
    v.field("yaw_deg", yaw_deg, "start heading", cfg::Range{-360, 360}, "deg");
  }
};

struct SceneConfig {
  std::string name = "scene";
  std::string generator = "office";
  int seed = 1;
  double size_x_m = 40, size_y_m = 40;
  double height_m = 5.0;   // bounds height (V's extent in z)
  double ceiling_m = 3.0;  // ceiling height (walls reach it)
  bool ceiling = true;
  int target_count = 13;
  StartConfig start;
  // Mission defaults for the CLI (the firmware's mission YAML sets its own).
  std::string robot = "husky";
  double effective_range_m = 8.0;
  SdfSceneConfig sdf;

  template <class V>
  void visit(V& v) {
    v.field("name", name, "scene name");
    v.field(
        "generator", generator, "how the world is made",
        cfg::Choices{"office", "warehouse", "factory", "construction", "lobby", "box_room", "sdf"});
    v.field("seed", seed, "generator seed", cfg::Range{0, 2147483647}, "");
    v.field("size_x_m", size_x_m, "extent in x", cfg::Range{1, 1000}, "m");
    v.field("size_y_m", size_y_m, "extent in y", cfg::Range{1, 1000}, "m");
    v.field("height_m", height_m, "extent in z of the mapped volume", cfg::Range{0.5, 100}, "m");
    v.field("ceiling_m", ceiling_m, "ceiling height", cfg::Range{0.5, 100}, "m");
    v.field("ceiling", ceiling, "whether the building has a ceiling");
    v.field("target_count", target_count, "number of target objects", cfg::Range{0, 1000}, "");
    v.section("start", start);
    v.field("robot", robot, "default robot profile for the CLI");
    v.field("effective_range_m", effective_range_m, "default effective mapping range",
            cfg::Range{0.5, 200}, "m");
    v.section("sdf", sdf);
  }
  std::string validate() const {
    if (ceiling_m > height_m + 1e-9) return "ceiling_m must not exceed height_m";
    if (generator == "sdf" && sdf.world_file.empty()) return "sdf.world_file is required";
    return "";
  }
};

struct LoadedScene {
  SceneConfig config;
  std::string file;  // the YAML it came from ("" when built in code)
  std::string dir;   // its folder: relative SDF paths resolve against it
};

// Folders searched for <name>.yaml: $VANTAGE_SCENE_DIR, then the source tree's config/scenes.
std::vector<std::string> sceneSearchPath();
// A scene by name ("office") or by path to a YAML file; throws cfg::Error naming the problem.
LoadedScene loadScene(const std::string& name_or_path,
                      const std::vector<std::string>& overrides = {});
// Builds and finalizes the world of a scene; throws std::runtime_error with a message.
World buildWorld(const LoadedScene& scene);

}  // namespace vantage::sim
