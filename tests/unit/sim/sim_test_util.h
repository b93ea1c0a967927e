// Worlds built in code for the simulator tests: a box room (walls 0.15 m thick centred on the
// room's edges, floor top at z = 0, ceiling bottom at z = ceiling) and helpers.
#pragma once

#include <filesystem>
#include <random>
#include <string>

#include "tools/sim/generators.h"
#include "tools/sim/objects.h"
#include "tools/sim/scene.h"
#include "tools/sim/world.h"

namespace vantage::sim::test {

inline SceneConfig boxRoomConfig(double x, double y, double ceiling) {
  SceneConfig c;
  c.name = "box_room";
  c.generator = "box_room";
  c.size_x_m = x;
  c.size_y_m = y;
  c.ceiling_m = ceiling;
  c.height_m = ceiling;
  c.start = StartConfig{x / 2, y / 2, 0};
  return c;
}

// An unfinalized box room; add objects, then finalize().
inline World boxRoom(double x, double y, double ceiling) {
  World w;
  generateBoxRoom(boxRoomConfig(x, y, ceiling), w);
  return w;
}

inline World finalized(World w) {
  w.finalize();
  return w;
}

// A fresh, empty temporary folder for one test.
inline std::string tempDir(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("vantage_sim_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace vantage::sim::test
