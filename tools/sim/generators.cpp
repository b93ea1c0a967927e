#include "tools/sim/generators.h"

#include <cmath>
#include <string>

#include "tools/sim/objects.h"

namespace vantage::sim {
namespace {

constexpr double kWall = 0.15;  // wall thickness

double jitter(Rng& rng, double a) { return std::uniform_real_distribution<double>(-a, a)(rng); }

std::string numbered(const std::string& base, int i) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "_%02d", i);
  return base + buf;
}

// The outer walls of a rectangular building.
void addShell(const SceneConfig& c, World& w, int walls) {
  const double X = c.size_x_m, Y = c.size_y_m, h = c.ceiling_m;
  addWall(w, walls, Vec2(0, 0), Vec2(X, 0), kWall, h);
  addWall(w, walls, Vec2(X, 0), Vec2(X, Y), kWall, h);
  addWall(w, walls, Vec2(X, Y), Vec2(0, Y), kWall, h);
  addWall(w, walls, Vec2(0, Y), Vec2(0, 0), kWall, h);
}

void finishScene(const SceneConfig& c, World& w) {
  w.setBounds(Aabb3::fromMinMax(Vec3(-0.2, -0.2, -0.2),
                                Vec3(c.size_x_m + 0.2, c.size_y_m + 0.2, c.height_m + 0.2)));
  w.setStart(Pose2{c.start.x_m, c.start.y_m, c.start.yaw_deg * kPi / 180.0});
}

// A chair at p that faces the point `look` (its seat front towards it).
Pose2 facing(const Vec2& p, const Vec2& look, Rng& rng, double jitter_m = 0.05) {
  const Vec2 d = look - p;
  return Pose2{p.x() + jitter(rng, jitter_m), p.y() + jitter(rng, jitter_m),
               std::atan2(d.y(), d.x()) + jitter(rng, 0.2)};
}

}  // namespace

void generateBoxRoom(const SceneConfig& c, World& w) {
  addFloorAndCeiling(w, c.size_x_m, c.size_y_m, c.ceiling_m, c.ceiling);
  addShell(c, w, w.addInstance("walls", "wall"));
  finishScene(c, w);
}

