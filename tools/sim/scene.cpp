#include "tools/sim/scene.h"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "firmware/config/config.h"
#include "tools/sim/generators.h"
#include "tools/sim/sdf.h"

namespace vantage::sim {
namespace fs = std::filesystem;

std::vector<std::string> sceneSearchPath() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("VANTAGE_SCENE_DIR"); env && *env) dirs.emplace_back(env);
  dirs.emplace_back(VANTAGE_SIM_SCENE_DIR);
  return dirs;
}

LoadedScene loadScene(const std::string& name_or_path, const std::vector<std::string>& overrides) {
  std::string file;
  if (name_or_path.find('/') != std::string::npos ||
      fs::path(name_or_path).extension() == ".yaml") {
    file = name_or_path;
  } else {
    for (const std::string& d : sceneSearchPath()) {
      const fs::path cand = fs::path(d) / (name_or_path + ".yaml");
      if (fs::exists(cand)) {
        file = cand.string();
        break;
      }
    }
    if (file.empty()) {
      std::string where;
      for (const std::string& d : sceneSearchPath()) where += (where.empty() ? "" : ", ") + d;
      throw cfg::Error("scene '" + name_or_path + "': no " + name_or_path + ".yaml in " + where);
    }
  }
  LoadedScene s;
  s.config = cfg::loadFile<SceneConfig>(file, overrides);
  s.file = file;
  s.dir = fs::absolute(fs::path(file)).parent_path().string();
  return s;
}

World buildWorld(const LoadedScene& scene) {
  const SceneConfig& c = scene.config;
  World w;
  if (c.generator == "office") {
    generateOffice(c, w);
  } else if (c.generator == "warehouse") {
    generateWarehouse(c, w);
  } else if (c.generator == "factory") {
    generateFactory(c, w);
  } else if (c.generator == "construction") {
    generateConstruction(c, w);
  } else if (c.generator == "lobby") {
    generateLobby(c, w);
  } else if (c.generator == "box_room") {
    generateBoxRoom(c, w);
  } else if (c.generator == "sdf") {
    auto resolve = [&](const std::string& p) {
      return fs::path(p).is_absolute() ? p : (fs::path(scene.dir) / p).lexically_normal().string();
    };
    SdfOptions opt;
    for (const std::string& mp : c.sdf.model_paths) opt.model_paths.push_back(resolve(mp));
    opt.label_map = c.sdf.label_map;
    opt.far_outside_m = c.sdf.far_outside_m;
    // An SDF world is centred on its origin: the bounds are the scene size around (0, 0).
    opt.W_bounds = Aabb3::fromMinMax(Vec3(-c.size_x_m / 2, -c.size_y_m / 2, -0.2),
                                     Vec3(c.size_x_m / 2, c.size_y_m / 2, c.height_m + 0.2));
    std::vector<std::string> warnings;
    opt.warnings = &warnings;
    loadSdfWorld(resolve(c.sdf.world_file), opt, w);
    for (const std::string& m : warnings)
      std::fprintf(stderr, "vantage-sim: warning: %s\n", m.c_str());
    w.setBounds(opt.W_bounds);
    w.setStart(Pose2{c.start.x_m, c.start.y_m, c.start.yaw_deg * kPi / 180.0});
  } else {
    throw std::runtime_error("scene '" + c.name + "': unknown generator '" + c.generator + "'");
  }
  w.finalize();
  return w;
}

}  // namespace vantage::sim
