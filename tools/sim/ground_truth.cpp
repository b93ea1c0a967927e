#include "tools/sim/ground_truth.h"

#include <opencv2/imgproc.hpp>

#include <unistd.h>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include "tools/sim/random.h"

namespace vantage::sim {
namespace fs = std::filesystem;
namespace {

constexpr std::uint32_t kMagic = 0x31544756;  // "VGT1"
constexpr std::uint32_t kVersion = 9;         // bump whenever the algorithm changes

// ---------------------------------------------------------------- obstacle raster

using Poly = std::vector<Vec3>;

Poly clipZ(const Poly& in, double z, bool keep_above) {
  Poly out;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Vec3& a = in[i];
    const Vec3& b = in[(i + 1) % in.size()];
    const bool ia = keep_above ? a.z() >= z : a.z() <= z;
    const bool ib = keep_above ? b.z() >= z : b.z() <= z;
    if (ia) out.push_back(a);
    if (ia != ib) {
      const double s = (z - a.z()) / (b.z() - a.z());
      out.push_back(a + s * (b - a));
    }
  }
  return out;
}

// Separating-axis test of a convex 2D polygon against the square [x0, x1] × [y0, y1].
bool polyOverlapsCell(const std::vector<Vec2>& p, double x0, double y0, double x1, double y1) {
  double lo = 1e300, hi = -1e300;
  for (const Vec2& v : p) {
    lo = std::min(lo, v.x());
    hi = std::max(hi, v.x());
  }
  if (lo > x1 || hi < x0) return false;
  lo = 1e300;
  hi = -1e300;
  for (const Vec2& v : p) {
    lo = std::min(lo, v.y());
    hi = std::max(hi, v.y());
  }
  if (lo > y1 || hi < y0) return false;
  const std::array<Vec2, 4> sq = {Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)};
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2 e = p[(i + 1) % p.size()] - p[i];
    const Vec2 n(-e.y(), e.x());
    if (n.squaredNorm() < 1e-20) continue;
    double plo = 1e300, phi = -1e300, slo = 1e300, shi = -1e300;
    for (const Vec2& v : p) {
      plo = std::min(plo, n.dot(v));
      phi = std::max(phi, n.dot(v));
    }
    for (const Vec2& v : sq) {
      slo = std::min(slo, n.dot(v));
      shi = std::max(shi, n.dot(v));
    }
    if (plo > shi || phi < slo) return false;
  }
  return true;
}

struct FloorGrid {
  double res, ox, oy;
  int cols, rows;
};

FloorGrid floorGridOf(const World& w, double res) {
  const Aabb3& b = w.bounds();
  FloorGrid g;
  g.res = res;
  g.ox = b.min.x();
  g.oy = b.min.y();
  g.cols = std::max(1, static_cast<int>(std::ceil((b.max.x() - b.min.x()) / res)));
  g.rows = std::max(1, static_cast<int>(std::ceil((b.max.y() - b.min.y()) / res)));
  return g;
}

// Cells whose column [clearance, height] meets any triangle.
cv::Mat obstacleRaster(const World& w, const FloorGrid& g, double z0, double z1) {
  cv::Mat blocked = cv::Mat::zeros(g.rows, g.cols, CV_8U);
  const auto& V = w.vertices();
  std::vector<Vec2> p2;
  for (const Tri& t : w.triangles()) {
    Poly p = {V[t[0]].cast<double>(), V[t[1]].cast<double>(), V[t[2]].cast<double>()};
    p = clipZ(p, z0, true);
    if (p.empty()) continue;
    p = clipZ(p, z1, false);
    if (p.empty()) continue;
    p2.clear();
    double xl = 1e300, xh = -1e300, yl = 1e300, yh = -1e300;
    for (const Vec3& v : p) {
      p2.emplace_back(v.x(), v.y());
      xl = std::min(xl, v.x());
      xh = std::max(xh, v.x());
      yl = std::min(yl, v.y());
      yh = std::max(yh, v.y());
    }
    const int c0 = std::max(0, static_cast<int>(std::floor((xl - g.ox) / g.res)));
    const int c1 = std::min(g.cols - 1, static_cast<int>(std::floor((xh - g.ox) / g.res)));
    const int r0 = std::max(0, static_cast<int>(std::floor((yl - g.oy) / g.res)));
    const int r1 = std::min(g.rows - 1, static_cast<int>(std::floor((yh - g.oy) / g.res)));
    for (int r = r0; r <= r1; ++r) {
      std::uint8_t* row = blocked.ptr<std::uint8_t>(r);
      for (int c = c0; c <= c1; ++c) {
        if (row[c]) continue;
        const double x0 = g.ox + c * g.res, y0 = g.oy + r * g.res;
        if (polyOverlapsCell(p2, x0, y0, x0 + g.res, y0 + g.res)) row[c] = 255;
      }
    }
  }
  return blocked;
}

// ---------------------------------------------------------------- voxel traversal

void traverse(const Vec3& o, const Vec3& d, double start, double length, double res,
              VoxelSet& seen) {
  if (start >= length) return;
  Vec3 p = (o + start * d) / res;
  length -= start;
  Vec3i k(static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y())),
          static_cast<int>(std::floor(p.z())));
  int step[3];
  double t_max[3], t_delta[3];
  for (int i = 0; i < 3; ++i) {
    if (d[i] > 0) {
      step[i] = 1;
      t_max[i] = (k[i] + 1 - p[i]) * res / d[i];
      t_delta[i] = res / d[i];
    } else if (d[i] < 0) {
      step[i] = -1;
      t_max[i] = (k[i] - p[i]) * res / d[i];
      t_delta[i] = -res / d[i];
    } else {
      step[i] = 0;
      t_max[i] = 1e300;
      t_delta[i] = 1e300;
    }
  }
  for (int guard = 0; guard < 100000; ++guard) {
    seen.insert(k);
    const int a =
        t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    if (t_max[a] > length) break;
    k[a] += step[a];
    t_max[a] += t_delta[a];
  }
}

