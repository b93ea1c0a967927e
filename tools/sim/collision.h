// Contact test between the robot's body box and the world: an Embree point query collects the
// triangles near the box, and an exact separating-axis test decides each one.
#pragma once

#include <optional>

#include "core/geometry/types.h"
#include "tools/sim/world.h"

namespace vantage::sim {

// An oriented box: centre and rotation in W, half extents along its own axes.
struct OrientedBox {
  Vec3 W_center = Vec3::Zero();
  Mat3 R_W_box = Mat3::Identity();
  Vec3 half = Vec3::Zero();
};

struct Contact {
  int instance = kNoInstance;
  std::uint32_t triangle = 0;
  Vec3 W_point = Vec3::Zero();  // centroid of the touching triangle, clamped into the box
};

// Separating-axis test (13 axes) of a box against the triangle (a, b, c).
bool boxIntersectsTriangle(const OrientedBox& box, const Vec3& a, const Vec3& b, const Vec3& c);

// The first triangle of the world intersecting the box, if any.
std::optional<Contact> findContact(const World& world, const OrientedBox& box);

}  // namespace vantage::sim
