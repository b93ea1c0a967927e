#include "tools/sim/mesh.h"

#include <cmath>

namespace vantage::sim {

void Mesh::append(const Mesh& other, const Pose3& T) {
  const auto base = static_cast<std::uint32_t>(vertices.size());
  vertices.reserve(vertices.size() + other.vertices.size());
  for (const Vec3f& v : other.vertices) vertices.push_back((T * v.cast<double>()).cast<float>());
  triangles.reserve(triangles.size() + other.triangles.size());
  const bool flip = T.linear().determinant() < 0;  // a mirroring scale turns faces inside out
  for (const Tri& t : other.triangles) {
    triangles.push_back(flip ? Tri(t[0] + base, t[2] + base, t[1] + base)
                             : Tri(t[0] + base, t[1] + base, t[2] + base));
  }
}

double Mesh::area() const {
  double a = 0;
  for (const Tri& t : triangles) {
    const Vec3f e1 = vertices[t[1]] - vertices[t[0]];
    const Vec3f e2 = vertices[t[2]] - vertices[t[0]];
    a += 0.5 * e1.cross(e2).norm();
  }
  return a;
}

Mesh makeBox(const Vec3& lo, const Vec3& hi) {
  Mesh m;
  for (int i = 0; i < 8; ++i) {
    m.addVertex(
        Vec3((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z()));
  }
  // Outward-facing quads (counter-clockwise seen from outside).
  m.addQuad(0, 2, 3, 1);  // -z
  m.addQuad(4, 5, 7, 6);  // +z
  m.addQuad(0, 1, 5, 4);  // -y
  m.addQuad(2, 6, 7, 3);  // +y
  m.addQuad(0, 4, 6, 2);  // -x
  m.addQuad(1, 3, 7, 5);  // +x
  return m;
}

Mesh makeCylinder(const Vec3& a, const Vec3& b, double r_a, double r_b, int segments) {
  Mesh m;
  const Vec3 axis = b - a;
  const double len = axis.norm();
  if (len < 1e-9 || segments < 3) return m;
  const Vec3 w = axis / len;
  const Vec3 helper = std::abs(w.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  const Vec3 u = w.cross(helper).normalized();
  const Vec3 v = w.cross(u);
  const std::uint32_t ca = m.addVertex(a);
  const std::uint32_t cb = m.addVertex(b);
  for (int i = 0; i < segments; ++i) {
    const double ang = 2.0 * kPi * i / segments;
    const Vec3 dir = std::cos(ang) * u + std::sin(ang) * v;
    m.addVertex(a + r_a * dir);
    m.addVertex(b + r_b * dir);
  }
  for (int i = 0; i < segments; ++i) {
    const std::uint32_t a0 = 2 + 2 * i, b0 = a0 + 1;
    const std::uint32_t a1 = 2 + 2 * ((i + 1) % segments), b1 = a1 + 1;
    m.addQuad(a0, a1, b1, b0);
    if (r_a > 0) m.addTriangle(ca, a1, a0);
    if (r_b > 0) m.addTriangle(cb, b0, b1);
  }
  return m;
}

Mesh makeSphere(const Vec3& c, double r, int rings, int segments) {
  Mesh m;
  const std::uint32_t bottom = m.addVertex(c - Vec3(0, 0, r));
  for (int i = 1; i < rings; ++i) {
    const double th = kPi * i / rings - 0.5 * kPi;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2.0 * kPi * j / segments;
      m.addVertex(c +
                  r * Vec3(std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), std::sin(th)));
    }
  }
  const std::uint32_t top = m.addVertex(c + Vec3(0, 0, r));
  auto at = [&](int ring, int j) {
    return static_cast<std::uint32_t>(1 + (ring - 1) * segments + (j % segments));
  };
  for (int j = 0; j < segments; ++j) {
    m.addTriangle(bottom, at(1, j + 1), at(1, j));
    m.addTriangle(top, at(rings - 1, j), at(rings - 1, j + 1));
  }
  for (int i = 1; i < rings - 1; ++i) {
    for (int j = 0; j < segments; ++j)
      m.addQuad(at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
  }
  return m;
}

Mesh makeOrientedBox(const Vec3& c, const Vec3& size, double yaw) {
  Mesh out;
  Pose3 T = Pose3::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = c;
  out.append(makeBox(-0.5 * size, 0.5 * size), T);
  return out;
}

Mesh makeWall(const Vec2& a, const Vec2& b, double thickness, double z0, double z1) {
  const Vec2 d = b - a;
  const double len = d.norm();
  const Vec2 mid = 0.5 * (a + b);
  return makeOrientedBox(Vec3(mid.x(), mid.y(), 0.5 * (z0 + z1)), Vec3(len, thickness, z1 - z0),
                         std::atan2(d.y(), d.x()));
}

}  // namespace vantage::sim