Vec3i keyOf(const Vec3& p, double res) {
  return Vec3i(static_cast<int>(std::floor(p.x() / res)), static_cast<int>(std::floor(p.y() / res)),
               static_cast<int>(std::floor(p.z() / res)));
}

// ---------------------------------------------------------------- surface sampling

struct Samples {
  std::vector<Vec3f> points, normals;
};

// Uniform samples on the triangles of the instances selected by `take`, at `density` per m²
// (stochastic rounding per triangle, keyed by the triangle index: deterministic).
template <class Take>
void sampleSurfaces(const World& w, double density, Take&& take,
                    std::vector<Samples>& per_instance) {
  const auto& V = w.vertices();
  const auto& T = w.triangles();
  const auto& I = w.triangleInstances();
  for (std::size_t i = 0; i < T.size(); ++i) {
    const int inst = I[i];
    if (!take(inst)) continue;
    const Vec3 a = V[T[i][0]].cast<double>(), b = V[T[i][1]].cast<double>(),
               c = V[T[i][2]].cast<double>();
    const Vec3 cr = (b - a).cross(c - a);
    const double area = 0.5 * cr.norm();
    if (area <= 0) continue;
    const Vec3f n = cr.normalized().cast<float>();
    const double expect = area * density;
    std::uint64_t h = hashKeys(0x5A4D, i);
    int count = static_cast<int>(expect);
    if (uniform01(h) < expect - count) ++count;
    Samples& s = per_instance[inst - 1];
    for (int k = 0; k < count; ++k) {
      h = mix64(h);
      double u = uniform01(h);
      h = mix64(h);
      double v = uniform01(h);
      if (u + v > 1) {
        u = 1 - u;
        v = 1 - v;
      }
      s.points.push_back((a + u * (b - a) + v * (c - a)).cast<float>());
      s.normals.push_back(n);
    }
  }
}

void restrictToObservable(const VoxelSet& obs, double res, std::vector<Vec3f>& pts,
                          std::vector<Vec3f>& nrm) {
  std::size_t j = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!obs.contains(keyOf(pts[i].cast<double>(), res))) continue;
    pts[j] = pts[i];
    nrm[j] = nrm[i];
    ++j;
  }
  pts.resize(j);
  nrm.resize(j);
}

// ---------------------------------------------------------------- binary I/O

template <class T>
void put(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void putVec(std::ostream& o, const std::vector<T>& v) {
  put<std::uint64_t>(o, v.size());
  o.write(reinterpret_cast<const char*>(v.data()),
          static_cast<std::streamsize>(v.size() * sizeof(T)));
}
void putStr(std::ostream& o, const std::string& s) {
  put<std::uint64_t>(o, s.size());
  o.write(s.data(), static_cast<std::streamsize>(s.size()));
}
template <class T>
bool get(std::istream& in, T& v) {
  return static_cast<bool>(in.read(reinterpret_cast<char*>(&v), sizeof(T)));
}
template <class T>
bool getVec(std::istream& in, std::vector<T>& v) {
  std::uint64_t n = 0;
  if (!get(in, n) || n > (1ull << 34)) return false;
  v.resize(n);
  return static_cast<bool>(
      in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T))));
}
bool getStr(std::istream& in, std::string& s) {
  std::uint64_t n = 0;
  if (!get(in, n) || n > (1u << 20)) return false;
  s.resize(n);
  return static_cast<bool>(in.read(s.data(), static_cast<std::streamsize>(n)));
}
void putBox(std::ostream& o, const Aabb3& b) {
  put(o, b.min);
  put(o, b.max);
}
bool getBox(std::istream& in, Aabb3& b) { return get(in, b.min) && get(in, b.max); }
void putSet(std::ostream& o, const VoxelSet& s) {
  put(o, s.minKey());
  put(o, s.dims());
  putVec(o, s.words());
}
bool getSet(std::istream& in, VoxelSet& s) {
  Vec3i mk, dims;
  if (!get(in, mk) || !get(in, dims)) return false;
  if ((dims.array() < 0).any() || static_cast<double>(dims.x()) * dims.y() * dims.z() > 1e11)
    return false;
  s = VoxelSet(mk, dims);
  std::vector<std::uint64_t> w;
  if (!getVec(in, w) || w.size() != s.words().size()) return false;
  s.words() = std::move(w);
  return true;
}

// ---------------------------------------------------------------- detection helpers

// The object's box as seen from a point outside its footprint: world azimuths relative to the
// direction of its centre, and elevations — exact bounds for an upright box.
struct AngularBox {
  double az_centre = 0, az_lo = 0, az_hi = 0;  // az_centre + [az_lo, az_hi]
  double el_lo = 0, el_hi = 0;
};

