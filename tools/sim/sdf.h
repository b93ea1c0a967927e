// Import of Gazebo SDF worlds into a World: <include> of model://NAME resolved against a model
// path, <pose> on <model> and inside <include> (composed down the tree), <static>, link and
// visual poses, geometry mesh (DAE/OBJ/STL through assimp, COLLADA units honoured, up axis
// ignored as Gazebo does), box, cylinder, sphere and plane. Each top-level model becomes one
// instance, labelled by the scene's label map. Errors name the file, line and element.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "tools/sim/mesh.h"
#include "tools/sim/scene.h"
#include "tools/sim/world.h"

namespace vantage::sim {

class SdfError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SdfOptions {
  std::vector<std::string> model_paths;  // absolute folders holding model folders
  std::vector<LabelRule> label_map;
  Aabb3 W_bounds;  // models whose box lies farther than far_outside_m are dropped
  double far_outside_m = 50.0;
  std::vector<std::string>* warnings = nullptr;  // where ignored-model warnings go (optional)
};

// Adds the models of the world file to `world` (not finalized). Throws SdfError.
void loadSdfWorld(const std::string& world_file, const SdfOptions& options, World& world);

// Loads a mesh file with assimp (COLLADA unit scale applied, up axis ignored). Throws SdfError.
Mesh loadMeshFile(const std::string& file);

// Case-insensitive glob match with * and ?.
bool globMatch(const std::string& pattern, const std::string& text);

// Resolves `path` on disk, matching each component case-insensitively when the exact name is
// missing. Returns "" when nothing matches.
std::string resolveCaseInsensitive(const std::string& path);

}  // namespace vantage::sim
