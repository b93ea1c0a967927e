#include "tools/sim/objects.h"

#include <algorithm>
#include <cmath>

namespace vantage::sim {
namespace {

double uni(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

Mat3 rotZ(double a) { return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(); }
Mat3 rotY(double a) { return Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix(); }

}  // namespace

void Parts::box(const Vec3& lo, const Vec3& hi) {
  world_.addMesh(instance_, makeBox(lo.cwiseMin(hi), lo.cwiseMax(hi)), T_W_O_);
}

void Parts::obox(const Vec3& c, const Vec3& size, double yaw) {
  world_.addMesh(instance_, makeOrientedBox(c, size, yaw), T_W_O_);
}

void Parts::rbox(const Vec3& c, const Vec3& size, const Mat3& R) {
  Pose3 T = Pose3::Identity();
  T.linear() = R;
  T.translation() = c;
  Mesh m;
  m.append(makeBox(-0.5 * size, 0.5 * size), T);
  world_.addMesh(instance_, m, T_W_O_);
}

void Parts::cyl(const Vec3& a, const Vec3& b, double r, int segments) {
  world_.addMesh(instance_, makeCylinder(a, b, r, r, segments), T_W_O_);
}

void Parts::cone(const Vec3& a, const Vec3& b, double r_a, double r_b, int segments) {
  world_.addMesh(instance_, makeCylinder(a, b, r_a, r_b, segments), T_W_O_);
}

void Parts::sphere(const Vec3& c, double r, int rings, int segments) {
  world_.addMesh(instance_, makeSphere(c, r, rings, segments), T_W_O_);
}

void Parts::ring(const Vec3& c, double radius, double tube, int segments) {
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2 * kPi * i / segments, a1 = 2 * kPi * (i + 1) / segments;
    cyl(c + radius * Vec3(std::cos(a0), std::sin(a0), 0),
        c + radius * Vec3(std::cos(a1), std::sin(a1), 0), tube, 6);
  }
}

void Parts::mesh(const Mesh& m) { world_.addMesh(instance_, m, T_W_O_); }

// ---------------------------------------------------------------- building shell

void addWall(World& w, int instance, const Vec2& a, const Vec2& b, double thickness, double height,
             const std::vector<Door>& doors) {
  const Vec2 d = b - a;
  const double len = d.norm();
  if (len < 1e-6) return;
  const Vec2 u = d / len;
  std::vector<Door> sorted = doors;
  std::sort(sorted.begin(), sorted.end(),
            [](const Door& x, const Door& y) { return x.offset_m < y.offset_m; });
  double s = 0;
  auto piece = [&](double s0, double s1, double z0, double z1) {
    if (s1 - s0 < 1e-3 || z1 - z0 < 1e-3) return;
    w.addMesh(instance, makeWall(a + s0 * u, a + s1 * u, thickness, z0, z1));
  };
  for (const Door& door : sorted) {
    const double d0 = std::clamp(door.offset_m - 0.5 * door.width_m, 0.0, len);
    const double d1 = std::clamp(door.offset_m + 0.5 * door.width_m, 0.0, len);
    piece(s, d0, 0, height);
    piece(d0, d1, std::min(door.height_m, height), height);  // lintel
    s = d1;
  }
  piece(s, len, 0, height);
}

void addFloorAndCeiling(World& w, double size_x, double size_y, double ceiling_m,
                        bool with_ceiling) {
  const int floor = w.addInstance("floor", "floor");
  w.addMesh(floor, makeBox(Vec3(0, 0, -0.1), Vec3(size_x, size_y, 0)));
  if (with_ceiling) {
    const int ceiling = w.addInstance("ceiling", "ceiling");
    w.addMesh(ceiling, makeBox(Vec3(0, 0, ceiling_m), Vec3(size_x, size_y, ceiling_m + 0.1)));
  }
}

// ---------------------------------------------------------------- chairs

namespace {

void officeChair(Parts& p, Rng& rng) {
  const double seat_z = uni(rng, 0.44, 0.50);
  // Five-star base with casters, gas column.
  for (int i = 0; i < 5; ++i) {
    const double a = 2 * kPi * i / 5 + 0.3;
    const Vec3 tip(0.30 * std::cos(a), 0.30 * std::sin(a), 0.07);
    p.cyl(Vec3(0, 0, 0.10), tip, 0.02, 6);
    p.sphere(tip - Vec3(0, 0, 0.035), 0.035, 4, 6);
  }
  p.cyl(Vec3(0, 0, 0.08), Vec3(0, 0, seat_z - 0.05), 0.03, 10);
  p.cyl(Vec3(0, 0, 0.10), Vec3(0, 0, 0.26), 0.045, 10);
  // Seat, backrest on a support bar, armrests.
  p.box(Vec3(-0.25, -0.25, seat_z - 0.05), Vec3(0.23, 0.25, seat_z + 0.04));
  p.box(Vec3(-0.30, -0.03, seat_z - 0.04), Vec3(-0.26, 0.03, seat_z + 0.22));
  p.rbox(Vec3(-0.30, 0, seat_z + 0.38), Vec3(0.06, 0.46, 0.50), rotY(-0.12));
  for (double y : {-0.23, 0.23}) {
    p.box(Vec3(-0.05, y - 0.02, seat_z + 0.04), Vec3(-0.01, y + 0.02, seat_z + 0.22));
    p.box(Vec3(-0.16, y - 0.035, seat_z + 0.22), Vec3(0.14, y + 0.035, seat_z + 0.25));
  }
}

void diningChair(Parts& p, Rng& rng) {
  const double seat_z = 0.45, s = 0.22, leg = 0.02;
  const double back_top = uni(rng, 0.88, 0.95);
  for (double x : {-s + leg, s - leg}) {
    for (double y : {-s + leg, s - leg}) {
      const double top = x < 0 ? back_top : seat_z;  // back legs rise into the backrest
      p.box(Vec3(x - leg, y - leg, 0), Vec3(x + leg, y + leg, top));
    }
  }
  p.box(Vec3(-s, -s, seat_z - 0.05), Vec3(s, s, seat_z));  // seat
  for (double y : {-s + leg, s - leg}) p.box(Vec3(-s, y - 0.01, 0.15), Vec3(s, y + 0.01, 0.18));
  p.box(Vec3(-s, -s, back_top - 0.10), Vec3(-s + 2 * leg, s, back_top));  // top rail
  for (double y : {-0.09, 0.0, 0.09}) {                                   // slats
    p.box(Vec3(-s + 0.005, y - 0.02, seat_z), Vec3(-s + 2 * leg - 0.005, y + 0.02, back_top - 0.1));
  }
}

void armchair(Parts& p, Rng& rng) {
  const double wdt = uni(rng, 0.78, 0.86), dpt = 0.80;
  const double hw = wdt / 2, hd = dpt / 2;
  for (double x : {-hd + 0.05, hd - 0.05}) {
    for (double y : {-hw + 0.05, hw - 0.05}) p.cyl(Vec3(x, y, 0), Vec3(x, y, 0.12), 0.025, 8);
  }
  p.box(Vec3(-hd, -hw, 0.12), Vec3(hd, hw, 0.30));                                        // base
  p.box(Vec3(-hd + 0.18, -hw + 0.14, 0.30), Vec3(hd - 0.02, hw - 0.14, 0.44));            // cushion
  p.box(Vec3(-hd, -hw, 0.30), Vec3(-hd + 0.18, hw, 0.85));                                // back
  for (double y : {-hw, hw - 0.14}) p.box(Vec3(-hd, y, 0.30), Vec3(hd, y + 0.14, 0.60));  // arms
}

void barStool(Parts& p, Rng& rng) {
  const double seat_z = uni(rng, 0.72, 0.78);
  p.cyl(Vec3(0, 0, 0), Vec3(0, 0, 0.03), 0.22, 16);              // base disc
  p.cyl(Vec3(0, 0, 0.03), Vec3(0, 0, seat_z - 0.05), 0.03, 10);  // column
  p.ring(Vec3(0, 0, 0.30), 0.17, 0.012, 12);                     // foot ring
  for (int i = 0; i < 4; ++i) {
    const double a = kPi / 2 * i;
    p.cyl(Vec3(0, 0, 0.30), Vec3(0.17 * std::cos(a), 0.17 * std::sin(a), 0.30), 0.01, 6);
  }
  p.cyl(Vec3(0, 0, seat_z - 0.05), Vec3(0, 0, seat_z + 0.03), 0.19, 16);  // seat
  // A low backrest: an arc of posts and a curved rail.
  for (int i = -2; i <= 2; ++i) {
    const double a = kPi + i * 0.35;
    const Vec3 q(0.17 * std::cos(a), 0.17 * std::sin(a), seat_z + 0.03);
    p.cyl(q, q + Vec3(0, 0, 0.22), 0.012, 6);
    if (i < 2) {
      const double b = kPi + (i + 1) * 0.35;
      p.cyl(q + Vec3(0, 0, 0.22), Vec3(0.17 * std::cos(b), 0.17 * std::sin(b), seat_z + 0.25), 0.02,
            6);
    }
  }
}

void cantilever(Parts& p, Rng& rng) {
  const double seat_z = 0.46, hw = 0.22, r = 0.012;
  const double lean = uni(rng, 0.05, 0.12);
  for (double y : {-hw, hw}) {
    p.cyl(Vec3(-0.25, y, r), Vec3(0.25, y, r), r, 6);                          // floor runner
    p.cyl(Vec3(0.25, y, r), Vec3(0.20, y, seat_z - 0.03), r, 6);               // front upright
    p.cyl(Vec3(0.20, y, seat_z - 0.03), Vec3(-0.20, y, seat_z - 0.03), r, 6);  // seat rail
    p.cyl(Vec3(-0.20, y, seat_z - 0.03), Vec3(-0.22 - lean, y, seat_z + 0.42), r, 6);  // back
  }
  p.cyl(Vec3(-0.25, -hw, r), Vec3(-0.25, hw, r), r, 6);
  p.box(Vec3(-0.21, -hw - 0.01, seat_z - 0.02), Vec3(0.22, hw + 0.01, seat_z + 0.02));  // seat
  p.rbox(Vec3(-0.21 - 0.7 * lean, 0, seat_z + 0.30), Vec3(0.025, 2 * hw + 0.02, 0.22),
         rotY(-std::atan2(lean, 0.45)));  // back panel
}

void tubChair(Parts& p, Rng& rng) {
  const double r = uni(rng, 0.34, 0.38);
  p.cyl(Vec3(0, 0, 0), Vec3(0, 0, 0.03), 0.28, 16);  // swivel base
  p.cyl(Vec3(0, 0, 0.03), Vec3(0, 0, 0.22), 0.05, 10);
  p.cyl(Vec3(0, 0, 0.22), Vec3(0, 0, 0.42), r, 20);  // seat tub
  // Back shell: an arc of panels around the rear half, with an arm height at the sides.
  const int n = 10;
  for (int i = 0; i <= n; ++i) {
    const double a = kPi / 2 + kPi * i / n;
    const double top = 0.62 + 0.16 * std::sin(kPi * i / n);
    const Vec3 c((r - 0.04) * std::cos(a), (r - 0.04) * std::sin(a), 0.5 * (0.42 + top));
    p.rbox(c, Vec3(0.07, 2 * r * std::sin(kPi / (2 * n)) + 0.04, top - 0.42), rotZ(a));
  }
}

}  // namespace

int addChair(World& w, const std::string& name, const Pose2& pose, ChairDesign design, Rng& rng,
             bool target) {
  const int id = w.addInstance(name, "chair", target);
  Parts p(w, id, pose);
  switch (design) {
    case ChairDesign::Office:
      officeChair(p, rng);
      break;
    case ChairDesign::Dining:
      diningChair(p, rng);
      break;
    case ChairDesign::Armchair:
      armchair(p, rng);
      break;
    case ChairDesign::BarStool:
      barStool(p, rng);
      break;
    case ChairDesign::Cantilever:
      cantilever(p, rng);
      break;
    case ChairDesign::Tub:
      tubChair(p, rng);
      break;
  }
  return id;
}

// ---------------------------------------------------------------- furniture

int addDesk(World& w, const Pose2& pose, double length, double depth) {
  const int id = w.addInstance("desk", "desk");
  Parts p(w, id, pose);
  const double hx = depth / 2, hy = length / 2;
  p.box(Vec3(-hx, -hy, 0.72), Vec3(hx, hy, 0.75));  // top
  for (double y : {-hy + 0.02, hy - 0.05})
    p.box(Vec3(-hx + 0.03, y, 0), Vec3(hx - 0.03, y + 0.03, 0.72));
  p.box(Vec3(hx - 0.05, -hy + 0.05, 0.35), Vec3(hx - 0.03, hy - 0.05, 0.72));  // modesty panel
  // Monitor and keyboard on top.
  p.box(Vec3(0.15, -0.03, 0.75), Vec3(0.22, 0.03, 0.90));
  p.box(Vec3(0.17, -0.30, 0.90), Vec3(0.20, 0.30, 1.20));
  p.box(Vec3(-0.25, -0.22, 0.75), Vec3(-0.10, 0.22, 0.77));
  return id;
}

int addTable(World& w, const Pose2& pose, double length, double depth, bool round) {
  const int id = w.addInstance("table", "table");
  Parts p(w, id, pose);
  if (round) {
    p.cyl(Vec3(0, 0, 0.71), Vec3(0, 0, 0.74), length / 2, 24);
    p.cyl(Vec3(0, 0, 0), Vec3(0, 0, 0.71), 0.04, 10);
    p.cyl(Vec3(0, 0, 0), Vec3(0, 0, 0.03), 0.25, 16);
  } else {
    const double hx = length / 2, hy = depth / 2;
    p.box(Vec3(-hx, -hy, 0.71), Vec3(hx, hy, 0.75));
    for (double x : {-hx + 0.08, hx - 0.08}) {
      for (double y : {-hy + 0.08, hy - 0.08}) p.cyl(Vec3(x, y, 0), Vec3(x, y, 0.71), 0.03, 8);
    }
  }
  return id;
}

int addShelf(World& w, const Pose2& pose, double length, double depth, double height, int levels,
             Rng& rng) {
  const int id = w.addInstance("shelf", "shelf");
  Parts p(w, id, pose);
  const double hx = depth / 2, hy = length / 2;
  for (double y : {-hy, hy - 0.03}) p.box(Vec3(-hx, y, 0), Vec3(hx, y + 0.03, height));
  p.box(Vec3(-hx, -hy, 0), Vec3(-hx + 0.01, hy, height));  // back panel
  for (int i = 0; i <= levels; ++i) {
    const double z = 0.05 + (height - 0.08) * i / levels;
    p.box(Vec3(-hx, -hy, z), Vec3(hx, hy, z + 0.025));
    if (i == levels) break;
    // Books / binders / boxes on the level.
    double y = -hy + 0.05;
    const double level_h = (height - 0.08) / levels;
    while (y < hy - 0.12) {
      const double wy = uni(rng, 0.03, 0.25);
      const double hz = uni(rng, 0.4, 0.85) * level_h;
      if (uni(rng, 0, 1) < 0.8)
        p.box(Vec3(-hx + 0.03, y, z + 0.025),
              Vec3(hx - 0.02, std::min(y + wy, hy - 0.05), z + 0.025 + hz));
      y += wy + uni(rng, 0.0, 0.1);
    }
  }
  return id;
}

int addCabinet(World& w, const Pose2& pose, double length, double depth, double height) {
  const int id = w.addInstance("cabinet", "cabinet");
  Parts p(w, id, pose);
  p.box(Vec3(-depth / 2, -length / 2, 0), Vec3(depth / 2, length / 2, height));
  const int drawers = std::max(1, static_cast<int>(height / 0.3));
  for (int i = 0; i < drawers; ++i) {
    const double z = (i + 0.7) * height / drawers;
    p.box(Vec3(depth / 2, -0.08, z), Vec3(depth / 2 + 0.03, 0.08, z + 0.02));  // handles
  }
  return id;
}

int addSofa(World& w, const Pose2& pose, double length) {
  const int id = w.addInstance("sofa", "sofa");
  Parts p(w, id, pose);
  const double hy = length / 2;
  p.box(Vec3(-0.45, -hy, 0.08), Vec3(0.45, hy, 0.42));
  p.box(Vec3(-0.45, -hy, 0.42), Vec3(-0.25, hy, 0.85));
  for (double y : {-hy, hy - 0.18}) p.box(Vec3(-0.45, y, 0.42), Vec3(0.45, y + 0.18, 0.62));
  const int n = std::max(1, static_cast<int>((length - 0.36) / 0.6));
  const double cw = (length - 0.36) / n;
  for (int i = 0; i < n; ++i) {
    const double y0 = -hy + 0.18 + i * cw;
    p.box(Vec3(-0.25, y0 + 0.01, 0.42), Vec3(0.42, y0 + cw - 0.01, 0.52));
  }
  for (double x : {-0.4, 0.4}) {
    for (double y : {-hy + 0.05, hy - 0.05}) p.cyl(Vec3(x, y, 0), Vec3(x, y, 0.08), 0.025, 6);
  }
  return id;
}

int addPlant(World& w, const Pose2& pose, double height) {
  const int id = w.addInstance("plant", "plant");
  Parts p(w, id, pose);
  p.cone(Vec3(0, 0, 0), Vec3(0, 0, 0.4), 0.16, 0.22, 12);
  p.cyl(Vec3(0, 0, 0.4), Vec3(0, 0, height * 0.6), 0.02, 6);
  p.sphere(Vec3(0, 0, height * 0.7), 0.3, 6, 10);
  p.sphere(Vec3(0.12, 0.08, height * 0.55), 0.22, 5, 8);
  p.sphere(Vec3(-0.1, -0.1, height * 0.85), 0.2, 5, 8);
  return id;
}

int addCounter(World& w, const Pose2& pose, double length, double depth, double height) {
  const int id = w.addInstance("counter", "counter");
  Parts p(w, id, pose);
  p.box(Vec3(-depth / 2, -length / 2, 0.08), Vec3(depth / 2, length / 2, height - 0.04));
  p.box(Vec3(-depth / 2 + 0.05, -length / 2 + 0.02, 0),
        Vec3(depth / 2 - 0.05, length / 2 - 0.02, 0.08));
  p.box(Vec3(-depth / 2 - 0.03, -length / 2 - 0.03, height - 0.04),
        Vec3(depth / 2 + 0.05, length / 2 + 0.03, height));
  return id;
}

int addPillar(World& w, const Vec2& c, double size, double height, bool round) {
  const int id = w.addInstance("pillar", "pillar");
  Parts p(w, id, Pose2{c.x(), c.y(), 0});
  if (round) {
    p.cyl(Vec3(0, 0, 0), Vec3(0, 0, height), size / 2, 20);
  } else {
    p.box(Vec3(-size / 2, -size / 2, 0), Vec3(size / 2, size / 2, height));
  }
  return id;
}

int addWhiteboard(World& w, const Pose2& pose, double width) {
  const int id = w.addInstance("whiteboard", "whiteboard");
  Parts p(w, id, pose);
  const double hw = width / 2;
  p.box(Vec3(-0.02, -hw, 0.9), Vec3(0.02, hw, 2.0));  // board
  p.box(Vec3(-0.03, -hw - 0.03, 0.87), Vec3(0.03, hw + 0.03, 0.9));
  p.box(Vec3(0.02, -hw * 0.8, 0.92), Vec3(0.1, hw * 0.8, 0.95));  // marker tray
  for (double y : {-hw - 0.03, hw}) {
    p.box(Vec3(-0.02, y, 0.08), Vec3(0.02, y + 0.03, 2.0));  // posts
    p.box(Vec3(-0.3, y, 0.05), Vec3(0.3, y + 0.03, 0.08));   // feet
    for (double x : {-0.28, 0.28}) p.sphere(Vec3(x, y + 0.015, 0.025), 0.025, 4, 6);
  }
  return id;
}

int addBin(World& w, const Vec2& c) {
  const int id = w.addInstance("bin", "bin");
  Parts p(w, id, Pose2{c.x(), c.y(), 0});
  p.cone(Vec3(0, 0, 0), Vec3(0, 0, 0.45), 0.15, 0.17, 14);
  return id;
}

// ---------------------------------------------------------------- industrial

int addForklift(World& w, const std::string& name, const Pose2& pose, Rng& rng, bool target) {
  const int id = w.addInstance(name, "forklift", target);
  Parts p(w, id, pose);
  // Frame: x forward (forks), origin under the chassis centre. Overall ~2.6 m x 1.15 m.
  const double hw = 0.55;
  p.box(Vec3(-0.75, -hw, 0.15), Vec3(0.75, hw, 0.55));             // chassis
  p.box(Vec3(-1.10, -hw, 0.15), Vec3(-0.75, hw, 0.95));            // counterweight
  p.cyl(Vec3(-1.10, -hw, 0.55), Vec3(-1.10, hw, 0.55), 0.40, 12);  // rounded rear
  for (double y : {-hw - 0.02, hw - 0.18}) {                       // wheels
    p.cyl(Vec3(0.55, y, 0.30), Vec3(0.55, y + 0.20, 0.30), 0.30, 14);
    p.cyl(Vec3(-0.75, y + 0.02, 0.24), Vec3(-0.75, y + 0.18, 0.24), 0.24, 14);
  }
  p.box(Vec3(-0.65, -0.30, 0.55), Vec3(-0.20, 0.30, 0.68));           // seat base
  p.box(Vec3(-0.55, -0.25, 0.68), Vec3(-0.15, 0.25, 0.76));           // seat
  p.rbox(Vec3(-0.58, 0, 0.98), Vec3(0.08, 0.48, 0.45), rotY(-0.15));  // seat back
  p.box(Vec3(0.20, -0.45, 0.55), Vec3(0.65, 0.45, 0.85));             // dashboard / cowl
  p.cyl(Vec3(0.35, 0, 0.85), Vec3(0.20, 0, 1.05), 0.03, 6);           // steering column
  p.ring(Vec3(0.18, 0, 1.07), 0.16, 0.015, 10);                       // steering wheel
  // Overhead guard: four posts and a grid roof.
  const double roof = 2.10;
  for (double x : {-0.70, 0.45}) {
    for (double y : {-hw + 0.05, hw - 0.05}) {
      p.cyl(Vec3(x, y, x > 0 ? 0.85 : 0.95), Vec3(x + (x > 0 ? 0.05 : 0.0), y, roof), 0.035, 8);
    }
  }
  p.box(Vec3(-0.75, -hw, roof), Vec3(0.55, -hw + 0.06, roof + 0.06));
  p.box(Vec3(-0.75, hw - 0.06, roof), Vec3(0.55, hw, roof + 0.06));
  for (int i = 0; i < 5; ++i) {
    const double x = -0.72 + i * 0.31;
    p.box(Vec3(x, -hw, roof + 0.01), Vec3(x + 0.05, hw, roof + 0.05));
  }
  // Mast: two channels with cross members, the lift cylinder, carriage and forks.
  const double mast_h = uni(rng, 2.2, 2.5);
  const double lift = uni(rng, 0.05, 0.5);
  for (double y : {-0.38, 0.30}) p.box(Vec3(0.78, y, 0.10), Vec3(0.90, y + 0.08, mast_h));
  for (double z : {0.5, 1.4, mast_h - 0.1}) p.box(Vec3(0.80, -0.38, z), Vec3(0.88, 0.38, z + 0.08));
  p.cyl(Vec3(0.80, 0, 0.15), Vec3(0.80, 0, mast_h - 0.4), 0.05, 8);
  p.box(Vec3(0.92, -0.45, 0.10 + lift), Vec3(0.97, 0.45, 0.65 + lift));  // carriage
  for (double z : {0.15, 0.40, 0.62})
    p.box(Vec3(0.92, -0.45, z + lift), Vec3(0.98, 0.45, z + lift + 0.03));
  for (double y : {-0.30, 0.20}) {
    p.box(Vec3(0.97, y, 0.05 + lift), Vec3(1.02, y + 0.10, 0.60 + lift));  // fork shank
    p.box(Vec3(0.97, y, 0.05 + lift), Vec3(2.05, y + 0.10, 0.10 + lift));  // tine
  }
  return id;
}

int addRobotArm(World& w, const std::string& name, const Pose2& pose, Rng& rng, bool target) {
  const int id = w.addInstance(name, "robot_arm", target);
  Parts p(w, id, pose);
  p.box(Vec3(-0.35, -0.35, 0), Vec3(0.35, 0.35, 0.45));  // pedestal
  p.cyl(Vec3(0, 0, 0.45), Vec3(0, 0, 0.70), 0.28, 20);   // base
  const double q0 = uni(rng, -kPi, kPi);                 // turret yaw
  const double q1 = uni(rng, -0.9, 0.2);                 // shoulder pitch from vertical
  const double q2 = uni(rng, 0.6, 1.8);                  // elbow
  const double q3 = uni(rng, -0.8, 0.8);                 // wrist pitch
  const Mat3 R0 = rotZ(q0);
  const Vec3 shoulder(0.0, 0.0, 0.95);
  // Turret with the shoulder motor housing.
  p.rbox(Vec3(0, 0, 0.82), Vec3(0.42, 0.36, 0.26), R0);
  p.cyl(shoulder + R0 * Vec3(0, -0.22, 0), shoulder + R0 * Vec3(0, 0.22, 0), 0.16, 16);
  // Upper arm (box link) from shoulder to elbow.
  const double l1 = 0.85, l2 = 0.80, l3 = 0.18;
  const Vec3 dir1 = R0 * (rotY(q1) * Vec3(0, 0, 1));
  const Vec3 elbow = shoulder + l1 * dir1;
  const Mat3 R1 = R0 * rotY(q1);
  p.rbox(0.5 * (shoulder + elbow), Vec3(0.18, 0.20, l1), R1);
  p.cyl(elbow + R0 * Vec3(0, -0.15, 0), elbow + R0 * Vec3(0, 0.15, 0), 0.12, 14);
  // Forearm (cylinder) from elbow to wrist.
  const Mat3 R2 = R1 * rotY(q2);
  const Vec3 wrist = elbow + l2 * (R2 * Vec3(0, 0, 1));
  p.cyl(elbow, wrist, 0.075, 12);
  p.sphere(wrist, 0.09, 6, 10);
  // Wrist, flange and a two-finger gripper.
  const Mat3 R3 = R2 * rotY(q3);
  const Vec3 flange = wrist + l3 * (R3 * Vec3(0, 0, 1));
  p.cyl(wrist, flange, 0.055, 10);
  p.rbox(flange + R3 * Vec3(0, 0, 0.03), Vec3(0.16, 0.07, 0.06), R3);
  for (double s : {-0.055, 0.055}) {
    p.rbox(flange + R3 * Vec3(s, 0, 0.12), Vec3(0.025, 0.05, 0.12), R3);
  }
  // Cable loop along the upper arm.
  p.cyl(shoulder + R1 * Vec3(-0.13, 0, 0.1), elbow + R1 * Vec3(-0.13, 0, -0.1), 0.025, 6);
  return id;
}

int addPalletRack(World& w, const Pose2& pose, int bays, double depth, double height, int levels,
                  Rng& rng) {
  // Frame, pallets and goods are separate instances, so that each gets its own colour.
  const int id = w.addInstance("rack", "rack");
  Parts p(w, id, pose);
  Parts pallets(w, w.addInstance("rack_pallets", "pallet"), pose);
  Parts goods(w, w.addInstance("rack_goods", "boxes"), pose);
  const double bay = 2.7, len = bays * bay, hd = depth / 2;
  const double x0 = -len / 2;
  for (int i = 0; i <= bays; ++i) {  // upright frames with bracing
    const double x = x0 + i * bay;
    for (double y : {-hd, hd - 0.08}) p.box(Vec3(x - 0.05, y, 0), Vec3(x + 0.05, y + 0.08, height));
    for (int k = 0; k < 4; ++k) {
      const double za = 0.2 + k * (height - 0.4) / 4, zb = za + (height - 0.4) / 4;
      const Vec3 a(x, -hd + 0.04, (k % 2) ? zb : za), b(x, hd - 0.04, (k % 2) ? za : zb);
      p.cyl(a, b, 0.015, 6);
    }
  }
  for (int l = 0; l < levels; ++l) {
    const double z = 0.12 + l * (height - 0.3) / levels;
    for (double y : {-hd, hd - 0.06}) p.box(Vec3(x0, y, z), Vec3(x0 + len, y + 0.06, z + 0.12));
    for (int i = 0; i < bays; ++i) {  // two pallet positions per bay
      for (int k = 0; k < 2; ++k) {
        if (uni(rng, 0, 1) < 0.25) continue;
        const double cx = x0 + i * bay + 0.1 + k * 1.25 + 0.6;
        const double top = z + 0.12;
        pallets.box(Vec3(cx - 0.55, -hd + 0.05, top), Vec3(cx + 0.55, hd - 0.05, top + 0.14));
        const double lh = std::min(uni(rng, 0.5, 1.1), (height - 0.3) / levels - 0.35);
        if (lh > 0.15) {
          goods.box(Vec3(cx - 0.5, -hd + 0.1, top + 0.14),
                    Vec3(cx + uni(rng, 0.2, 0.5), hd - 0.1, top + 0.14 + lh));
        }
      }
    }
  }
  return id;
}

int addPallet(World& w, const Pose2& pose, bool loaded, Rng& rng) {
  const int id = w.addInstance("pallet", "pallet");
  Parts p(w, id, pose);
  for (double x : {-0.55, -0.05, 0.45}) p.box(Vec3(x, -0.4, 0), Vec3(x + 0.1, 0.4, 0.1));
  for (int i = 0; i < 5; ++i) {
    const double y = -0.4 + i * 0.19;
    p.box(Vec3(-0.6, y, 0.1), Vec3(0.6, y + 0.1, 0.14));
  }
  if (loaded) {
    const int n = 1 + static_cast<int>(uni(rng, 0, 3.99));
    double z = 0.14;
    for (int k = 0; k < n; ++k) {
      const double h = uni(rng, 0.25, 0.5);
      const double s = uni(rng, 0.0, 0.1);
      p.box(Vec3(-0.55 + s, -0.38 + s, z), Vec3(0.55 - s, 0.38 - s, z + h));
      z += h;
    }
  }
  return id;
}

int addConveyor(World& w, const Pose2& pose, double length, double width) {
  const int id = w.addInstance("conveyor", "conveyor");
  Parts p(w, id, pose);
  const double hx = length / 2, hy = width / 2, z = 0.85;
  for (double y : {-hy, hy - 0.06}) p.box(Vec3(-hx, y, z - 0.15), Vec3(hx, y + 0.06, z + 0.05));
  p.box(Vec3(-hx, -hy + 0.06, z - 0.02), Vec3(hx, hy - 0.06, z));  // belt
  for (double x = -hx + 0.1; x < hx; x += 1.5) {                   // leg frames
    for (double y : {-hy + 0.02, hy - 0.06})
      p.box(Vec3(x, y, 0), Vec3(x + 0.05, y + 0.05, z - 0.15));
    p.box(Vec3(x, -hy, 0.2), Vec3(x + 0.05, hy, 0.25));
  }
  for (double x = -hx + 0.6; x < hx - 0.5; x += 2.3) {  // parts on the belt
    p.box(Vec3(x, -0.15, z), Vec3(x + 0.3, 0.15, z + 0.2));
  }
  return id;
}

int addMachine(World& w, const Pose2& pose, double length, double depth, double height, Rng& rng) {
  const int id = w.addInstance("machine", "machine");
  Parts p(w, id, pose);
  const double hx = length / 2, hy = depth / 2;
  p.box(Vec3(-hx, -hy, 0), Vec3(hx, hy, 0.25));                                     // plinth
  p.box(Vec3(-hx + 0.05, -hy + 0.05, 0.25), Vec3(hx - 0.05, hy - 0.05, height));    // enclosure
  p.box(Vec3(-hx * 0.6, hy - 0.05, 0.9), Vec3(hx * 0.4, hy + 0.02, height - 0.3));  // door panel
  p.box(Vec3(hx * 0.5, hy - 0.05, 1.0), Vec3(hx * 0.9, hy + 0.25, 1.6));            // control panel
  p.box(Vec3(-hx * 0.8, -hy * 0.6, height), Vec3(-hx * 0.3, hy * 0.2, height + uni(rng, 0.2, 0.6)));
  p.cyl(Vec3(hx * 0.3, 0, height), Vec3(hx * 0.3, 0, height + 0.8), 0.08, 10);  // duct
  p.box(Vec3(hx * 0.2, -0.1, height + 0.7), Vec3(hx * 0.7, 0.1, height + 0.9));
  return id;
}

int addFence(World& w, const std::vector<Vec2>& points, double height,
             const std::vector<std::vector<Door>>& openings) {
  const int id = w.addInstance("fence", "fence");
  for (std::size_t s = 0; s + 1 < points.size(); ++s) {
    const Vec2 a = points[s], b = points[s + 1];
    const double len = (b - a).norm();
    if (len < 1e-6) continue;
    const Vec2 u = (b - a) / len;
    // Closed spans between openings.
    std::vector<std::pair<double, double>> spans;
    double cur = 0;
    std::vector<Door> doors = s < openings.size() ? openings[s] : std::vector<Door>{};
    std::sort(doors.begin(), doors.end(),
              [](const Door& x, const Door& y) { return x.offset_m < y.offset_m; });
    for (const Door& d : doors) {
      spans.emplace_back(cur, std::max(cur, d.offset_m - d.width_m / 2));
      cur = d.offset_m + d.width_m / 2;
    }
    spans.emplace_back(cur, len);
    Parts p(w, id, Pose3::Identity());
    for (auto [s0, s1] : spans) {
      if (s1 - s0 < 0.05) continue;
      const int posts = std::max(1, static_cast<int>(std::ceil((s1 - s0) / 1.5)));
      for (int k = 0; k <= posts; ++k) {
        const Vec2 q = a + (s0 + (s1 - s0) * k / posts) * u;
        p.box(Vec3(q.x() - 0.03, q.y() - 0.03, 0), Vec3(q.x() + 0.03, q.y() + 0.03, height));
      }
      const Vec2 qa = a + s0 * u, qb = a + s1 * u;
      for (double z : {0.15, height * 0.5, height - 0.05}) {
        w.addMesh(id, makeWall(qa, qb, 0.05, z, z + 0.05));
      }
      // Wire mesh: vertical wires every 0.1 m (the panel a person sees through).
      for (double t = s0 + 0.1; t < s1 - 0.05; t += 0.1) {
        const Vec2 q = a + t * u;
        p.box(Vec3(q.x() - 0.004, q.y() - 0.004, 0.15),
              Vec3(q.x() + 0.004, q.y() + 0.004, height - 0.04));
      }
    }
  }
  return id;
}

int addBarrel(World& w, const Vec2& c) {
  const int id = w.addInstance("barrel", "barrel");
  Parts p(w, id, Pose2{c.x(), c.y(), 0});
  p.cyl(Vec3(0, 0, 0), Vec3(0, 0, 0.88), 0.29, 16);
  for (double z : {0.3, 0.6}) p.cyl(Vec3(0, 0, z), Vec3(0, 0, z + 0.03), 0.30, 16);
  return id;
}

int addBoxStack(World& w, const Pose2& pose, Rng& rng) {
  const int id = w.addInstance("boxes", "boxes");
  Parts p(w, id, pose);
  const int n = 2 + static_cast<int>(uni(rng, 0, 4));
  for (int i = 0; i < n; ++i) {
    const double s = uni(rng, 0.3, 0.6), h = uni(rng, 0.25, 0.5);
    const double x = uni(rng, -0.4, 0.4), y = uni(rng, -0.4, 0.4);
    const double z = (i % 2 == 1) ? 0.5 : 0.0;
    p.obox(Vec3(x, y, z + h / 2), Vec3(s, s * 0.8, h), uni(rng, -0.3, 0.3));
  }
  return id;
}

// ---------------------------------------------------------------- construction

int addWindowFrame(World& w, const std::string& name, const Pose2& pose, double width,
                   double height, bool target) {
  const int id = w.addInstance(name, "window_frame", target);
  Parts p(w, id, pose);
  // The frame stands in the y-z plane on two feet along x.
  const double hw = width / 2, z0 = 0.25, z1 = z0 + height, t = 0.07, d = 0.06;
  p.box(Vec3(-d, -hw, z0), Vec3(d, hw, z0 + t));   // sill
  p.box(Vec3(-d, -hw, z1 - t), Vec3(d, hw, z1));   // head
  p.box(Vec3(-d, -hw, z0), Vec3(d, -hw + t, z1));  // jambs
  p.box(Vec3(-d, hw - t, z0), Vec3(d, hw, z1));
  p.box(Vec3(-d * 0.7, -0.03, z0), Vec3(d * 0.7, 0.03, z1));  // mullion
  const double zt = z0 + 0.62 * height;
  p.box(Vec3(-d * 0.7, -hw, zt - 0.025), Vec3(d * 0.7, hw, zt + 0.025));  // transom
  // Sash frames inside the two lower lights.
  for (double s : {-1.0, 1.0}) {
    const double ya = s < 0 ? -hw + t : 0.03, yb = s < 0 ? -0.03 : hw - t;
    p.box(Vec3(-0.02, ya, z0 + t), Vec3(0.02, yb, z0 + t + 0.04));
    p.box(Vec3(-0.02, ya, zt - 0.065), Vec3(0.02, yb, zt - 0.025));
    p.box(Vec3(-0.02, ya, z0 + t), Vec3(0.02, ya + 0.04, zt - 0.025));
    p.box(Vec3(-0.02, yb - 0.04, z0 + t), Vec3(0.02, yb, zt - 0.025));
  }
  // Stand: feet on the floor and posts up to the sill.
  for (double y : {-hw + 0.1, hw - 0.1}) {
    p.box(Vec3(-0.35, y - 0.04, 0), Vec3(0.35, y + 0.04, 0.06));
    p.box(Vec3(-0.04, y - 0.04, 0.06), Vec3(0.04, y + 0.04, z0));
    p.cyl(Vec3(0.3, y, 0.06), Vec3(0.04, y, z0 + 0.3), 0.015, 6);
    p.cyl(Vec3(-0.3, y, 0.06), Vec3(-0.04, y, z0 + 0.3), 0.015, 6);
  }
  return id;
}

int addWorkPlatform(World& w, const std::string& name, const Pose2& pose, bool target) {
  const int id = w.addInstance(name, "work_platform", target);
  Parts p(w, id, pose);
  const double hx = 0.9, hy = 0.4, deck = 1.2, top = 2.25, r = 0.025;
  for (double x : {-hx, hx}) {
    for (double y : {-hy, hy}) {
      p.cyl(Vec3(x, y, 0.16), Vec3(x, y, top), r, 8);       // upright
      p.cyl(Vec3(x, y, 0.08), Vec3(x, y, 0.16), 0.015, 6);  // caster stem
      p.cyl(Vec3(x - 0.04, y - 0.02, 0.07), Vec3(x - 0.04, y + 0.02, 0.07), 0.07, 10);  // wheel
    }
  }
  for (double z : {0.3, deck - 0.05}) {  // frame rails
    for (double y : {-hy, hy}) p.cyl(Vec3(-hx, y, z), Vec3(hx, y, z), r, 6);
    for (double x : {-hx, hx}) p.cyl(Vec3(x, -hy, z), Vec3(x, hy, z), r, 6);
  }
  for (double y : {-hy, hy})
    p.cyl(Vec3(-hx, y, 0.3), Vec3(hx, y, deck - 0.05), 0.018, 6);         // braces
  p.box(Vec3(-hx, -hy, deck - 0.03), Vec3(hx, hy, deck + 0.03));          // deck
  p.box(Vec3(-hx, -hy, deck + 0.03), Vec3(hx, -hy + 0.02, deck + 0.18));  // toe boards
  p.box(Vec3(-hx, hy - 0.02, deck + 0.03), Vec3(hx, hy, deck + 0.18));
  for (double z : {deck + 0.55, top}) {  // guardrails
    for (double y : {-hy, hy}) p.cyl(Vec3(-hx, y, z), Vec3(hx, y, z), r, 6);
    p.cyl(Vec3(hx, -hy, z), Vec3(hx, hy, z), r, 6);
  }
  for (double z = 0.45; z < deck; z += 0.3)
    p.cyl(Vec3(-hx, -hy, z), Vec3(-hx, hy, z), 0.018, 6);  // ladder
  return id;
}

int addTrafficCone(World& w, const std::string& name, const Pose2& pose, bool target) {
  const int id = w.addInstance(name, "traffic_cone", target);
  Parts p(w, id, pose);
  p.box(Vec3(-0.19, -0.19, 0), Vec3(0.19, 0.19, 0.035));
  p.cone(Vec3(0, 0, 0.035), Vec3(0, 0, 0.72), 0.16, 0.025, 20);
  p.cyl(Vec3(0, 0, 0.35), Vec3(0, 0, 0.47), 0.11, 20);  // reflective collar (a slight bulge)
  return id;
}

int addLumberStack(World& w, const Pose2& pose, Rng& rng) {
  const int id = w.addInstance("lumber", "lumber");
  Parts p(w, id, pose);
  for (double x : {-1.0, 0.0, 1.0}) p.box(Vec3(x - 0.05, -0.45, 0), Vec3(x + 0.05, 0.45, 0.1));
  const int layers = 2 + static_cast<int>(uni(rng, 0, 3));
  for (int l = 0; l < layers; ++l) {
    const double z = 0.1 + l * 0.09;
    for (int k = 0; k < 8; ++k) {
      const double y = -0.42 + k * 0.105;
      p.box(Vec3(-1.25 + uni(rng, -0.05, 0.05), y, z),
            Vec3(1.25 + uni(rng, -0.05, 0.05), y + 0.09, z + 0.045));
    }
  }
  return id;
}

int addStudWall(World& w, const Vec2& a, const Vec2& b, double height) {
  const int id = w.addInstance("stud_wall", "stud_wall");
  const double len = (b - a).norm();
  const Vec2 u = (b - a) / len;
  w.addMesh(id, makeWall(a, b, 0.09, 0, 0.045));
  w.addMesh(id, makeWall(a, b, 0.09, height - 0.045, height));
  for (double s = 0.02; s <= len; s += 0.4) {
    const Vec2 c = a + std::min(s, len - 0.02) * u;
    w.addMesh(id, makeOrientedBox(Vec3(c.x(), c.y(), height / 2), Vec3(0.04, 0.09, height - 0.09),
                                  std::atan2(u.y(), u.x())));
  }
  return id;
}

int addSawhorse(World& w, const Pose2& pose) {
  const int id = w.addInstance("sawhorse", "sawhorse");
  Parts p(w, id, pose);
  p.box(Vec3(-0.5, -0.04, 0.68), Vec3(0.5, 0.04, 0.75));
  for (double x : {-0.4, 0.4}) {
    for (double y : {-0.25, 0.25}) p.cyl(Vec3(x, y, 0), Vec3(x * 0.95, 0, 0.69), 0.02, 6);
  }
  return id;
}

int addBucket(World& w, const Vec2& c) {
  const int id = w.addInstance("bucket", "bucket");
  Parts p(w, id, Pose2{c.x(), c.y(), 0});
  p.cone(Vec3(0, 0, 0), Vec3(0, 0, 0.38), 0.13, 0.15, 14);
  return id;
}

}  // namespace vantage::sim