AngularBox angularBox(const Aabb3& box, const Vec3& o) {
  AngularBox a;
  const Vec3 c = box.center();
  a.az_centre = std::atan2(c.y() - o.y(), c.x() - o.x());
  a.az_lo = 1e9;
  a.az_hi = -1e9;
  double d_max = 0;
  for (int i = 0; i < 4; ++i) {
    const double x = (i & 1) ? box.max.x() : box.min.x(), y = (i & 2) ? box.max.y() : box.min.y();
    double rel = std::atan2(y - o.y(), x - o.x()) - a.az_centre;
    rel = std::remainder(rel, 2.0 * kPi);
    a.az_lo = std::min(a.az_lo, rel);
    a.az_hi = std::max(a.az_hi, rel);
    d_max = std::max(d_max, std::hypot(x - o.x(), y - o.y()));
  }
  const double dx = std::max({box.min.x() - o.x(), 0.0, o.x() - box.max.x()});
  const double dy = std::max({box.min.y() - o.y(), 0.0, o.y() - box.max.y()});
  const double d_min = std::max(1e-6, std::hypot(dx, dy));
  const double top = box.max.z() - o.z(), bottom = box.min.z() - o.z();
  a.el_hi = std::atan2(top, top > 0 ? d_min : d_max);
  a.el_lo = std::atan2(bottom, bottom < 0 ? d_min : d_max);
  return a;
}

// Counts the rays (origin o, world directions from `dir(k)`, k < n) that hit instance `id` first
// within [t_near, t_far], stopping once `need` have.
template <class Dir>
int countHits(const World& world, const Vec3& o, int n, Dir&& dir, float t_near, float t_far,
              int id, int need) {
  Vec3f orig[16], d[16];
  float t[16];
  int inst[16];
  int hits = 0;
  for (int k0 = 0; k0 < n && hits < need; k0 += 16) {
    const int cnt = std::min(16, n - k0);
    for (int i = 0; i < cnt; ++i) {
      orig[i] = o.cast<float>();
      d[i] = dir(k0 + i).template cast<float>();
      t[i] = 0.0f;
    }
    world.intersect16(orig, d, t_near, t_far, cnt, t, inst, nullptr, true);
    for (int i = 0; i < cnt; ++i) hits += (t[i] >= 0 && inst[i] == id) ? 1 : 0;
  }
  return hits;
}

}  // namespace

// ---------------------------------------------------------------- what a detection needs

int panoramaPixels(const World& world, const PanoramaModel& pm, const Vec3& C, double yaw, int id,
                   double max_range, int need) {
  const AngularBox a = angularBox(world.instance(id).W_box, C);
  const int W = pm.width, H = pm.height;
  // Column x looks along camera azimuth π − 2π (x + ½) / W.
  auto colOf = [&](double az_world) { return W * (kPi - (az_world - yaw)) / (2.0 * kPi) - 0.5; };
  const int x0 = static_cast<int>(std::floor(colOf(a.az_centre + a.az_hi)));
  const int x1 = static_cast<int>(std::ceil(colOf(a.az_centre + a.az_lo)));
  auto rowOf = [&](double el) {
    const double t = -std::tan(el);
    return pm.fy() * (pm.cylindrical() ? t : std::atan(t)) + pm.y0() - 0.5;
  };
  const int y0 = std::max(0, static_cast<int>(std::floor(rowOf(a.el_hi))));
  const int y1 = std::min(H - 1, static_cast<int>(std::ceil(rowOf(a.el_lo))));
  if (y1 < y0) return 0;
  const int cols = std::min(W, x1 - x0 + 1), rows = y1 - y0 + 1;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  return countHits(
      world, C, cols * rows,
      [&](int k) {
        const int x = ((x0 + k % cols) % W + W) % W, y = y0 + k / cols;
        return Vec3(R * pm.ray(x + 0.5, y + 0.5));
      },
      0.0f, static_cast<float>(max_range), id, need);
}

int fusableReturns(const World& world, const Vec3& S, const Vec3& C,
                   const std::vector<double>& altitudes_rad, int columns, int id, double ground_z,
                   double min_range, double max_range, int need) {
  const Aabb3& box = world.instance(id).W_box;
  Aabb3 above = box;
  above.min.z() = std::max(box.min.z(), ground_z);
  if (above.min.z() >= above.max.z()) return 0;
  const AngularBox a = angularBox(above, S);
  std::vector<double> beams;
  for (double el : altitudes_rad) {
    if (el >= a.el_lo && el <= a.el_hi) beams.push_back(el);
  }
  const double step = 2.0 * kPi / columns;
  const int j0 = static_cast<int>(std::ceil((a.az_centre + a.az_lo) / step));
  const int j1 = static_cast<int>(std::floor((a.az_centre + a.az_hi) / step));
  const int nb = static_cast<int>(beams.size()), nj = std::max(0, j1 - j0 + 1);
  auto dir = [&](int k) {
    const double az = (j0 + k / nb) * step, el = beams[static_cast<std::size_t>(k % nb)];
    return Vec3f(static_cast<float>(std::cos(el) * std::cos(az)),
                 static_cast<float>(std::cos(el) * std::sin(az)), static_cast<float>(std::sin(el)));
  };
  const Vec3f s = S.cast<float>(), cam = C.cast<float>();
  Vec3f orig[16], d[16];
  float t[16];
  int inst[16];
  int hits = 0;
  for (int k0 = 0; k0 < nb * nj && hits < need; k0 += 16) {
    const int cnt = std::min(16, nb * nj - k0);
    for (int i = 0; i < cnt; ++i) {
      orig[i] = s;
      d[i] = dir(k0 + i);
      t[i] = 0.0f;
    }
    world.intersect16(orig, d, static_cast<float>(min_range), static_cast<float>(max_range), cnt, t,
                      inst, nullptr, true);
    for (int i = 0; i < cnt && hits < need; ++i) {
      if (t[i] < 0 || inst[i] != id) continue;
      const Vec3f q = s + d[i] * t[i];
      if (q.z() < ground_z) continue;
      const Vec3f dv = q - cam;
      const float dist = dv.norm();
      RayHit hit;
      hits += world.intersect(cam, dv / dist, 0.0f, dist + 0.02f, &hit) && hit.instance == id;
    }
  }
  return hits;
}

