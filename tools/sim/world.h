// The simulated world: one triangle soup in an Embree 3 scene, every triangle tagged with the
// instance (object) it belongs to; each instance has a name, a semantic label and a box.
// Sensors ray-cast it, the robot collides with it, ground truth samples it.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/aabb.h"
#include "core/geometry/types.h"
#include "tools/sim/mesh.h"

namespace vantage::sim {

// Instance ids start at 1; 0 means "nothing" (a ray that hit no geometry).
constexpr int kNoInstance = 0;

struct Instance {
  int id = kNoInstance;
  std::string name;     // e.g. "chair_03", "wall"
  std::string label;    // semantic label, e.g. "chair", "wall", "floor"
  bool target = false;  // a target object of the mission (its label is in the target set)
  Aabb3 W_box;          // box of its triangles
  std::size_t triangle_count = 0;
};

struct RayHit {
  float t = 0.0f;  // distance along the (unit) direction
  int instance = kNoInstance;
  std::uint32_t triangle = 0;
  Vec3f W_normal = Vec3f::Zero();  // unit geometric normal of the hit triangle
};

// A triangle of the world overlapping a query box (collision candidates).
struct TriangleRef {
  std::uint32_t index = 0;
  int instance = kNoInstance;
};

class World {
 public:
  World();
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // ---- building (before finalize) ----
  int addInstance(const std::string& name, const std::string& label, bool target = false);
  void addMesh(int instance, const Mesh& mesh, const Pose3& T_W_M = Pose3::Identity());
  void setBounds(const Aabb3& W_bounds) { bounds_ = W_bounds; }
  void setStart(const Pose2& start) { start_ = start; }
  // Renames the label of an instance and marks whether it is a target (label maps).
  void setLabel(int instance, const std::string& label, bool target);
  // Builds the Embree BVH and the per-instance boxes. Queries need a finalized world.
  void finalize();
  bool finalized() const { return scene_ != nullptr; }

  // ---- contents ----
  const std::vector<Vec3f>& vertices() const { return vertices_; }
  const std::vector<Tri>& triangles() const { return triangles_; }
  const std::vector<int>& triangleInstances() const { return triangle_instance_; }
  // instances()[id - 1] is instance id.
  const std::vector<Instance>& instances() const { return instances_; }
  const Instance& instance(int id) const { return instances_.at(id - 1); }
  std::vector<int> targets() const;  // ids of target instances
  const Aabb3& bounds() const { return bounds_; }
  const Pose2& start() const { return start_; }
  // A hash of the geometry, labels, bounds and start (ground-truth cache key ingredient).
  std::uint64_t contentHash() const;

  // ---- queries (finalized only; thread-safe) ----
  // Closest hit of the ray o + t d, t in [t_near, t_far]; d must be unit length.
  bool intersect(const Vec3f& o, const Vec3f& d, float t_near, float t_far, RayHit* hit) const;
  // Any hit in [t_near, t_far].
  bool occluded(const Vec3f& o, const Vec3f& d, float t_near, float t_far) const;
  // Intersects up to 16 rays at once (a packet); coherent = the rays are neighbours (camera).
  // t[i] < 0 on input masks ray i off; on output t[i] = hit distance or -1 when nothing hit.
  void intersect16(const Vec3f* o, const Vec3f* d, float t_near, float t_far, int n, float* t,
                   int* instance, Vec3f* normal, bool coherent) const;
  // Triangles whose bounding box may overlap the sphere (centre, radius) — a broad phase.
  void trianglesNear(const Vec3& W_center, double radius, std::vector<TriangleRef>& out) const;
  RTCScene scene() const { return scene_; }

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::vector<Vec3f> vertices_;
  std::vector<Tri> triangles_;
  std::vector<int> triangle_instance_;
  std::vector<Instance> instances_;
  Aabb3 bounds_;
  Pose2 start_;
};

}  // namespace vantage::sim