// ---------------------------------------------------------------- office 40 × 40
// Two corridors (2.4 m) cross in the middle; the four quadrants are an open-plan office (SW),
// a second open plan with a print room (SE), four rooms (NW: meeting, office, storage,
// kitchen) and a conference room with two offices (NE). Doors are 1.4–1.6 m.
void generateOffice(const SceneConfig& c, World& w) {
  Rng rng(static_cast<std::uint64_t>(c.seed));
  const double h = c.ceiling_m;
  addFloorAndCeiling(w, c.size_x_m, c.size_y_m, h, c.ceiling);
  const int walls = w.addInstance("walls", "wall");
  addShell(c, w, walls);
  const double a = 18.8, b = 21.2;  // corridor edges
  const double D = 1.5;             // door width
  // Corridor walls with the quadrant doors.
  addWall(w, walls, Vec2(0, a), Vec2(a, a), kWall, h, {{5, D}, {14, D}});       // SW north
  addWall(w, walls, Vec2(a, 0), Vec2(a, a), kWall, h, {{9, D}});                // SW east
  addWall(w, walls, Vec2(b, a), Vec2(40, a), kWall, h, {{4, D}, {12, D}});      // SE north
  addWall(w, walls, Vec2(b, 0), Vec2(b, a), kWall, h, {{9, D}});                // SE west
  addWall(w, walls, Vec2(0, b), Vec2(a, b), kWall, h, {{4.7, D}, {14, D}});     // NW south
  addWall(w, walls, Vec2(a, b), Vec2(a, 40), kWall, h, {{3.8, D}, {13.8, D}});  // NW east
  addWall(w, walls, Vec2(b, b), Vec2(40, b), kWall, h, {{3.8, D}, {13.8, D}});  // NE south
  addWall(w, walls, Vec2(b, b), Vec2(b, 40), kWall, h, {{5.3, D}, {14.8, D}});  // NE west
  // NW rooms: a cross of inner walls with a door in each arm.
  addWall(w, walls, Vec2(9.4, b), Vec2(9.4, 40), kWall, h, {{4.7, D}, {14.1, D}});
  addWall(w, walls, Vec2(0, 30.6), Vec2(a, 30.6), kWall, h, {{4.7, D}, {14.1, D}});
  // NE: conference room in the north, two offices in the south.
  addWall(w, walls, Vec2(b, 32), Vec2(40, 32), kWall, h, {{4.8, D}, {13.8, D}});
  addWall(w, walls, Vec2(30.6, b), Vec2(30.6, 32), kWall, h, {{5.4, D}});
  // SE print room in the corner.
  addWall(w, walls, Vec2(33, 0), Vec2(33, 6), kWall, h, {{3.0, D}});
  addWall(w, walls, Vec2(33, 6), Vec2(40, 6), kWall, h);

  int chair = 0;
  auto officeChair = [&](const Pose2& p) {
    addChair(w, numbered("chair", ++chair), p, ChairDesign::Office, rng);
  };
  // SW open plan: desk islands (two desks side by side, mirrored pair back to back).
  const double isl_x[] = {4.5, 9.7, 14.9};
  const double isl_y[] = {5.0, 12.5};
  for (double ix : isl_x) {
    for (double iy : isl_y) {
      for (double dy : {-0.8, 0.8}) {
        addDesk(w, Pose2{ix - 0.4, iy + dy, 0});
        addDesk(w, Pose2{ix + 0.4, iy + dy, kPi});
      }
    }
  }
  officeChair(facing(Vec2(4.5 - 1.3, 5.8), Vec2(5, 5.8), rng));
  officeChair(facing(Vec2(9.7 + 1.35, 4.2), Vec2(9, 4.2), rng));
  officeChair(facing(Vec2(14.9 - 1.3, 13.3), Vec2(15, 13.3), rng));
  officeChair(facing(Vec2(9.7 + 1.4, 13.1), Vec2(8, 13.6), rng));
  for (double y : {3.0, 7.0, 11.0, 15.0}) addShelf(w, Pose2{0.4, y, 0}, 1.8, 0.4, 2.0, 4, rng);
  for (double x : {4.0, 8.0, 12.0}) addCabinet(w, Pose2{x, 0.4, kPi / 2}, 1.0, 0.5, 1.1);
  addPlant(w, Pose2{17.8, 1.0, 0}, 1.4);
  addPlant(w, Pose2{1.2, 17.6, 0}, 1.5);
  addPlant(w, Pose2{17.6, 17.4, 0}, 1.2);
  // SE open plan: two bench rows, a meeting table, the print room.
  for (double y : {9.0, 14.0}) {
    for (double x : {24.5, 26.1, 27.7}) {
      addDesk(w, Pose2{x, y - 0.4, -kPi / 2}, 1.6, 0.8);
      addDesk(w, Pose2{x, y + 0.4, kPi / 2}, 1.6, 0.8);
    }
  }
  officeChair(facing(Vec2(26.1, 9.0 - 1.3), Vec2(26.1, 9.5), rng));
  officeChair(facing(Vec2(24.5, 14.0 + 1.3), Vec2(24.5, 13.5), rng));
  addTable(w, Pose2{35.5, 13.0, 0}, 2.4, 1.2, false);
  addChair(w, numbered("chair", ++chair), facing(Vec2(35.5, 11.6), Vec2(35.5, 13), rng),
           ChairDesign::Office, rng);
  addCabinet(w, Pose2{36.5, 1.0, kPi / 2}, 1.6, 0.7, 1.2);  // printer / copier
  addShelf(w, Pose2{39.4, 4.0, kPi}, 1.6, 0.4, 1.8, 3, rng);
  addShelf(w, Pose2{39.4, 16.0, kPi}, 2.0, 0.4, 2.0, 4, rng);
  addPlant(w, Pose2{22.2, 1.0, 0}, 1.3);
  addSofa(w, Pose2{22.0, 17.0, 0}, 2.0);
  // NW rooms.
  addTable(w, Pose2{4.7, 26.0, 0}, 3.0, 1.2, false);  // meeting
  addChair(w, numbered("chair", ++chair), facing(Vec2(3.6, 24.5), Vec2(3.6, 26), rng),
           ChairDesign::Office, rng);
  addChair(w, numbered("chair", ++chair), facing(Vec2(6.9, 26.3), Vec2(5.5, 26.1), rng),
           ChairDesign::Office, rng);
  addCabinet(w, Pose2{4.7, 30.2, -kPi / 2}, 1.8, 0.45, 0.9);
  addDesk(w, Pose2{16.5, 27.0, kPi}, 1.8, 0.8);  // private office
  officeChair(facing(Vec2(15.2, 26.6), Vec2(16.5, 27.0), rng));
  addShelf(w, Pose2{11.0, 30.2, -kPi / 2}, 2.0, 0.4, 2.0, 4, rng);
  addPlant(w, Pose2{10.2, 22.0, 0}, 1.3);
  for (double y : {33.0, 36.0, 38.9}) addShelf(w, Pose2{0.4, y, 0}, 2.2, 0.5, 2.2, 4, rng);
  for (double x : {4.0, 7.0}) addShelf(w, Pose2{x, 39.4, -kPi / 2}, 2.2, 0.5, 2.2, 4, rng);
  addBoxStack(w, Pose2{5.0, 34.5, 0.2}, rng);
  addCounter(w, Pose2{18.3, 36.0, kPi}, 4.0, 0.6, 0.9);  // kitchen
  addCabinet(w, Pose2{18.3, 39.0, kPi}, 0.8, 0.7, 1.9);  // fridge
  addTable(w, Pose2{13.5, 35.5, 0}, 1.0, 1.0, true);
  addChair(w, numbered("chair", ++chair), facing(Vec2(12.6, 34.8), Vec2(13.5, 35.5), rng),
           ChairDesign::Office, rng);
  // NE conference room and offices.
  addTable(w, Pose2{30.6, 36.0, 0}, 5.0, 1.6, false);
  addChair(w, numbered("chair", ++chair), facing(Vec2(29.0, 34.5), Vec2(29.0, 36), rng),
           ChairDesign::Office, rng);
  addCabinet(w, Pose2{39.4, 36.0, kPi}, 2.0, 0.5, 1.0);
  addPlant(w, Pose2{22.0, 39.0, 0}, 1.5);
  addDesk(w, Pose2{25.5, 30.9, -kPi / 2}, 1.6, 0.8);
  addChair(w, numbered("chair", ++chair), facing(Vec2(25.8, 29.6), Vec2(25.5, 31), rng),
           ChairDesign::Office, rng);
  addShelf(w, Pose2{21.6, 27.0, 0}, 1.8, 0.4, 2.0, 4, rng);
  addDesk(w, Pose2{35.5, 30.9, -kPi / 2}, 1.6, 0.8);
  addShelf(w, Pose2{39.4, 26.0, kPi}, 2.0, 0.4, 2.0, 4, rng);
  addSofa(w, Pose2{37.5, 22.0, kPi / 2}, 1.8);
  // More of what offices hold: whiteboards, bins, a lounge corner, printers, credenzas.
  addWhiteboard(w, Pose2{17.9, 9.0, kPi}, 1.6);
  addWhiteboard(w, Pose2{0.5, 26.0, 0}, 1.8);
  addWhiteboard(w, Pose2{39.3, 28.0, kPi}, 1.4);
  for (const Vec2& p : {Vec2(6.5, 3.3), Vec2(12.0, 10.6), Vec2(16.8, 14.8), Vec2(27.0, 11.5),
                        Vec2(37.6, 11.2), Vec2(17.5, 25.5), Vec2(24.0, 29.8), Vec2(12.0, 37.5)}) {
    addBin(w, p);
  }
  addSofa(w, Pose2{14.5, 1.0, kPi / 2}, 2.2);  // SW lounge corner
  addTable(w, Pose2{14.5, 2.3, 0}, 1.1, 0.6, false);
  addCabinet(w, Pose2{18.3, 5.0, kPi}, 1.2, 0.6, 1.2);  // printer
  addCabinet(w, Pose2{26.0, 0.4, kPi / 2}, 2.4, 0.45, 1.0);
  addCabinet(w, Pose2{30.0, 0.4, kPi / 2}, 2.4, 0.45, 1.0);
  addCabinet(w, Pose2{30.6, 39.4, -kPi / 2}, 2.4, 0.5, 0.8);  // conference credenza
  addTable(w, Pose2{36.5, 36.0, 0}, 1.0, 1.0, true);
  addPlant(w, Pose2{39.2, 32.8, 0}, 1.4);
  addCabinet(w, Pose2{21.7, 23.0, 0}, 1.0, 0.5, 1.2);
  addCabinet(w, Pose2{39.4, 23.0, kPi}, 1.0, 0.5, 1.2);
  addPlant(w, Pose2{31.2, 22.0, 0}, 1.2);
  addCabinet(w, Pose2{10.0, 39.4, -kPi / 2}, 1.6, 0.6, 0.9);  // kitchen counter extension
  addPlant(w, Pose2{9.9, 39.2, 0}, 1.0);
  // Corridor: a few plants at the ends.
  addPlant(w, Pose2{0.6, 20.0, 0}, 1.2);
  addPlant(w, Pose2{39.4, 20.0, 0}, 1.2);
  addPlant(w, Pose2{20.0, 39.4, 0}, 1.2);
  finishScene(c, w);
}

