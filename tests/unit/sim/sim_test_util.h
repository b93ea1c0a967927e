// Worlds built in code for the simulator tests: a box room (walls 0.15 m thick centred on the
// room's edges, floor top at z = 0, ceiling bottom at z = ceiling) and helpers.
#pragma once

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "tools/sim/generators.h"
#include "tools/sim/lidar.h"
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

// One simulated sweep from T_W_S as world rays: the origin and end point of every return
// farther than 0.3 m (the robot's own body).
inline void sweepRays(LidarSim& sim, int frame, const Pose3& T_W_S, std::vector<Vec3f>& origins,
                      std::vector<Vec3f>& points) {
  std::vector<SimReturn> ret;
  sim.simulateFrame(frame, T_W_S, ret);
  origins.clear();
  points.clear();
  for (int r = 0; r < sim.rows(); ++r) {
    for (int m = 0; m < sim.columns(); ++m) {
      const SimReturn& s = ret[static_cast<std::size_t>(r) * sim.columns() + m];
      if (s.range_m <= 0.3f) continue;
      const Vec3 o = T_W_S * sim.lut().offset(r, m).cast<double>();
      const Vec3 d = (T_W_S.linear() * sim.lut().direction(r, m).cast<double>()).normalized();
      origins.push_back(o.cast<float>());
      points.push_back((o + s.range_m * d).cast<float>());
    }
  }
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