// ---------------------------------------------------------------- VoxelSet

VoxelSet::VoxelSet(const Vec3i& min_key, const Vec3i& dims) : min_key_(min_key), dims_(dims) {
  const std::size_t n = static_cast<std::size_t>(dims.x()) * dims.y() * dims.z();
  bits_.assign((n + 63) / 64, 0);
}

bool VoxelSet::contains(const Vec3i& key) const {
  const std::int64_t i = index(key);
  return i >= 0 && ((bits_[i >> 6] >> (i & 63)) & 1u);
}

void VoxelSet::insert(const Vec3i& key) {
  const std::int64_t i = index(key);
  if (i >= 0) bits_[i >> 6] |= (1ull << (i & 63));
}

std::size_t VoxelSet::size() const {
  std::size_t n = 0;
  for (std::uint64_t w : bits_) n += static_cast<std::size_t>(__builtin_popcountll(w));
  return n;
}

void VoxelSet::merge(const VoxelSet& o) {
  for (std::size_t i = 0; i < bits_.size() && i < o.bits_.size(); ++i) bits_[i] |= o.bits_[i];
}

// ---------------------------------------------------------------- GroundTruth

bool GroundTruth::isReachable(double x, double y) const {
  const int c = static_cast<int>(std::floor((x - floor_origin_x) / floor_resolution_m));
  const int r = static_cast<int>(std::floor((y - floor_origin_y) / floor_resolution_m));
  if (c < 0 || r < 0 || c >= floor_cols || r >= floor_rows) return false;
  return reachable[static_cast<std::size_t>(r) * floor_cols + c] != 0;
}

std::size_t GroundTruth::reachableCells() const {
  return static_cast<std::size_t>(
      std::count_if(reachable.begin(), reachable.end(), [](std::uint8_t v) { return v != 0; }));
}

int GroundTruth::expectedSectors() const {
  int n = 0;
  for (const auto& o : objects) {
    for (auto e : o.sector_expected) n += e ? 1 : 0;
  }
  return n;
}

ReachableFloor computeReachableFloor(const World& world, const GroundTruthSettings& s) {
  const GroundTruthConfig& c = s.config;
  const FloorGrid g = floorGridOf(world, c.floor_resolution_m);
  ReachableFloor out;
  out.resolution_m = g.res;
  out.origin_x = g.ox;
  out.origin_y = g.oy;
  out.cols = g.cols;
  out.rows = g.rows;
  out.reachable.assign(static_cast<std::size_t>(g.cols) * g.rows, 0);
  cv::Mat blocked = obstacleRaster(world, g, s.ground_clearance_m, s.body_height_m);
  // Outside the bounds counts as blocked: pad the border.
  blocked.row(0).setTo(255);
  blocked.row(g.rows - 1).setTo(255);
  blocked.col(0).setTo(255);
  blocked.col(g.cols - 1).setTo(255);
  const int K = std::max(1, c.headings);
  const double hl = 0.5 * s.body_length_m + c.safe_distance_m + 0.5 * g.res;
  const double hw = 0.5 * s.body_width_m + c.safe_distance_m + 0.5 * g.res;
  const int kr = static_cast<int>(std::ceil(std::hypot(hl, hw) / g.res));
  std::vector<cv::Mat> free_k(K);
  std::vector<std::array<int, 2>> move(K);
  for (int k = 0; k < K; ++k) {
    const double a = kPi * k / K;
    cv::Mat kernel = cv::Mat::zeros(2 * kr + 1, 2 * kr + 1, CV_8U);
    for (int i = -kr; i <= kr; ++i) {
      for (int j = -kr; j <= kr; ++j) {
        const double x = j * g.res, y = i * g.res;
        const double bx = std::cos(a) * x + std::sin(a) * y,
                     by = -std::sin(a) * x + std::cos(a) * y;
        if (std::abs(bx) <= hl && std::abs(by) <= hw) kernel.at<std::uint8_t>(i + kr, j + kr) = 1;
      }
    }
    cv::Mat grown;
    cv::dilate(blocked, grown, kernel, cv::Point(kr, kr), 1, cv::BORDER_CONSTANT, cv::Scalar(255));
    free_k[k] = grown == 0;
    // The grid move closest to the heading (the unicycle drives along it).
    double best = -2;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        if (!dr && !dc) continue;
        const double dot = (dc * std::cos(a) + dr * std::sin(a)) / std::hypot(dc, dr);
        if (dot > best) {
          best = dot;
          move[k] = {dr, dc};
        }
      }
    }
  }
  const Pose2& st = world.start();
  const int sc = static_cast<int>(std::floor((st.x - g.ox) / g.res));
  const int sr = static_cast<int>(std::floor((st.y - g.oy) / g.res));
  if (sc < 0 || sr < 0 || sc >= g.cols || sr >= g.rows) return out;
  const std::size_t plane = static_cast<std::size_t>(g.cols) * g.rows;
  std::vector<std::uint8_t> seen(plane * K, 0);
  std::deque<std::uint32_t> queue;
  double ya = std::fmod(st.yaw, kPi);
  if (ya < 0) ya += kPi;
  const int k0 = static_cast<int>(std::lround(ya / kPi * K)) % K;
  for (int dk = 0; dk < K; ++dk) {  // the start heading, else the nearest free one
    for (int sgn : {1, -1}) {
      const int k = ((k0 + sgn * dk) % K + K) % K;
      if (out.start_free) break;
      if (free_k[k].at<std::uint8_t>(sr, sc)) {
        out.start_free = true;
        const std::size_t id = k * plane + static_cast<std::size_t>(sr) * g.cols + sc;
        seen[id] = 1;
        queue.push_back(static_cast<std::uint32_t>(id));
      }
    }
  }
  auto visit = [&](int k, int r, int cc) {
    if (r < 0 || cc < 0 || r >= g.rows || cc >= g.cols) return;
    const std::size_t id = k * plane + static_cast<std::size_t>(r) * g.cols + cc;
    if (seen[id] || !free_k[k].at<std::uint8_t>(r, cc)) return;
    seen[id] = 1;
    queue.push_back(static_cast<std::uint32_t>(id));
  };
  while (!queue.empty()) {
    const std::uint32_t id = queue.front();
    queue.pop_front();
    const int k = static_cast<int>(id / plane);
    const int r = static_cast<int>((id % plane) / g.cols), cc = static_cast<int>(id % g.cols);
    out.reachable[static_cast<std::size_t>(r) * g.cols + cc] = 1;
    visit(k, r + move[k][0], cc + move[k][1]);
    visit(k, r - move[k][0], cc - move[k][1]);
    visit((k + 1) % K, r, cc);
    visit((k + K - 1) % K, r, cc);
  }
  return out;
}