// ---------------------------------------------------------------- warehouse 40 × 60
// Six double rack rows along y with 3.2 m aisles, a cross aisle, a loading area with docks in
// the south, a staging area with an office in the north; forklifts in aisles and open areas.
void generateWarehouse(const SceneConfig& c, World& w) {
  Rng rng(static_cast<std::uint64_t>(c.seed));
  const double h = c.ceiling_m, X = c.size_x_m;
  addFloorAndCeiling(w, X, c.size_y_m, h, c.ceiling);
  const int walls = w.addInstance("walls", "wall");
  addShell(c, w, walls);
  const int docks = w.addInstance("dock_doors", "door");
  for (double x : {6.0, 14.0, 22.0, 30.0}) {  // roller doors, closed, slightly recessed
    Parts(w, docks, Pose3::Identity()).box(Vec3(x - 1.5, 0.08, 0), Vec3(x + 1.5, 0.12, 3.5));
  }
  const double rows[] = {5.0, 10.6, 16.2, 21.8, 27.4, 33.0};
  for (double rx : rows) {
    for (double cy :
         {16.1, 36.1}) {  // two segments of 6 bays (16.2 m) either side of the cross aisle
      for (double dx : {-0.65, 0.65}) {
        addPalletRack(w, Pose2{rx + dx, cy, kPi / 2}, 6, 1.1, 4.5, 3, rng);
      }
    }
  }
  for (double rx : rows) addPillar(w, Vec2(rx, 26.1), 0.4, h, false);
  int fl = 0;
  auto forklift = [&](double x, double y, double yaw) {
    addForklift(w, numbered("forklift", ++fl), Pose2{x, y, yaw + jitter(rng, 0.05)}, rng);
  };
  // In four aisles (3.2 m wide), parked off-centre so a robot can pass.
  forklift(7.8, 13.0, kPi / 2);
  forklift(19.3, 38.0, -kPi / 2);
  forklift(24.3, 18.5, kPi / 2);
  forklift(30.6, 33.0, -kPi / 2);
  // Loading area.
  forklift(10.0, 4.5, 0.3);
  forklift(26.0, 3.8, kPi - 0.2);
  // Staging area in the north.
  forklift(8.0, 50.5, kPi / 2 + 0.4);
  forklift(20.0, 54.0, 0.1);
  forklift(34.0, 47.5, kPi);
  // Pallets in the loading area and staging area.
  for (int i = 0; i < 5; ++i) addPallet(w, Pose2{15.0 + 1.4 * i, 5.5, kPi / 2}, true, rng);
  for (int i = 0; i < 3; ++i) addPallet(w, Pose2{35.0, 2.0 + 1.4 * i, 0}, i != 1, rng);
  for (int i = 0; i < 4; ++i) addPallet(w, Pose2{2.0, 47.0 + 1.4 * i, 0}, true, rng);
  for (int i = 0; i < 4; ++i) addPallet(w, Pose2{12.0 + 1.4 * i, 57.5, kPi / 2}, i % 2 == 0, rng);
  addBoxStack(w, Pose2{38.0, 10.0, 0}, rng);
  addBoxStack(w, Pose2{14.0, 48.0, 0.5}, rng);
  addBoxStack(w, Pose2{26.0, 58.5, 0}, rng);
  for (double x : {2.0, 2.8, 3.6}) addBarrel(w, Vec2(x, 1.0));
  for (double y : {44.0, 44.8}) addBarrel(w, Vec2(39.2, y + 6.0));
  addCabinet(w, Pose2{39.3, 20.0, kPi}, 2.0, 0.6, 1.5);  // charging station
  // Office in the north-east corner.
  const int office = w.addInstance("office_walls", "wall");
  addWall(w, office, Vec2(30, 60), Vec2(30, 52), kWall, 3.0, {{2.0, 1.6}});
  addWall(w, office, Vec2(30, 52), Vec2(40, 52), kWall, 3.0, {{6.0, 1.6}});
  addDesk(w, Pose2{36.0, 57.5, 0}, 1.6, 0.8);
  addCabinet(w, Pose2{39.4, 55.0, kPi}, 1.2, 0.5, 1.4);
  addShelf(w, Pose2{32.5, 59.5, -kPi / 2}, 2.0, 0.4, 2.0, 4, rng);
  finishScene(c, w);
}

