#include "firmware/settings.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "firmware/config/config.h"

namespace vantage {
namespace fs = std::filesystem;

namespace {

// The config/ folder a mission file belongs to: the nearest ancestor named "config", or the
// mission file's own folder.
fs::path configRootOf(const fs::path& mission_file) {
  for (fs::path p = fs::absolute(mission_file).parent_path(); !p.empty(); p = p.parent_path()) {
    if (p.filename() == "config") return p;
    if (p == p.root_path()) break;
  }
  return fs::absolute(mission_file).parent_path();
}

// `robot: spot` names config/robots/spot.yaml; `robot: {profile: spot, linear_speed_max_mps:
// 0.7}` names it and overrides some of its keys (the paper runs Spot at different speeds).
void resolveReference(cfg::Source& src, const std::string& key, const fs::path& folder) {
  const YAML::Node ref = src.at(key);
  if (!ref.IsDefined()) return;
  YAML::Node overlay;
  std::string name;
  if (ref.IsMap() && ref["profile"] && ref["profile"].IsScalar()) {
    name = ref["profile"].Scalar();
    overlay = YAML::Clone(ref);
    overlay.remove("profile");
  } else if (ref.IsScalar()) {
    name = ref.Scalar();
  } else {
    return;  // an inline profile
  }
  fs::path file = name;
  if (file.extension() != ".yaml") file = folder / (name + ".yaml");
  if (!fs::exists(file)) {
    throw cfg::Error(src.where(key, ref) + ": " + key + " '" + name + "' not found (looked for " +
                     file.string() + ")");
  }
  src.attach(key, file.string());
  if (overlay.IsDefined() && overlay.IsMap()) {
    for (const auto& kv : overlay) src.put(key + "." + kv.first.Scalar(), kv.second);
  }
}

// A component's copy of a mission setting: left unset it takes the mission's value (put into
// the tree before loading, so every component validates with the real value); set to
// something else it is a mistake the user must hear about.
void derive(cfg::Source& src, const std::string& path, const std::string& top_key) {
  const YAML::Node top = src.at(top_key);
  if (!top.IsDefined() || !top.IsScalar()) return;  // the default stands; load checks the type
  const YAML::Node n = src.at(path);
  if (n.IsDefined()) {
    double a = 0, b = 0;
    const bool same =
        n.IsScalar() && (n.Scalar() == top.Scalar() ||
                         (YAML::convert<double>::decode(n, a) &&
                          YAML::convert<double>::decode(top, b) && std::abs(a - b) < 1e-12));
    if (!same) {
      throw cfg::Error(src.where(path, n) + ": " + path + " is derived from " + top_key + " (" +
                       top.Scalar() + "); set " + top_key + " instead");
    }
    return;
  }
  src.put(path, YAML::Node(top.Scalar()));
}

}  // namespace

void deriveMissionSettings(cfg::Source& src) {
  // Unset top-level settings take the defaults of VantageConfig; write them in so that the
  // components get them too.
  const VantageConfig d;
  auto ensure = [&](const char* key, const std::string& value) {
    if (!src.has(key)) src.put(key, YAML::Node(value));
  };
  auto num = [](double v) {
    std::ostringstream o;
    o.precision(17);
    o << v;
    return o.str();
  };
  ensure("resolution_m", num(d.resolution_m));
  ensure("effective_range_m", num(d.effective_range_m));
  ensure("safe_distance_m", num(d.safe_distance_m));
  ensure("seed", std::to_string(d.seed));
  ensure("sectors.count", std::to_string(d.sectors.count));
  ensure("sectors.radius_m", num(d.sectors.radius_m));
  ensure("sectors.min_radius_m", num(d.sectors.min_radius_m));
  ensure("sectors.narrow_edges", d.sectors.narrow_edges ? "true" : "false");
  ensure("sectors.narrow_min_radius", d.sectors.narrow_min_radius ? "true" : "false");
  ensure("sectors.narrow_corners", d.sectors.narrow_corners ? "true" : "false");
  for (const char* p : {"mapping.occupancy.resolution_m", "mapping.dense.resolution_m",
                        "mapping.objects.resolution_m", "sim.ground_truth.resolution_m"}) {
    derive(src, p, "resolution_m");
  }
  for (const char* p :
       {"mapping.occupancy.max_range_m", "mapping.dense.max_range_m", "mapping.fusion.max_range_m",
        "planning.sensor.range_m", "sim.ground_truth.effective_range_m"}) {
    derive(src, p, "effective_range_m");
  }
  for (const char* p : {"planning.safe_distance_m", "safety.saesm.safe_distance_m",
                        "sim.ground_truth.safe_distance_m"}) {
    derive(src, p, "safe_distance_m");
  }
  for (const char* base : {"planning.semantic.sectors", "sim.ground_truth.sectors"}) {
    for (const char* k : {"count", "radius_m", "min_radius_m"}) {
      derive(src, std::string(base) + "." + k, std::string("sectors.") + k);
    }
  }
  // Where a model counts a view and where the planner looks for one must agree (the metrics'
  // ground truth uses the spaces as they are).
  derive(src, "planning.semantic.sectors.narrow_edges", "sectors.narrow_edges");
  derive(src, "planning.semantic.sectors.narrow_min_radius", "sectors.narrow_min_radius");
  derive(src, "planning.semantic.sectors.narrow_corners", "sectors.narrow_corners");
  // A sector is expected where a measurement can be taken: as many LiDAR returns above the
  // ground band as fusion needs.
  derive(src, "sim.ground_truth.min_lidar_points", "mapping.fusion.min_points");
  derive(src, "sim.ground_truth.ground_height_m", "mapping.fusion.ground_height_m");
  for (const char* p : {"planning.seed", "planning.global.atsp.seed", "mapping.dense.seed"}) {
    derive(src, p, "seed");
  }
  if (src.has("sim.robot")) {
    throw cfg::Error(src.where("sim.robot", src.at("sim.robot")) +
                     ": sim.robot is the mission's robot profile; set robot instead");
  }
  if (src.has("robot")) src.put("sim.robot", src.at("robot"));
}

VantageConfig loadVantageConfig(const std::string& file, const std::vector<std::string>& overrides,
                                std::string* effective_yaml) {
  cfg::Source src = cfg::Source::fromFile(file);
  const fs::path root = configRootOf(file);
  std::vector<std::string> later;
  for (const auto& o : overrides) {
    const std::string path = o.substr(0, o.find('='));
    if (path == "robot") {
      src.set(o);
    } else {
      later.push_back(o);
    }
  }
  resolveReference(src, "robot", root / "robots");
  for (const auto& o : later) src.set(o);
  deriveMissionSettings(src);
  VantageConfig cfg;
  cfg::load(src, cfg);
  cfg.planning_bounds_set = src.has("planning.grid.bounds");
  // The low-obstacle layer covers exactly what the planner's body band leaves out.
  const auto& low = cfg.mapping.low_obstacles;
  if (std::abs(low.max_height_m - cfg.planning.grid.obstacle_min_height_m) > 1e-9 ||
      std::abs(low.floor_z_m - cfg.planning.grid.floor_z_m) > 1e-9) {
    throw cfg::Error(file +
                     ": mapping.low_obstacles.max_height_m and floor_z_m must equal "
                     "planning.grid.obstacle_min_height_m and floor_z_m");
  }
  // The follower stops within its own goal tolerance: a path end the SAESM waits for closer
  // than that would never be reached.
  const double sector_tol = cfg.planning.semantic.goal_tolerance_m;
  const double follower_tol = cfg.safety.follower.goal_tolerance_m;
  if (sector_tol > 0.0 && sector_tol < follower_tol) {
    std::ostringstream o;
    o << file << ": planning.semantic.goal_tolerance_m (" << sector_tol
      << " m) must not be below safety.follower.goal_tolerance_m (" << follower_tol << " m)";
    throw cfg::Error(o.str());
  }
  if (effective_yaml) *effective_yaml = cfg::dump(cfg);
  return cfg;
}

}  // namespace vantage
