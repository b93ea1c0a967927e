#include "tools/sim/world.h"

#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace vantage::sim {
namespace {

std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

void errorCallback(void*, RTCError code, const char* str) {
  // Embree errors are programming errors here (bad buffers); make them loud. The callback
  // runs inside Embree's C code, so it must not throw.
  std::fprintf(stderr, "embree error %d: %s\n", static_cast<int>(code), str ? str : "");
}

struct NearQuery {
  const World* world;
  std::vector<TriangleRef>* out;
};

bool collectNear(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<NearQuery*>(args->userPtr);
  q->out->push_back({args->primID, q->world->triangleInstances()[args->primID]});
  return false;  // the query radius stays as it is
}

}  // namespace

World::World() = default;

World::~World() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

World::World(World&& o) noexcept { *this = std::move(o); }

World& World::operator=(World&& o) noexcept {
  if (this == &o) return *this;
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
  device_ = o.device_;
  scene_ = o.scene_;
  o.device_ = nullptr;
  o.scene_ = nullptr;
  vertices_ = std::move(o.vertices_);
  triangles_ = std::move(o.triangles_);
  triangle_instance_ = std::move(o.triangle_instance_);
  instances_ = std::move(o.instances_);
  bounds_ = o.bounds_;
  start_ = o.start_;
  return *this;
}

int World::addInstance(const std::string& name, const std::string& label, bool target) {
  if (finalized()) throw std::logic_error("World::addInstance after finalize");
  Instance inst;
  inst.id = static_cast<int>(instances_.size()) + 1;
  inst.name = name;
  inst.label = label;
  inst.target = target;
  instances_.push_back(inst);
  return inst.id;
}

void World::setLabel(int instance, const std::string& label, bool target) {
  Instance& inst = instances_.at(instance - 1);
  inst.label = label;
  inst.target = target;
}

void World::addMesh(int instance, const Mesh& mesh, const Pose3& T_W_M) {
  if (finalized()) throw std::logic_error("World::addMesh after finalize");
  if (instance < 1 || instance > static_cast<int>(instances_.size())) {
    throw std::out_of_range("World::addMesh: unknown instance " + std::to_string(instance));
  }
  const auto base = static_cast<std::uint32_t>(vertices_.size());
  for (const Vec3f& v : mesh.vertices)
    vertices_.push_back((T_W_M * v.cast<double>()).cast<float>());
  const bool flip = T_W_M.linear().determinant() < 0;
  for (const Tri& t : mesh.triangles) {
    const Vec3f& a = vertices_[base + t[0]];
    const Vec3f& b = vertices_[base + t[1]];
    const Vec3f& c = vertices_[base + t[2]];
    if ((b - a).cross(c - a).squaredNorm() < 1e-20f) continue;  // degenerate: nothing to hit
    triangles_.push_back(flip ? Tri(base + t[0], base + t[2], base + t[1])
                              : Tri(base + t[0], base + t[1], base + t[2]));
    triangle_instance_.push_back(instance);
  }
}

void World::finalize() {
  if (finalized()) return;
  for (Instance& inst : instances_) {
    inst.W_box = Aabb3();
    inst.triangle_count = 0;
  }
  for (std::size_t i = 0; i < triangles_.size(); ++i) {
    Instance& inst = instances_[triangle_instance_[i] - 1];
    ++inst.triangle_count;
    for (int k = 0; k < 3; ++k) inst.W_box.extend(vertices_[triangles_[i][k]].cast<double>());
  }
  if (bounds_.empty()) {
    for (const Instance& inst : instances_) bounds_.extend(inst.W_box);
  }
  device_ = rtcNewDevice("threads=1");
  if (!device_) throw std::runtime_error("cannot create the Embree device");
  rtcSetDeviceErrorFunction(device_, errorCallback, nullptr);
  scene_ = rtcNewScene(device_);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  if (!triangles_.empty()) {
    RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertices_.size()));
    for (std::size_t i = 0; i < vertices_.size(); ++i) {
      std::memcpy(vb + 3 * i, vertices_[i].data(), 3 * sizeof(float));
    }
    auto* ib = static_cast<std::uint32_t*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(std::uint32_t), triangles_.size()));
    for (std::size_t i = 0; i < triangles_.size(); ++i) {
      std::memcpy(ib + 3 * i, triangles_[i].data(), 3 * sizeof(std::uint32_t));
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene_, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(scene_);
}

std::vector<int> World::targets() const {
  std::vector<int> out;
  for (const Instance& inst : instances_) {
    if (inst.target && inst.triangle_count > 0) out.push_back(inst.id);
  }
  return out;
}