// ---------------------------------------------------------------- factory 45 × 70
// Fenced robot cells in the west, machines, conveyors and a press line in the east, a storage
// zone with racks in the north, a 5 m main aisle and two cross aisles; passages between
// machines are narrow (1.3–1.6 m).
void generateFactory(const SceneConfig& c, World& w) {
  Rng rng(static_cast<std::uint64_t>(c.seed));
  const double h = c.ceiling_m;
  addFloorAndCeiling(w, c.size_x_m, c.size_y_m, h, c.ceiling);
  const int walls = w.addInstance("walls", "wall");
  addShell(c, w, walls);
  int arm = 0, fl = 0;
  // A 6 × 6 m robot cell with an opening of 1.8 m on the side facing `open_dir` (0 E, 1 N,
  // 2 W, 3 S), an arm in the middle and a work table.
  auto cell = [&](double x0, double y0, int open_dir) {
    const double s = 6.0;
    std::vector<Vec2> pts = {{x0, y0}, {x0 + s, y0}, {x0 + s, y0 + s}, {x0, y0 + s}, {x0, y0}};
    std::vector<std::vector<Door>> open(4);
    const int seg = open_dir == 0 ? 1 : open_dir == 1 ? 2 : open_dir == 2 ? 3 : 0;
    open[seg] = {{s / 2, 1.8}};
    addFence(w, pts, 2.0, open);
    const Vec2 cc(x0 + s / 2 + jitter(rng, 0.3), y0 + s / 2 + jitter(rng, 0.3));
    addRobotArm(w, numbered("robot_arm", ++arm), Pose2{cc.x(), cc.y(), jitter(rng, kPi)}, rng);
    const Vec2 away = open_dir == 0 || open_dir == 2 ? Vec2(0, 1) : Vec2(1, 0);
    const Vec2 tp = cc + 1.9 * away;
    addTable(w, Pose2{tp.x(), tp.y(), away.x() != 0 ? kPi / 2 : 0}, 1.2, 0.7, false);
  };
  cell(1.5, 2.0, 0);
  cell(11.5, 2.0, 2);
  cell(1.5, 13.0, 0);
  cell(11.5, 13.0, 2);
  cell(1.5, 28.0, 0);
  cell(11.5, 28.0, 2);
  cell(1.5, 38.0, 0);
  // Machines next to the fourth slot of the middle-west block.
  addMachine(w, Pose2{14.5, 39.5, 0}, 3.0, 2.2, 2.4, rng);
  addMachine(w, Pose2{14.5, 43.2, 0}, 3.0, 2.0, 2.0, rng);
  // East: conveyor line and CNC machines with narrow passages and workbenches between.
  addConveyor(w, Pose2{28.0, 11.0, kPi / 2}, 16.0);
  for (double y : {4.0, 9.6, 15.2}) {
    addMachine(w, Pose2{33.5, y, kPi / 2}, 3.6, 2.2, 2.5, rng);
    addMachine(w, Pose2{40.2, y, kPi / 2}, 3.6, 2.2, 2.2, rng);
    addCabinet(w, Pose2{31.0, y + 1.6, 0}, 1.0, 0.6, 1.0);  // tool cabinets leave ~1.4 m
  }
  for (double y : {6.8, 12.4}) addTable(w, Pose2{36.85, y, kPi / 2}, 1.6, 0.7, false);
  // Press line in the middle east with narrow gaps.
  for (double x : {28.5, 33.4, 38.3}) addMachine(w, Pose2{x, 34.0, 0}, 3.5, 3.0, 3.4, rng);
  addConveyor(w, Pose2{33.4, 30.6, 0}, 14.0, 0.7);
  for (double x : {28.0, 36.0}) addPallet(w, Pose2{x, 38.5, 0}, true, rng);
  addBoxStack(w, Pose2{42.5, 40.5, 0}, rng);
  // Storage zone in the north: four rack rows with 2.5 m aisles, pallets.
  for (double x : {3.5, 7.1, 10.7, 14.3}) {
    addPalletRack(w, Pose2{x, 60.0, kPi / 2}, 5, 1.1, 4.0, 3, rng);
  }
  for (int i = 0; i < 4; ++i) addPallet(w, Pose2{30.0 + 1.4 * i, 66.5, kPi / 2}, true, rng);
  // North-east assembly: two conveyor lines with workbenches, parts shelves on the east wall.
  for (double y : {53.5, 60.0}) {
    addConveyor(w, Pose2{34.0, y, 0}, 13.0, 0.7);
    for (double x : {29.0, 32.5, 36.0}) {
      addTable(w, Pose2{x, y + 1.75, 0}, 1.6, 0.7, false);
      addCabinet(w, Pose2{x + 1.2, y + 1.75, 0}, 0.5, 0.5, 0.9);
    }
  }
  for (double y : {52.0, 56.0, 64.0}) addShelf(w, Pose2{44.5, y, kPi}, 2.4, 0.5, 2.2, 4, rng);
  // Middle east: a second machine row behind the press line, tight gaps.
  for (double x : {29.0, 33.6, 38.2}) addMachine(w, Pose2{x, 43.6, 0}, 3.0, 2.2, 2.3, rng);
  addShelf(w, Pose2{42.8, 43.6, kPi / 2}, 1.8, 0.5, 2.0, 4, rng);
  // West: shelving and a workbench north of the last cell, parts along the main aisle.
  for (double x : {2.5, 5.2}) addShelf(w, Pose2{x, 46.8, -kPi / 2}, 2.4, 0.5, 2.2, 4, rng);
  addTable(w, Pose2{10.0, 46.5, 0}, 1.8, 0.8, false);
  for (double y : {5.0, 9.0, 27.0, 31.0}) addPallet(w, Pose2{18.6, y, 0}, true, rng);
  addBoxStack(w, Pose2{18.6, 37.0, 0.2}, rng);
  for (const Vec2& p : {Vec2(27.0, 45.0), Vec2(27.8, 45.0), Vec2(43.8, 25.5)}) addBarrel(w, p);
  // Forklifts: main aisle, cross aisle, storage zone.
  addForklift(w, numbered("forklift", ++fl), Pose2{21.3, 30.0, kPi / 2 + jitter(rng, 0.1)}, rng);
  addForklift(w, numbered("forklift", ++fl), Pose2{36.0, 23.4, kPi + jitter(rng, 0.1)}, rng);
  addForklift(w, numbered("forklift", ++fl), Pose2{10.0, 50.3, 0.3}, rng);
  addForklift(w, numbered("forklift", ++fl), Pose2{24.0, 64.0, -kPi / 2 + 0.3}, rng);
  // Building columns along the main aisle.
  for (double y : {11.0, 35.5, 58.0}) {
    addPillar(w, Vec2(19.6, y), 0.5, h, false);
    addPillar(w, Vec2(25.4, y), 0.5, h, false);
  }
  finishScene(c, w);
}

