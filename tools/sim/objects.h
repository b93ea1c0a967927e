// Procedural objects the scene generators place: furniture, industrial equipment, construction
// material, and the building shell. Each add* call creates one instance in the world, built in
// its own frame (x forward, y left, z up, origin on the floor at the footprint centre) and
// placed at a planar pose. Targets get enough parts to be what they are (a chair has legs,
// seat and back; a forklift has mast, forks and cab).
#pragma once

#include <random>
#include <string>
#include <vector>

#include "core/geometry/types.h"
#include "tools/sim/world.h"

namespace vantage::sim {

// Adds parts of one instance, in the object's frame, to the world.
class Parts {
 public:
  Parts(World& world, int instance, const Pose3& T_W_O)
      : world_(world), instance_(instance), T_W_O_(T_W_O) {}
  Parts(World& world, int instance, const Pose2& pose) : Parts(world, instance, toPose3(pose)) {}

  void box(const Vec3& lo, const Vec3& hi);
  void obox(const Vec3& c, const Vec3& size, double yaw);     // box rotated about z
  void rbox(const Vec3& c, const Vec3& size, const Mat3& R);  // box with any rotation
  void cyl(const Vec3& a, const Vec3& b, double r, int segments = 10);
  void cone(const Vec3& a, const Vec3& b, double r_a, double r_b, int segments = 16);
  void sphere(const Vec3& c, double r, int rings = 6, int segments = 10);
  void ring(const Vec3& c, double radius, double tube, int segments = 12);  // horizontal torus
  void mesh(const Mesh& m);
  int instance() const { return instance_; }

 private:
  World& world_;
  int instance_;
  Pose3 T_W_O_;
};

using Rng = std::mt19937_64;

// ---- building shell ----
struct Door {
  double offset_m = 0;  // along the wall from its start point to the door's centre
  double width_m = 1.4;
  double height_m = 2.1;
};
// A wall from a to b with door openings (a lintel above each door).
void addWall(World& w, int instance, const Vec2& a, const Vec2& b, double thickness, double height,
             const std::vector<Door>& doors = {});
// Floor slab (top at z = 0) and ceiling slab (bottom at z = ceiling) over [0,x] × [0,y].
void addFloorAndCeiling(World& w, double size_x, double size_y, double ceiling_m,
                        bool with_ceiling = true);

// ---- chairs (label "chair") ----
enum class ChairDesign { Office, Dining, Armchair, BarStool, Cantilever, Tub };
int addChair(World& w, const std::string& name, const Pose2& pose, ChairDesign design, Rng& rng,
             bool target = true);

// ---- furniture (background) ----
int addDesk(World& w, const Pose2& pose, double length = 1.6, double depth = 0.8);
int addTable(World& w, const Pose2& pose, double length, double depth, bool round = false);
int addShelf(World& w, const Pose2& pose, double length, double depth, double height, int levels,
             Rng& rng);
int addCabinet(World& w, const Pose2& pose, double length, double depth, double height);
int addSofa(World& w, const Pose2& pose, double length);
int addPlant(World& w, const Pose2& pose, double height);
int addCounter(World& w, const Pose2& pose, double length, double depth, double height);
int addPillar(World& w, const Vec2& c, double size, double height, bool round);
int addWhiteboard(World& w, const Pose2& pose, double width);  // on a mobile stand
int addBin(World& w, const Vec2& c);                           // waste bin

// ---- industrial ----
int addForklift(World& w, const std::string& name, const Pose2& pose, Rng& rng, bool target = true);
int addRobotArm(World& w, const std::string& name, const Pose2& pose, Rng& rng, bool target = true);
// Pallet rack: `bays` bays of 2.7 m along x, depth along y, beam levels up to height.
int addPalletRack(World& w, const Pose2& pose, int bays, double depth, double height, int levels,
                  Rng& rng);
int addPallet(World& w, const Pose2& pose, bool loaded, Rng& rng);
int addConveyor(World& w, const Pose2& pose, double length, double width = 0.8);
int addMachine(World& w, const Pose2& pose, double length, double depth, double height, Rng& rng);
// Safety fence along a polyline of posts (mesh panels), with openings as Doors on each segment.
int addFence(World& w, const std::vector<Vec2>& points, double height,
             const std::vector<std::vector<Door>>& openings = {});
int addBarrel(World& w, const Vec2& c);
int addBoxStack(World& w, const Pose2& pose, Rng& rng);

// ---- construction ----
int addWindowFrame(World& w, const std::string& name, const Pose2& pose, double width,
                   double height, bool target = true);
int addWorkPlatform(World& w, const std::string& name, const Pose2& pose, bool target = true);
int addTrafficCone(World& w, const std::string& name, const Pose2& pose, bool target = true);
int addLumberStack(World& w, const Pose2& pose, Rng& rng);
int addStudWall(World& w, const Vec2& a, const Vec2& b, double height);
int addSawhorse(World& w, const Pose2& pose);
int addBucket(World& w, const Vec2& c);

}  // namespace vantage::sim