std::uint64_t World::contentHash() const {
  std::uint64_t h = 1469598103934665603ull;
  h = fnv(h, vertices_.data(), vertices_.size() * sizeof(Vec3f));
  h = fnv(h, triangles_.data(), triangles_.size() * sizeof(Tri));
  h = fnv(h, triangle_instance_.data(), triangle_instance_.size() * sizeof(int));
  for (const Instance& inst : instances_) {
    h = fnv(h, inst.name.data(), inst.name.size());
    h = fnv(h, inst.label.data(), inst.label.size());
    const char t = inst.target ? 1 : 0;
    h = fnv(h, &t, 1);
  }
  h = fnv(h, bounds_.min.data(), 3 * sizeof(double));
  h = fnv(h, bounds_.max.data(), 3 * sizeof(double));
  h = fnv(h, &start_, sizeof(start_));
  return h;
}

bool World::intersect(const Vec3f& o, const Vec3f& d, float t_near, float t_far,
                      RayHit* hit) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = o.x();
  rh.ray.org_y = o.y();
  rh.ray.org_z = o.z();
  rh.ray.dir_x = d.x();
  rh.ray.dir_y = d.y();
  rh.ray.dir_z = d.z();
  rh.ray.tnear = t_near;
  rh.ray.tfar = t_far;
  rh.ray.time = 0;
  rh.ray.mask = 0xFFFFFFFF;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  if (hit) {
    hit->t = rh.ray.tfar;
    hit->triangle = rh.hit.primID;
    hit->instance = triangle_instance_[rh.hit.primID];
    const Tri& tri = triangles_[rh.hit.primID];
    hit->W_normal = (vertices_[tri[1]] - vertices_[tri[0]])
                        .cross(vertices_[tri[2]] - vertices_[tri[0]])
                        .normalized();
  }
  return true;
}

bool World::occluded(const Vec3f& o, const Vec3f& d, float t_near, float t_far) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r;
  r.org_x = o.x();
  r.org_y = o.y();
  r.org_z = o.z();
  r.dir_x = d.x();
  r.dir_y = d.y();
  r.dir_z = d.z();
  r.tnear = t_near;
  r.tfar = t_far;
  r.time = 0;
  r.mask = 0xFFFFFFFF;
  r.id = 0;
  r.flags = 0;
  rtcOccluded1(scene_, &ctx, &r);
  return r.tfar < 0.0f;  // Embree sets tfar = -inf on a hit
}

void World::intersect16(const Vec3f* o, const Vec3f* d, float t_near, float t_far, int n, float* t,
                        int* instance, Vec3f* normal, bool coherent) const {
  alignas(64) int valid[16];
  alignas(64) RTCRayHit16 rh;
  for (int i = 0; i < 16; ++i) {
    const bool on = i < n && t[i] >= 0.0f;
    valid[i] = on ? -1 : 0;
    const int k = on ? i : 0;
    rh.ray.org_x[i] = o[k].x();
    rh.ray.org_y[i] = o[k].y();
    rh.ray.org_z[i] = o[k].z();
    rh.ray.dir_x[i] = d[k].x();
    rh.ray.dir_y[i] = d[k].y();
    rh.ray.dir_z[i] = d[k].z();
    rh.ray.tnear[i] = t_near;
    rh.ray.tfar[i] = t_far;
    rh.ray.time[i] = 0;
    rh.ray.mask[i] = 0xFFFFFFFF;
    rh.ray.id[i] = i;
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags =
      coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  rtcIntersect16(valid, scene_, &ctx, &rh);
  for (int i = 0; i < n; ++i) {
    if (!valid[i] || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
      t[i] = -1.0f;
      if (instance) instance[i] = kNoInstance;
      continue;
    }
    t[i] = rh.ray.tfar[i];
    const std::uint32_t prim = rh.hit.primID[i];
    if (instance) instance[i] = triangle_instance_[prim];
    if (normal) {
      const Tri& tri = triangles_[prim];
      normal[i] = (vertices_[tri[1]] - vertices_[tri[0]])
                      .cross(vertices_[tri[2]] - vertices_[tri[0]])
                      .normalized();
    }
  }
}

void World::trianglesNear(const Vec3& W_center, double radius,
                          std::vector<TriangleRef>& out) const {
  out.clear();
  if (!scene_) return;
  RTCPointQuery q;
  q.x = static_cast<float>(W_center.x());
  q.y = static_cast<float>(W_center.y());
  q.z = static_cast<float>(W_center.z());
  q.radius = static_cast<float>(radius);
  q.time = 0;
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  NearQuery nq{this, &out};
  rtcPointQuery(scene_, &q, &ctx, collectNear, &nq);
}

}  // namespace vantage::sim
