// Triangle-mesh primitives the scene generators build objects from (boxes, cylinders between
// two points, cones, spheres), with outward winding so normals point out of solids.
#pragma once

#include <cstdint>
#include <vector>

#include "core/geometry/types.h"

namespace vantage::sim {

using Tri = Eigen::Matrix<std::uint32_t, 3, 1>;

struct Mesh {
  std::vector<Vec3f> vertices;
  std::vector<Tri> triangles;

  // Appends `other` transformed by T (maps other's coordinates into this mesh's frame).
  void append(const Mesh& other, const Pose3& T = Pose3::Identity());
  std::uint32_t addVertex(const Vec3& p) {
    vertices.push_back(p.cast<float>());
    return static_cast<std::uint32_t>(vertices.size() - 1);
  }
  void addTriangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    triangles.push_back(Tri(a, b, c));
  }
  void addQuad(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    addTriangle(a, b, c);
    addTriangle(a, c, d);
  }
  double area() const;
};

// Axis-aligned box between two corners.
Mesh makeBox(const Vec3& lo, const Vec3& hi);
// Cylinder (or truncated cone when r_a != r_b) from point a to point b.
Mesh makeCylinder(const Vec3& a, const Vec3& b, double r_a, double r_b, int segments = 12);
// UV sphere.
Mesh makeSphere(const Vec3& c, double r, int rings = 8, int segments = 12);
// Box of the given size centred at the origin, rotated by yaw about z then moved to c.
Mesh makeOrientedBox(const Vec3& c, const Vec3& size, double yaw);
// A thin slab between two points on the floor (a wall from a to b), thickness t, z in [z0, z1].
Mesh makeWall(const Vec2& a, const Vec2& b, double thickness, double z0, double z1);

}  // namespace vantage::sim