// ---------------------------------------------------------------- construction 12 × 8
// A mock construction site: hoarding walls, a partial stud wall, three freestanding window
// frames, a rolling work platform, a traffic cone, lumber, drywall, sawhorses and buckets.
void generateConstruction(const SceneConfig& c, World& w) {
  Rng rng(static_cast<std::uint64_t>(c.seed));
  addFloorAndCeiling(w, c.size_x_m, c.size_y_m, c.ceiling_m, c.ceiling);
  addShell(c, w, w.addInstance("walls", "wall"));
  addStudWall(w, Vec2(5.2, 0.1), Vec2(5.2, 4.2), 2.6);
  addWindowFrame(w, "window_frame_01", Pose2{2.4, 2.2, jitter(rng, 0.1)}, 1.2, 1.5);
  addWindowFrame(w, "window_frame_02", Pose2{8.4, 5.9, kPi / 2 + jitter(rng, 0.1)}, 1.0, 1.3);
  addWindowFrame(w, "window_frame_03", Pose2{10.3, 2.3, 0.35}, 1.2, 1.4);
  addWorkPlatform(w, "work_platform_01", Pose2{7.6, 1.9, 0.05});
  addTrafficCone(w, "traffic_cone_01", Pose2{3.6, 5.6, 0.4});
  addLumberStack(w, Pose2{2.0, 7.35, 0}, rng);
  const int drywall = w.addInstance("drywall", "drywall");
  Parts(w, drywall, Pose2{10.6, 7.3, 0}).box(Vec3(-1.2, -0.6, 0), Vec3(1.2, 0.6, 0.35));
  addSawhorse(w, Pose2{6.0, 7.3, 0});
  addBucket(w, Vec2(0.5, 0.5));
  addBucket(w, Vec2(11.5, 0.5));
  addBucket(w, Vec2(5.9, 4.7));
  const int bags = w.addInstance("cement_bags", "boxes");
  for (int i = 0; i < 3; ++i) {
    Parts(w, bags, Pose2{0.6, 4.0 + 0.5 * i, 0})
        .box(Vec3(-0.3, -0.22, 0), Vec3(0.3, 0.22, 0.15 + 0.12 * (i % 2)));
  }
  finishScene(c, w);
}

