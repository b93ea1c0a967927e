#include "tools/sim/collision.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace vantage::sim {

bool boxIntersectsTriangle(const OrientedBox& box, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Work in the box frame, where the box is axis aligned at the origin.
  const Mat3 Rt = box.R_W_box.transpose();
  const std::array<Vec3, 3> v = {Rt * (a - box.W_center), Rt * (b - box.W_center),
                                 Rt * (c - box.W_center)};
  const Vec3& h = box.half;
  const std::array<Vec3, 3> e = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
  auto separated = [&](const Vec3& axis) {
    const double len2 = axis.squaredNorm();
    if (len2 < 1e-18) return false;  // parallel edges give no axis
    const double p0 = axis.dot(v[0]), p1 = axis.dot(v[1]), p2 = axis.dot(v[2]);
    const double r =
        h.x() * std::abs(axis.x()) + h.y() * std::abs(axis.y()) + h.z() * std::abs(axis.z());
    return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
  };
  for (int i = 0; i < 3; ++i) {
    const double lo = std::min({v[0][i], v[1][i], v[2][i]});
    const double hi = std::max({v[0][i], v[1][i], v[2][i]});
    if (lo > h[i] || hi < -h[i]) return false;
  }
  if (separated(e[0].cross(e[1]))) return false;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      if (separated(Vec3::Unit(i).cross(e[k]))) return false;
    }
  }
  return true;
}

std::optional<Contact> findContact(const World& world, const OrientedBox& box) {
  thread_local std::vector<TriangleRef> near;
  world.trianglesNear(box.W_center, box.half.norm(), near);
  const auto& V = world.vertices();
  const auto& T = world.triangles();
  for (const TriangleRef& ref : near) {
    const Tri& t = T[ref.index];
    const Vec3 a = V[t[0]].cast<double>(), b = V[t[1]].cast<double>(), c = V[t[2]].cast<double>();
    if (!boxIntersectsTriangle(box, a, b, c)) continue;
    Contact contact;
    contact.instance = ref.instance;
    contact.triangle = ref.index;
    const Mat3 Rt = box.R_W_box.transpose();
    Vec3 local = Rt * ((a + b + c) / 3.0 - box.W_center);
    local = local.cwiseMax(-box.half).cwiseMin(box.half);
    contact.W_point = box.W_center + box.R_W_box * local;
    return contact;
  }
  return std::nullopt;
}

}  // namespace vantage::sim