std::uint64_t groundTruthKey(const World& world, const GroundTruthSettings& s) {
  std::ostringstream o;
  o.precision(17);
  const GroundTruthConfig& c = s.config;
  o << kVersion << ' ' << world.contentHash() << ' ' << c.resolution_m << ' ' << c.effective_range_m
    << ' ' << c.safe_distance_m << ' ' << c.floor_resolution_m << ' ' << c.headings << ' '
    << c.pose_spacing_m << ' ' << c.rays_azimuth << ' ' << c.rays_elevation << ' '
    << c.sector_pose_spacing_m << ' ' << c.visibility_samples << ' ' << c.min_visible_fraction
    << ' ' << c.surface_spacing_m << ' ' << c.max_background_points << ' ' << c.sectors.count << ' '
    << c.sectors.radius_m << ' ' << c.sectors.min_radius_m << ' ' << s.body_length_m << ' '
    << s.body_width_m << ' ' << s.body_height_m << ' ' << s.ground_clearance_m << ' '
    << s.sensor_height_m << ' ' << s.camera_height_m << ' ' << s.fov_up_deg << ' ' << s.fov_down_deg
    << ' ' << c.min_lidar_points << ' ' << c.ground_height_m << ' ' << c.view_headings << ' '
    << s.camera_xy_m.x() << ' ' << s.camera_xy_m.y() << ' ' << s.lidar_xy_m.x() << ' '
    << s.lidar_xy_m.y() << ' ' << s.panorama.width << ' ' << s.panorama.height << ' '
    << s.panorama.fy() << ' ' << s.panorama.y0() << ' ' << s.panorama.vertical << ' '
    << s.camera_max_range_m << ' ' << s.min_pixels << ' ' << s.lidar_columns << ' '
    << s.lidar_min_range_m;
  for (double a : s.beam_altitudes_deg) o << ' ' << a;
  const std::string text = o.str();
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : text) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  return mix64(h);
}

