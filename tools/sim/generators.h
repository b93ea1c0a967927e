// The procedural, seeded worlds of the paper's five scenes (and a plain box room for tests).
// Each fills an unfinalized World from its SceneConfig; buildWorld() finalizes it.
#pragma once

#include "tools/sim/scene.h"
#include "tools/sim/world.h"

namespace vantage::sim {

void generateOffice(const SceneConfig& c, World& w);
void generateWarehouse(const SceneConfig& c, World& w);
void generateFactory(const SceneConfig& c, World& w);
void generateConstruction(const SceneConfig& c, World& w);
void generateLobby(const SceneConfig& c, World& w);
// An empty room [0, size_x] × [0, size_y] with walls, floor and (optionally) ceiling.
void generateBoxRoom(const SceneConfig& c, World& w);

}  // namespace vantage::sim
