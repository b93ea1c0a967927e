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

void resolveReference(cfg::Source& src, const std::string& key, const fs::path& folder) {
  const YAML::Node ref = src.at(key);
  if (!ref.IsDefined() || !ref.IsScalar()) return;
  const std::string name = ref.Scalar();
  fs::path file = name;
  if (file.extension() != ".yaml") file = folder / (name + ".yaml");
  if (!fs::exists(file)) {
    throw cfg::Error(src.where(key, ref) + ": " + key + " '" + name + "' not found (looked for " +
                     file.string() + ")");
  }
  src.attach(key, file.string());
}

// A component's copy of a mission setting: left unset it takes the mission's value; set to
// something else it is a mistake the user must hear about.
template <class T>
void derive(const cfg::Source& src, const std::string& path, T& field, const T& value,
            const char* top_key) {
  const YAML::Node n = src.at(path);
  if (n.IsDefined()) {
    bool same = false;
    if constexpr (std::is_floating_point_v<T>) {
      double d = 0;
      same = YAML::convert<double>::decode(n, d) && std::abs(d - value) < 1e-12;
    } else {
      T d{};
      same = YAML::convert<T>::decode(n, d) && d == value;
    }
    if (!same) {
      std::ostringstream msg;
      msg << src.where(path, n) << ": " << path << " is derived from " << top_key << " ("
          << value << "); set " << top_key << " instead";
      throw cfg::Error(msg.str());
    }
  }
  field = value;
}

void deriveSectors(const cfg::Source& src, const std::string& path, SectorConfig& s,
                   const SectorConfig& top) {
  derive(src, path + ".count", s.count, top.count, "sectors.count");
  derive(src, path + ".radius_m", s.radius_m, top.radius_m, "sectors.radius_m");
  derive(src, path + ".min_radius_m", s.min_radius_m, top.min_radius_m, "sectors.min_radius_m");
}

}  // namespace

void deriveMissionSettings(const cfg::Source& src, VantageConfig& c) {
  const double res = c.resolution_m, range = c.effective_range_m, safe = c.safe_distance_m;
  derive(src, "mapping.occupancy.resolution_m", c.mapping.occupancy.resolution_m, res,
         "resolution_m");
  derive(src, "mapping.dense.resolution_m", c.mapping.dense.resolution_m, res, "resolution_m");
  derive(src, "mapping.objects.resolution_m", c.mapping.objects.resolution_m, res,
         "resolution_m");
  derive(src, "sim.ground_truth.resolution_m", c.sim.ground_truth.resolution_m, res,
         "resolution_m");
  derive(src, "mapping.occupancy.max_range_m", c.mapping.occupancy.max_range_m, range,
         "effective_range_m");
  derive(src, "mapping.dense.max_range_m", c.mapping.dense.max_range_m, range,
         "effective_range_m");
  derive(src, "mapping.fusion.max_range_m", c.mapping.fusion.max_range_m, range,
         "effective_range_m");
  derive(src, "planning.sensor.range_m", c.planning.sensor.range_m, range, "effective_range_m");
  derive(src, "sim.ground_truth.effective_range_m", c.sim.ground_truth.effective_range_m, range,
         "effective_range_m");
  derive(src, "planning.safe_distance_m", c.planning.safe_distance_m, safe, "safe_distance_m");
  derive(src, "safety.saesm.safe_distance_m", c.safety.saesm.safe_distance_m, safe,
         "safe_distance_m");
  derive(src, "sim.ground_truth.safe_distance_m", c.sim.ground_truth.safe_distance_m, safe,
         "safe_distance_m");
  deriveSectors(src, "planning.semantic.sectors", c.planning.semantic.sectors, c.sectors);
  deriveSectors(src, "sim.ground_truth.sectors", c.sim.ground_truth.sectors, c.sectors);
  derive(src, "planning.seed", c.planning.seed, c.seed, "seed");
  derive(src, "planning.global.atsp.seed", c.planning.global.atsp.seed, c.seed, "seed");
  derive(src, "mapping.dense.seed", c.mapping.dense.seed, c.seed, "seed");
  if (src.has("sim.robot")) {
    throw cfg::Error(src.where("sim.robot", src.at("sim.robot")) +
                     ": sim.robot is the mission's robot profile; set robot instead");
  }
  c.sim.robot = c.robot;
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
  VantageConfig cfg;
  cfg::load(src, cfg);
  deriveMissionSettings(src, cfg);
  if (effective_yaml) *effective_yaml = cfg::dump(cfg);
  return cfg;
}

}  // namespace vantage