// ---------------------------------------------------------------- lobby 12 × 23
// An office lobby: reception desk, four pillars, a lounge, a café and a bar counter, with 11
// chairs of six designs.
void generateLobby(const SceneConfig& c, World& w) {
  Rng rng(static_cast<std::uint64_t>(c.seed));
  addFloorAndCeiling(w, c.size_x_m, c.size_y_m, c.ceiling_m, c.ceiling);
  const int walls = w.addInstance("walls", "wall");
  addShell(c, w, walls);
  const int doors = w.addInstance("entrance", "door");
  Parts(w, doors, Pose3::Identity()).box(Vec3(4.5, 0.08, 0), Vec3(7.5, 0.14, 2.5));
  for (const Vec2& p : {Vec2(4, 8), Vec2(8, 8), Vec2(4, 15), Vec2(8, 15)}) {
    addPillar(w, p, 0.5, c.ceiling_m, true);
  }
  int n = 0;
  auto chair = [&](const Vec2& p, const Vec2& look, ChairDesign d) {
    addChair(w, numbered("chair", ++n), facing(p, look, rng, 0.03), d, rng);
  };
  // Reception.
  addCounter(w, Pose2{6.0, 19.2, kPi / 2}, 3.6, 0.7, 1.1);
  addShelf(w, Pose2{6.0, 22.6, -kPi / 2}, 3.0, 0.4, 2.0, 4, rng);
  chair(Vec2(6.2, 20.5), Vec2(6.2, 19.0), ChairDesign::Office);
  // Lounge in the south-west.
  addSofa(w, Pose2{0.7, 4.5, 0}, 2.2);
  addTable(w, Pose2{2.1, 4.5, 0}, 1.0, 0.6, false);
  chair(Vec2(3.6, 3.6), Vec2(2.1, 4.5), ChairDesign::Armchair);
  chair(Vec2(3.6, 5.6), Vec2(2.1, 4.5), ChairDesign::Armchair);
  chair(Vec2(2.0, 10.8), Vec2(3.0, 11.5), ChairDesign::Tub);
  addPlant(w, Pose2{0.6, 1.0, 0}, 1.5);
  addPlant(w, Pose2{11.4, 22.4, 0}, 1.6);
  addPlant(w, Pose2{0.6, 22.4, 0}, 1.4);
  // Café in the east: a round table with three dining chairs, one with two cantilever chairs.
  const Vec2 t1(9.2, 4.2), t2(9.2, 11.0);
  addTable(w, Pose2{t1.x(), t1.y(), 0}, 0.9, 0.9, true);
  chair(t1 + Vec2(-0.85, 0.0), t1, ChairDesign::Dining);
  chair(t1 + Vec2(0.45, 0.8), t1, ChairDesign::Dining);
  chair(t1 + Vec2(0.45, -0.8), t1, ChairDesign::Dining);
  addTable(w, Pose2{t2.x(), t2.y(), 0}, 0.8, 0.8, true);
  chair(t2 + Vec2(-0.8, 0.1), t2, ChairDesign::Cantilever);
  chair(t2 + Vec2(0.75, 0.3), t2, ChairDesign::Cantilever);
  // Bar counter along the east wall with two stools.
  addCounter(w, Pose2{11.5, 16.0, 0}, 3.0, 0.6, 1.05);
  chair(Vec2(10.55, 15.1), Vec2(11.5, 15.1), ChairDesign::BarStool);
  chair(Vec2(10.55, 16.9), Vec2(11.5, 16.9), ChairDesign::BarStool);
  // Waiting area along the west wall, plants at the pillars, a water cooler and a stand.
  addSofa(w, Pose2{0.6, 17.0, 0}, 2.4);
  addTable(w, Pose2{1.9, 17.0, 0}, 0.9, 0.5, false);
  addSofa(w, Pose2{11.4, 7.5, kPi}, 2.0);
  for (const Vec2& p : {Vec2(4.6, 8.0), Vec2(7.4, 15.0)}) addPlant(w, Pose2{p.x(), p.y(), 0}, 1.2);
  addCabinet(w, Pose2{11.6, 20.5, kPi}, 0.4, 0.4, 1.3);
  addCabinet(w, Pose2{3.2, 1.2, 0}, 0.6, 0.4, 1.4);
  finishScene(c, w);
}

}  // namespace vantage::sim