GroundTruth computeGroundTruth(const World& world, const GroundTruthSettings& s) {
  const auto t_start = std::chrono::steady_clock::now();
  const GroundTruthConfig& c = s.config;
  GroundTruth gt;
  gt.key = groundTruthKey(world, s);
  gt.resolution_m = c.resolution_m;
  gt.surface_spacing_m = c.surface_spacing_m;
  // 1. Reachable floor.
  const ReachableFloor floor = computeReachableFloor(world, s);
  gt.floor_resolution_m = floor.resolution_m;
  gt.floor_origin_x = floor.origin_x;
  gt.floor_origin_y = floor.origin_y;
  gt.floor_cols = floor.cols;
  gt.floor_rows = floor.rows;
  gt.reachable = floor.reachable;
  // 2. Sensor poses: in each pose_spacing block, the reachable cell nearest the block centre.
  std::vector<Vec2> poses;
  const int block =
      std::max(1, static_cast<int>(std::lround(c.pose_spacing_m / floor.resolution_m)));
  for (int br = 0; br < floor.rows; br += block) {
    for (int bc = 0; bc < floor.cols; bc += block) {
      double best = 1e300;
      Vec2 pick;
      for (int r = br; r < std::min(br + block, floor.rows); ++r) {
        for (int cc = bc; cc < std::min(bc + block, floor.cols); ++cc) {
          if (!floor.reachable[static_cast<std::size_t>(r) * floor.cols + cc]) continue;
          const double d = std::hypot(r - br - 0.5 * block, cc - bc - 0.5 * block);
          if (d < best) {
            best = d;
            pick = Vec2(floor.origin_x + (cc + 0.5) * floor.resolution_m,
                        floor.origin_y + (r + 0.5) * floor.resolution_m);
          }
        }
      }
      if (best < 1e300) poses.push_back(pick);
    }
  }
  gt.sensor_poses = poses.size();
  auto lap = [&](const char* what) {
    if (std::getenv("VANTAGE_GT_TIMING")) {
      std::fprintf(
          stderr, "gt: %-12s %.1f s\n", what,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count());
    }
  };
  lap("floor");
  // 3. Observable voxels: rays from every sampled pose up to the effective range.
  const Aabb3& B = world.bounds();
  const Vec3i kmin = keyOf(B.min, c.resolution_m);
  const Vec3i kmax = keyOf(B.max, c.resolution_m);
  const Vec3i dims = kmax - kmin + Vec3i::Ones();
  const int n_el = c.rays_elevation, n_az = c.rays_azimuth;
  std::vector<Vec3f> el_dirs(n_el);  // (cos e, 0, sin e) pattern, rotated per azimuth below
  std::vector<float> cos_el(n_el), sin_el(n_el);
  for (int i = 0; i < n_el; ++i) {
    const double e =
        (-s.fov_down_deg + (s.fov_up_deg + s.fov_down_deg) * i / std::max(1, n_el - 1)) * kPi /
        180.0;
    cos_el[i] = static_cast<float>(std::cos(e));
    sin_el[i] = static_cast<float>(std::sin(e));
  }
  const float range = static_cast<float>(c.effective_range_m);
  auto work = [&](int part, int parts, VoxelSet& seen, VoxelSet& occ) {
    Vec3f o[16], d[16];
    float t[16];
    for (std::size_t pi = part; pi < poses.size(); pi += parts) {
      const Vec3f origin(static_cast<float>(poses[pi].x()), static_cast<float>(poses[pi].y()),
                         static_cast<float>(s.sensor_height_m));
      const double offset = std::fmod(pi * 0.6180339887, 1.0);  // vary azimuths across poses
      for (int j = 0; j < n_az; ++j) {
        const double az = 2.0 * kPi * (j + offset) / n_az;
        const float ca = static_cast<float>(std::cos(az)), sa = static_cast<float>(std::sin(az));
        for (int e0 = 0; e0 < n_el; e0 += 16) {
          const int cnt = std::min(16, n_el - e0);
          for (int i = 0; i < cnt; ++i) {
            o[i] = origin;
            d[i] = Vec3f(ca * cos_el[e0 + i], sa * cos_el[e0 + i], sin_el[e0 + i]);
            t[i] = 0;
          }
          world.intersect16(o, d, 0.0f, range, cnt, t, nullptr, nullptr, true);
          for (int i = 0; i < cnt; ++i) {
            const Vec3 od = origin.cast<double>(), dd = d[i].cast<double>();
            const double len = t[i] < 0 ? range : t[i];
            // Near the sensor the rays of one pose are far denser than the voxels: a ray of
            // the 2^L-subsampled pattern only needs to mark space from range / 2^L outwards.
            const int ei = e0 + i;
            int level = 0;
            while (level < 3 && (j % (2 << level)) == 0 && (ei % (2 << level)) == 0) ++level;
            const double from = level >= 3 ? 0.0 : range / static_cast<double>(2 << level);
            traverse(od, dd, from, len, c.resolution_m, seen);
            if (t[i] >= 0) {
              const Vec3i k = keyOf(od + dd * t[i], c.resolution_m);
              seen.insert(k);
              occ.insert(k);
            }
          }
        }
      }
    }
  };
  const int threads = 2;
  std::vector<VoxelSet> seen(threads, VoxelSet(kmin, dims)), occ(threads, VoxelSet(kmin, dims));
  {
    std::vector<std::thread> pool;
    for (int i = 1; i < threads; ++i)
      pool.emplace_back(work, i, threads, std::ref(seen[i]), std::ref(occ[i]));
    work(0, threads, seen[0], occ[0]);
    for (auto& th : pool) th.join();
  }
  for (int i = 1; i < threads; ++i) {
    seen[0].merge(seen[i]);
    occ[0].merge(occ[i]);
  }
  lap("rays");
  gt.observable = std::move(seen[0]);
  gt.observable_occupied = std::move(occ[0]);
  // 4. Surface samples of every instance (targets full density; background density scaled).
  const double density = 1.0 / (c.surface_spacing_m * c.surface_spacing_m);
  const auto& insts = world.instances();
  std::vector<Samples> samples(insts.size());
  sampleSurfaces(
      world, density, [&](int id) { return insts[id - 1].target; }, samples);
  // Estimate the observable background area on a coarse sampling, then pick the keep share.
  {
    std::vector<Samples> coarse(insts.size());
    const double coarse_density = 100.0;
    sampleSurfaces(
        world, coarse_density, [&](int id) { return !insts[id - 1].target; }, coarse);
    std::size_t kept = 0;
    for (auto& cs : coarse) {
      for (const Vec3f& p : cs.points)
        kept += gt.observable.contains(keyOf(p.cast<double>(), c.resolution_m)) ? 1 : 0;
    }
    const double expected = static_cast<double>(kept) / coarse_density * density;
    gt.background_keep_fraction =
        expected > c.max_background_points ? c.max_background_points / expected : 1.0;
    sampleSurfaces(
        world, density * gt.background_keep_fraction, [&](int id) { return !insts[id - 1].target; },
        samples);
  }
  lap("sampling");
  // 5. Targets: sectors expected from reachable poses where a valid detection can be taken.
  std::vector<double> altitudes;
  for (double deg : s.beam_altitudes_deg) altitudes.push_back(deg * kPi / 180.0);
  if (altitudes.empty()) {
    for (int b = 0; b < 128; ++b) {
      altitudes.push_back((-s.fov_down_deg + (s.fov_up_deg + s.fov_down_deg) * b / 127.0) * kPi /
                          180.0);
    }
  }
  const int M = c.sectors.count;
  const int step =
      std::max(1, static_cast<int>(std::lround(c.sector_pose_spacing_m / floor.resolution_m)));
  for (int id : world.targets()) {
    const Instance& inst = insts[id - 1];
    GroundTruthObject obj;
    obj.instance = id;
    obj.name = inst.name;
    obj.label = inst.label;
    obj.W_box = inst.W_box;
    obj.sector_expected.assign(M, 0);
    obj.sector_witness.assign(M, Vec2::Constant(std::numeric_limits<double>::quiet_NaN()));
    obj.sector_witness_seen.assign(M, 0);
    obj.sector_witness_pixels.assign(M, 0);
    obj.sector_witness_returns.assign(M, 0);
    Samples& smp = samples[id - 1];
    std::vector<Vec3f> probe;
    const std::size_t n = smp.points.size();
    const std::size_t want =
        std::min<std::size_t>(n, static_cast<std::size_t>(c.visibility_samples));
    for (std::size_t i = 0; i < want; ++i) probe.push_back(smp.points[i * n / want]);
    const int need = std::max(3, static_cast<int>(std::ceil(c.min_visible_fraction * want)));
    obj.sector_samples = static_cast<int>(probe.size());
    // Candidate poses per sector.
    std::vector<std::vector<Vec2>> cand(M);
    const Aabb3 area = inst.W_box.inflated(c.sectors.radius_m);
    const int c0 =
        std::max(0, static_cast<int>((area.min.x() - floor.origin_x) / floor.resolution_m));
    const int c1 = std::min(floor.cols - 1,
                            static_cast<int>((area.max.x() - floor.origin_x) / floor.resolution_m));
    const int r0 =
        std::max(0, static_cast<int>((area.min.y() - floor.origin_y) / floor.resolution_m));
    const int r1 = std::min(floor.rows - 1,
                            static_cast<int>((area.max.y() - floor.origin_y) / floor.resolution_m));
    for (int r = r0; r <= r1; r += step) {
      for (int cc = c0; cc <= c1; cc += step) {
        if (!floor.reachable[static_cast<std::size_t>(r) * floor.cols + cc]) continue;
        const Vec2 p(floor.origin_x + (cc + 0.5) * floor.resolution_m,
                     floor.origin_y + (r + 0.5) * floor.resolution_m);
        const int m = observationSector(inst.W_box, p, c.sectors);
        if (m >= 0) cand[m].push_back(p);
      }
    }
    // The camera's and the LiDAR's places on a body at p with heading yaw.
    const Vec3 centre = inst.W_box.center();
    auto mountAt = [&](const Vec2& p, double yaw, const Vec2& xy, double z) {
      const Vec2 w = p + Eigen::Rotation2Dd(yaw) * xy;
      return Vec3(w.x(), w.y(), z);
    };
    // Whether a body at p with heading yaw can take a valid detection, and if so, the witness.
    auto detects = [&](int m, const Vec2& p, double yaw) {
      const Vec3 C = mountAt(p, yaw, s.camera_xy_m, s.camera_height_m);
      const Vec3 S = mountAt(p, yaw, s.lidar_xy_m, s.sensor_height_m);
      const Vec3f cam = C.cast<float>();
      auto sees = [&](std::size_t i) {
        const Vec3f dv = probe[i] - cam;
        const float dist = dv.norm();
        RayHit hit;
        return world.intersect(cam, dv / dist, 0.0f, dist + 0.05f, &hit) && hit.instance == id;
      };
      int seen_n = 0;
      std::size_t i = 0;
      for (; i < probe.size() && seen_n < need; ++i) seen_n += sees(i) ? 1 : 0;
      if (seen_n < need) return false;
      const double cam_range = s.camera_max_range_m, lidar_range = c.effective_range_m;
      if (panoramaPixels(world, s.panorama, C, yaw, id, cam_range, s.min_pixels) < s.min_pixels ||
          fusableReturns(world, S, C, altitudes, s.lidar_columns, id, c.ground_height_m,
                         s.lidar_min_range_m, lidar_range,
                         c.min_lidar_points) < c.min_lidar_points) {
        return false;
      }
      for (; i < probe.size(); ++i) seen_n += sees(i) ? 1 : 0;
      // The witness's whole counts (kept as 16 bits: saturated at 65535).
      const int all = std::numeric_limits<std::uint16_t>::max();
      auto u16 = [&](int v) { return static_cast<std::uint16_t>(std::min(v, all)); };
      obj.sector_expected[m] = 1;
      obj.sector_witness[m] = p;
      obj.sector_witness_seen[m] = u16(seen_n);
      obj.sector_witness_pixels[m] =
          u16(panoramaPixels(world, s.panorama, C, yaw, id, cam_range, all));
      obj.sector_witness_returns[m] =
          u16(fusableReturns(world, S, C, altitudes, s.lidar_columns, id, c.ground_height_m,
                             s.lidar_min_range_m, lidar_range, all));
      return true;
    };
    // Headings: facing the object first, then evenly around (the reachable floor holds some
    // heading at each place, and the mounts stand off the body's centre).
    const int headings = std::max(1, c.view_headings);
    for (int m = 0; m < M; ++m) {
      bool found = false;
      for (std::size_t k = 0; k < cand[m].size() && !found; ++k) {
        const Vec2& p = cand[m][k];
        const double facing = std::atan2(centre.y() - p.y(), centre.x() - p.x());
        for (int h = 0; h < headings && !found; ++h) {
          found = detects(m, p, facing + 2.0 * kPi * h / headings);
        }
      }
    }
    obj.points = std::move(smp.points);
    obj.normals = std::move(smp.normals);
    restrictToObservable(gt.observable, c.resolution_m, obj.points, obj.normals);
    gt.objects.push_back(std::move(obj));
  }
  lap("sectors");
  for (std::size_t i = 0; i < insts.size(); ++i) {
    if (insts[i].target) continue;
    Samples& smp = samples[i];
    restrictToObservable(gt.observable, c.resolution_m, smp.points, smp.normals);
    gt.background_points.insert(gt.background_points.end(), smp.points.begin(), smp.points.end());
    gt.background_normals.insert(gt.background_normals.end(), smp.normals.begin(),
                                 smp.normals.end());
  }
  // Stochastic rounding can overshoot the cap a little: thin out uniformly to meet it.
  const std::size_t cap = static_cast<std::size_t>(c.max_background_points);
  if (gt.background_points.size() > cap) {
    const std::size_t n = gt.background_points.size();
    std::vector<Vec3f> p, nn;
    p.reserve(cap);
    nn.reserve(cap);
    for (std::size_t i = 0; i < cap; ++i) {
      const std::size_t k = i * n / cap;
      p.push_back(gt.background_points[k]);
      nn.push_back(gt.background_normals[k]);
    }
    gt.background_keep_fraction *= static_cast<double>(cap) / n;
    gt.background_points = std::move(p);
    gt.background_normals = std::move(nn);
  }
  gt.compute_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return gt;
}

