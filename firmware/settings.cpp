#include "firmware/settings.h"

#include <filesystem>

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

}  // namespace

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
  if (effective_yaml) *effective_yaml = cfg::dump(cfg);
  return cfg;
}

}  // namespace vantage