// ---------------------------------------------------------------- cache

std::string defaultCacheDir() {
  if (const char* d = std::getenv("VANTAGE_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
    return (fs::path(x) / "vantage").string();
  if (const char* h = std::getenv("HOME"); h && *h)
    return (fs::path(h) / ".cache" / "vantage").string();
  return (fs::temp_directory_path() / "vantage-cache").string();
}

void saveGroundTruth(const GroundTruth& gt, const std::string& path) {
  const fs::path final_path(path);
  if (final_path.has_parent_path()) fs::create_directories(final_path.parent_path());
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
    if (!o) throw std::runtime_error("cannot write " + tmp);
    put(o, kMagic);
    put(o, kVersion);
    put(o, gt.key);
    put(o, gt.resolution_m);
    putSet(o, gt.observable);
    putSet(o, gt.observable_occupied);
    put(o, gt.floor_resolution_m);
    put(o, gt.floor_origin_x);
    put(o, gt.floor_origin_y);
    put(o, gt.floor_cols);
    put(o, gt.floor_rows);
    putVec(o, gt.reachable);
    put<std::uint64_t>(o, gt.objects.size());
    for (const auto& ob : gt.objects) {
      put(o, ob.instance);
      putStr(o, ob.name);
      putStr(o, ob.label);
      putBox(o, ob.W_box);
      putVec(o, ob.sector_expected);
      putVec(o, ob.sector_witness);
      putVec(o, ob.sector_witness_seen);
      putVec(o, ob.sector_witness_pixels);
      putVec(o, ob.sector_witness_returns);
      put(o, ob.sector_samples);
      putVec(o, ob.points);
      putVec(o, ob.normals);
    }
    putVec(o, gt.background_points);
    putVec(o, gt.background_normals);
    put(o, gt.background_keep_fraction);
    put(o, gt.surface_spacing_m);
    put<std::uint64_t>(o, gt.sensor_poses);
    put(o, gt.compute_seconds);
    put(o, kMagic);  // trailer: a truncated file fails to load
    o.flush();
    if (!o) throw std::runtime_error("cannot write " + tmp);
  }
  fs::rename(tmp, final_path);
}

bool loadGroundTruth(const std::string& path, std::uint64_t expected_key, GroundTruth& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::uint32_t magic = 0, version = 0;
  GroundTruth gt;
  if (!get(in, magic) || magic != kMagic || !get(in, version) || version != kVersion) return false;
  if (!get(in, gt.key) || gt.key != expected_key) return false;
  if (!get(in, gt.resolution_m) || !getSet(in, gt.observable) ||
      !getSet(in, gt.observable_occupied))
    return false;
  if (!get(in, gt.floor_resolution_m) || !get(in, gt.floor_origin_x) ||
      !get(in, gt.floor_origin_y) || !get(in, gt.floor_cols) || !get(in, gt.floor_rows) ||
      !getVec(in, gt.reachable)) {
    return false;
  }
  std::uint64_t n = 0;
  if (!get(in, n) || n > 100000) return false;
  gt.objects.resize(n);
  for (auto& ob : gt.objects) {
    if (!get(in, ob.instance) || !getStr(in, ob.name) || !getStr(in, ob.label) ||
        !getBox(in, ob.W_box) || !getVec(in, ob.sector_expected) ||
        !getVec(in, ob.sector_witness) || !getVec(in, ob.sector_witness_seen) ||
        !getVec(in, ob.sector_witness_pixels) || !getVec(in, ob.sector_witness_returns) ||
        !get(in, ob.sector_samples) || !getVec(in, ob.points) || !getVec(in, ob.normals)) {
      return false;
    }
  }
  std::uint64_t poses = 0;
  if (!getVec(in, gt.background_points) || !getVec(in, gt.background_normals) ||
      !get(in, gt.background_keep_fraction) || !get(in, gt.surface_spacing_m) || !get(in, poses) ||
      !get(in, gt.compute_seconds) || !get(in, magic) || magic != kMagic) {
    return false;
  }
  gt.sensor_poses = poses;
  gt.from_cache = true;
  out = std::move(gt);
  return true;
}

GroundTruth loadOrComputeGroundTruth(const World& world, const GroundTruthSettings& s,
                                     const std::string& scene_name, const std::string& cache_dir) {
  const std::uint64_t key = groundTruthKey(world, s);
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(key));
  const std::string dir = cache_dir.empty() ? defaultCacheDir() : cache_dir;
  const std::string path = (fs::path(dir) / ("gt_" + scene_name + "_" + hex + ".bin")).string();
  GroundTruth gt;
  if (loadGroundTruth(path, key, gt)) return gt;
  gt = computeGroundTruth(world, s);
  try {
    saveGroundTruth(gt, path);
  } catch (const std::exception& e) {
    // A read-only cache folder costs time, not correctness.
    std::fprintf(stderr, "vantage-sim: warning: ground truth not cached: %s\n", e.what());
  }
  return gt;
}

}  // namespace vantage::sim
