#include "core/mapping/object_model.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>

namespace vantage::mapping {

namespace {

constexpr double kOccupied = 0.5;  // a voxel belongs to the object above this probability

double bayes(double p, double hit) { return p * hit / (p * hit + (1.0 - p) * (1.0 - hit)); }

bool betterKeyframe(double score, int area, const Keyframe& current) {
  constexpr double kTie = 1e-9;
  if (score > current.score + kTie) return true;
  return std::abs(score - current.score) <= kTie && area > current.mask_area_px;
}

}  // namespace

Keyframe Keyframe::from(const Measurement& z, double score) {
  Keyframe k;
  k.stamp = z.stamp;
  k.score = score;
  k.mask_area_px = z.mask_area_px;
  k.detector_score = z.detector_score;
  k.box = z.box;
  k.mask = z.mask.clone();
  k.image = z.image.clone();
  k.camera = z.camera;
  k.T_W_C = z.T_W_C;
  k.depth = z.depth;
  if (!k.mask.empty()) {
    cv::Mat ones;
    cv::compare(k.mask, 0, ones, cv::CMP_NE);  // 255 where inside
    ones.convertTo(ones, CV_8U, 1.0 / 255.0);
    cv::integral(ones, k.integral, CV_32S);
  }
  return k;
}

int Keyframe::maskPixelsNear(double u, double v, double r_px) const {
  if (integral.empty() || camera.width <= 0) return 0;
  const double W = camera.width;
  const double w = box.width;
  // The box may wrap: use the copy of u nearest to the box's span [0, w).
  double lx = u - box.x;
  double best = lx;
  double best_gap = std::numeric_limits<double>::max();
  for (double c : {lx - W, lx, lx + W}) {
    const double gap = c < 0 ? -c : (c > w ? c - w : 0.0);
    if (gap < best_gap) {
      best_gap = gap;
      best = c;
    }
  }
  lx = best;
  const double ly = v - box.y;
  const int x0 = std::max(0, static_cast<int>(std::floor(lx - r_px)));
  const int x1 = std::min(box.width - 1, static_cast<int>(std::floor(lx + r_px)));
  const int y0 = std::max(0, static_cast<int>(std::floor(ly - r_px)));
  const int y1 = std::min(box.height - 1, static_cast<int>(std::floor(ly + r_px)));
  if (x0 > x1 || y0 > y1) return 0;
  const auto I = [&](int y, int x) { return integral.at<std::int32_t>(y, x); };
  return I(y1 + 1, x1 + 1) - I(y0, x1 + 1) - I(y1 + 1, x0) + I(y0, x0);
}

ObjectModel::ObjectModel(int id, std::string label, const ObjectModelConfig& config,
                         const SectorConfig& sectors)
    : id_(id),
      label_(std::move(label)),
      config_(config),
      sectors_(sectors),
      sets_(static_cast<std::size_t>(std::max(1, sectors.count))) {}

CellKey ObjectModel::keyOf(const Vec3& W_p) const {
  const double r = config_.resolution_m;
  return CellKey(static_cast<int>(std::floor(W_p.x() / r)),
                 static_cast<int>(std::floor(W_p.y() / r)),
                 static_cast<int>(std::floor(W_p.z() / r)));
}

Vec3 ObjectModel::centerOf(const CellKey& key) const {
  return (key.cast<double>() + Vec3::Constant(0.5)) * config_.resolution_m;
}

namespace {

// Points a model may hold: finite and within a million cells of the origin (keys are int).
bool usable(const Vec3f& p, double resolution_m) {
  return p.allFinite() && p.cwiseAbs().maxCoeff() < 1e6 * resolution_m;
}

}  // namespace

// S_mask in the image (the detector's own view): IOMax of the mask's box and the box of the
// model's silhouette seen from the measurement's camera pose, times the ratio of their areas.
// It ranks a measurement by how complete a view of the model it is, like the 3D volumes of
// §IV-B, but a thin object seen edge-on (a window frame: the LiDAR sees only its nearest post,
// its box is a sliver of the model's) scores as the complete view it is. The silhouette is
// that of the model's voxel centres `W_points` (an object's outline in the image is the
// outline of all its points, hidden ones included); with none, of its box `m_box`, which
// overstates it from close by: the corners of a chair's box stand out of the chair's outline
// the more the nearer the camera is, most for a box turned askew to the world's axes. nullopt
// without a mask box, or with the camera inside the model's box: the caller falls back to the
// volumes.
std::optional<double> imageScore(const Measurement& z, const Aabb3& m_box,
                                 const std::vector<Vec3>& W_points) {
  const PanoramaModel& cam = z.camera;
  if (z.box.width <= 0 || z.box.height <= 0 || cam.width <= 0 || m_box.empty()) {
    return std::nullopt;
  }
  const Vec3 from = z.W_from();
  if (m_box.inflated(0.05).contains(from)) return std::nullopt;
  const Pose3 T_C_W = z.T_W_C.inverse();
  const double W = cam.width;
  const double cx = z.box.x + 0.5 * z.box.width;  // unwrap azimuths around the mask
  double x0 = 1e18, x1 = -1e18, y0 = 1e18, y1 = -1e18;
  bool degenerate = false;
  const auto add = [&](const Vec3& W_p) {
    const Vec3 C_p = T_C_W * W_p;
    const double rho = std::hypot(C_p.x(), C_p.y());
    if (rho < 1e-6) {
      degenerate = true;
      return;
    }
    double ix = W * (-std::atan2(C_p.y(), C_p.x()) + kPi) / (2.0 * kPi);
    while (ix - cx > 0.5 * W) ix -= W;
    while (ix - cx < -0.5 * W) ix += W;
    const double t = -C_p.z() / rho;
    const double iy = std::clamp(cam.fy() * (cam.cylindrical() ? t : std::atan(t)) + cam.y0(), 0.0,
                                 static_cast<double>(cam.height));
    x0 = std::min(x0, ix);
    x1 = std::max(x1, ix);
    y0 = std::min(y0, iy);
    y1 = std::max(y1, iy);
  };
  if (!W_points.empty()) {
    for (const Vec3& p : W_points) add(p);
  } else {
    constexpr int kN = 4;  // samples per box edge: the box's outline bulges in the panorama
    const Vec3 lo = m_box.min, ext = m_box.max - m_box.min;
    for (int i = 0; i <= kN; ++i) {
      for (int j = 0; j <= kN; ++j) {
        for (int k = 0; k <= kN; ++k) {
          if (i % kN && j % kN && k % kN) continue;  // the surface only
          add(lo + Vec3(ext.x() * i / kN, ext.y() * j / kN, ext.z() * k / kN));
        }
      }
    }
  }
  if (degenerate) return std::nullopt;
  const double a_model = (x1 - x0) * (y1 - y0);
  const double a_mask = static_cast<double>(z.box.width) * z.box.height;
  if (a_model <= 0.0) return std::nullopt;
  const double ix0 = std::max(x0, static_cast<double>(z.box.x));
  const double ix1 = std::min(x1, static_cast<double>(z.box.x + z.box.width));
  const double iy0 = std::max(y0, static_cast<double>(z.box.y));
  const double iy1 = std::min(y1, static_cast<double>(z.box.y + z.box.height));
  const double inter = std::max(0.0, ix1 - ix0) * std::max(0.0, iy1 - iy0);
  const double io_max = inter / std::max(a_mask, a_model);
  return std::min(1.0, io_max * a_mask / a_model);
}

Aabb3 voxelBoxOf(const std::vector<Vec3f>& W_points, double resolution_m) {
  Aabb3 b;
  const auto key = [&](const Vec3f& p) {
    return CellKey(static_cast<int>(std::floor(p.x() / resolution_m)),
                   static_cast<int>(std::floor(p.y() / resolution_m)),
                   static_cast<int>(std::floor(p.z() / resolution_m)));
  };
  bool any = false;
  CellKey lo = CellKey::Zero(), hi = CellKey::Zero();
  for (const Vec3f& p : W_points) {
    if (!usable(p, resolution_m)) continue;
    const CellKey k = key(p);
    lo = any ? lo.cwiseMin(k) : k;
    hi = any ? hi.cwiseMax(k) : k;
    any = true;
  }
  if (!any) return b;
  return Aabb3::fromMinMax(lo.cast<double>() * resolution_m,
                           (hi + CellKey::Ones()).cast<double>() * resolution_m);
}

Aabb3 ObjectModel::voxelBox(const std::vector<Vec3f>& W_points) const {
  return voxelBoxOf(W_points, config_.resolution_m);
}

float ObjectModel::clampP(double p) const {
  return static_cast<float>(std::clamp(p, config_.p_min, config_.p_max));
}

float ObjectModel::probability(const CellKey& key) const {
  const auto it = voxels_.find(key);
  return it == voxels_.end() ? 0.0f : it->second;
}

void ObjectModel::setProbability(const CellKey& key, float p) { voxels_[key] = clampP(p); }

bool ObjectModel::keyframeKept(int sector) const {
  if (sector < 0 || sector >= static_cast<int>(sets_.size())) return false;
  const ObservationSet& s = sets_[sector];
  return s.keyframe.has_value() && s.truePositive() > config_.t_p;
}

const Keyframe* ObjectModel::keyframe(int sector) const {
  if (sector < 0 || sector >= static_cast<int>(sets_.size())) return nullptr;
  const auto& k = sets_[sector].keyframe;
  return k ? &*k : nullptr;
}

int ObjectModel::validObservations() const {
  int n = 0;
  for (const auto& s : sets_) n += s.valid;
  return n;
}

Aabb3 ObjectModel::box() const {
  bool any = false;
  CellKey lo = CellKey::Zero(), hi = CellKey::Zero();
  for (const auto& [key, p] : voxels_) {
    if (p <= kOccupied) continue;
    lo = any ? lo.cwiseMin(key) : key;
    hi = any ? hi.cwiseMax(key) : key;
    any = true;
  }
  if (!any) return Aabb3{};
  const double r = config_.resolution_m;
  return Aabb3::fromMinMax(lo.cast<double>() * r, (hi + CellKey::Ones()).cast<double>() * r);
}

Vec3 ObjectModel::centerOfMass() const {
  // Mass = log-odds evidence: a voxel confirmed by many views weighs more than one seen once,
  // which is what lets re-centring tell the object from a wrongly associated part.
  Vec3 sum = Vec3::Zero();
  double mass = 0.0;
  for (const auto& [key, p] : voxels_) {
    if (p <= kOccupied) continue;
    const double w = std::log(p / (1.0 - p));
    sum += w * centerOf(key);
    mass += w;
  }
  return mass > 0.0 ? Vec3(sum / mass) : Vec3::Zero();
}

int ObjectModel::sectorFor(const Vec3& W_from) const {
  const Aabb3 b = box();
  const Vec3 c = b.center();
  return sectorOf(Vec2(c.x(), c.y()), Vec2(W_from.x(), W_from.y()), static_cast<int>(sets_.size()));
}

ObjectModel::Update ObjectModel::addObservation(const Measurement& z) {
  Update u;
  const Aabb3 z_box = voxelBox(z.W_points);
  if (z_box.empty()) return u;  // no usable point
  Aabb3 m_box = box();
  if (m_box.empty()) m_box = z_box;  // a new model: the measurement defines it
  const Vec3 c = m_box.center();
  const Vec3 from = z.W_from();
  u.sector = sectorOf(Vec2(c.x(), c.y()), Vec2(from.x(), from.y()), static_cast<int>(sets_.size()));
  // S_mask = IOMax(V_mask, V_model) · V_mask, relative to V_model: 1 for a measurement that
  // covers the whole model, (V_mask / V_model)² for one that covers part of it.
  const double v_model = m_box.volume();
  u.score = v_model > 0.0 ? ioMax(z_box, m_box) * z_box.volume() / v_model : 0.0;
  // The image's view of completeness where the volumes understate it (see imageScore()).
  if (config_.image_score && !box().empty()) {
    // The box of the voxel centres: the surface the mask outlines (a voxel's rounding would
    // double the silhouette of a 0.1 m thin object seen edge-on).
    const Aabb3 centres = m_box.inflated(-0.5 * config_.resolution_m);
    std::vector<Vec3> silhouette;
    if (config_.image_score_voxels) {
      silhouette.reserve(voxels_.size());
      for (const auto& [key, p] : voxels_) {
        if (p > kOccupied) silhouette.push_back(centerOf(key));
      }
    }
    if (const auto s2 = imageScore(z, centres.empty() ? m_box : centres, silhouette)) {
      u.score = std::max(u.score, *s2);
    }
  }

  ObservationSet& set = sets_[u.sector];
  ++set.total;
  u.valid = u.score > config_.t_score;
  if (u.valid) ++set.valid;
  u.true_positive = set.truePositive();
  if (!set.keyframe || betterKeyframe(u.score, z.mask_area_px, *set.keyframe)) {
    set.keyframe = Keyframe::from(z, u.score);
    u.keyframe = true;
  }
  u.accepted = u.valid && u.true_positive > config_.t_p;
  if (!u.accepted) return u;

  // One hit per voxel per observation, however many points fell in it.
  std::vector<CellKey> keys;
  keys.reserve(z.W_points.size());
  for (const Vec3f& p : z.W_points) {
    if (usable(p, config_.resolution_m)) keys.push_back(keyOf(p.cast<double>()));
  }
  std::sort(keys.begin(), keys.end(), [](const CellKey& a, const CellKey& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  for (const CellKey& k : keys) {
    auto [it, inserted] = voxels_.try_emplace(k, 0.5f);
    it->second = clampP(bayes(it->second, config_.p_hit));
  }
  ++accepted_;
  ground_z_m_ += (z.ground_z_m - ground_z_m_) / accepted_;
  noteObservedFrom({from, z.mask_area_px, z.stamp});
  misses_ = 0;
  if (rejected_) {
    sectors_since_rejected_ |= std::uint64_t{1} << (u.sector & 63);
    if (std::popcount(sectors_since_rejected_) >= config_.restore_sectors) {
      rejected_ = false;
      sectors_since_rejected_ = 0;
    }
  }
  return u;
}

bool ObjectModel::noteMiss() {
  ++misses_;
  if (rejected_ || config_.reject_misses <= 0 || misses_ < config_.reject_misses) return false;
  rejected_ = true;
  sectors_since_rejected_ = 0;
  return true;
}

void ObjectModel::raycastBack() {
  if (voxels_.empty()) return;
  const double half = 0.5 * config_.resolution_m;
  const double margin = config_.occlusion_margin_m;
  for (int m = 0; m < static_cast<int>(sets_.size()); ++m) {
    if (!keyframeKept(m)) continue;
    const Keyframe& kf = *sets_[m].keyframe;
    const Pose3 T_C_W = kf.T_W_C.inverse();
    // Pixels per radian; the panorama's pixels are square for the equirectangular model.
    const double px_per_rad = std::max(kf.camera.width / (2.0 * kPi), kf.camera.fy());
    for (auto& [key, p] : voxels_) {
      const Vec3 C_c = T_C_W * centerOf(key);
      const auto px = kf.camera.project(C_c);
      if (!px) continue;
      const double rho = std::hypot(C_c.x(), C_c.y());
      const double dist = C_c.norm();
      const double r_px = std::max(0.5, px_per_rad * std::atan(half / std::max(rho, 1e-3)));
      const bool inside = kf.maskPixelsNear(px->x(), px->y(), r_px) > 0;
      const auto depth = kf.depth.at(px->x(), px->y());
      if (inside) {
        // Inside the silhouette but clearly in front of what the LiDAR saw there: free space.
        const bool in_front = depth && dist < *depth - margin;
        p = clampP(in_front ? p - config_.p_dec : p + config_.p_inc);
      } else {
        if (!depth) continue;                  // nothing seen there: no evidence either way
        if (dist > *depth + margin) continue;  // hidden behind something nearer: occluded
        p = clampP(p - config_.p_dec);
      }
    }
  }
  std::erase_if(voxels_, [&](const auto& kv) { return kv.second < config_.p_prune; });
}

bool ObjectModel::recentre() {
  bool changed = false;
  const int axes = config_.recentre_horizontal ? 2 : 3;
  for (int iter = 0; iter < 8; ++iter) {
    const Aabb3 b = box();
    if (b.empty()) break;
    const Vec3 cog = b.center();
    const Vec3 com = centerOfMass();
    if ((com - cog).head(axes).norm() <= config_.t_doc_m) break;
    // The model's boundary (its box) moves to be centred on the centre of mass; what falls
    // outside it is discarded. A wrongly associated part far from the well-observed object
    // drags the box, not the mass, so it ends up outside.
    Vec3 lo = b.min, hi = b.max;
    for (int a = 0; a < axes; ++a) {
      lo[a] = b.min[a] + (com[a] - cog[a]);
      hi[a] = b.max[a] + (com[a] - cog[a]);
    }
    const std::size_t before = voxels_.size();
    std::erase_if(voxels_, [&](const auto& kv) {
      const Vec3 c = centerOf(kv.first);
      for (int a = 0; a < axes; ++a) {
        if (c[a] < lo[a] || c[a] > hi[a]) return true;
      }
      return false;
    });
    if (voxels_.size() == before) break;
    changed = true;
  }
  return changed;
}

void ObjectModel::absorb(const ObjectModel& other) {
  for (const auto& [key, p] : other.voxels_) {
    auto [it, inserted] = voxels_.try_emplace(key, p);
    if (!inserted) it->second = clampP(0.5 * (static_cast<double>(it->second) + p));
  }
  const std::size_t n = std::min(sets_.size(), other.sets_.size());
  for (std::size_t m = 0; m < n; ++m) {
    ObservationSet& a = sets_[m];
    const ObservationSet& b = other.sets_[m];
    a.total += b.total;
    a.valid += b.valid;
    if (b.keyframe &&
        (!a.keyframe || betterKeyframe(b.keyframe->score, b.keyframe->mask_area_px, *a.keyframe))) {
      a.keyframe = b.keyframe;
    }
  }
  for (const ObservedFrom& o : other.observed_from_) noteObservedFrom(o);
  const int total = accepted_ + other.accepted_;
  if (total > 0) {
    ground_z_m_ = (ground_z_m_ * accepted_ + other.ground_z_m_ * other.accepted_) / total;
  }
  accepted_ = total;
  misses_ = std::min(misses_, other.misses_);
}

bool ObjectModel::confirmed() const {
  if (rejected_ || accepted_ < config_.confirm_observations) return false;
  for (int m = 0; m < static_cast<int>(sets_.size()); ++m) {
    if (keyframeKept(m)) return true;
  }
  return false;
}

ObjectSummary ObjectModel::summary() const {
  ObjectSummary s;
  s.id = id_;
  s.label = label_;
  s.W_box = box();
  s.W_center = centerOfMass();
  std::vector<CellKey> keys;
  for (const auto& [key, p] : voxels_) {
    if (p > kOccupied) keys.push_back(key);
  }
  std::sort(keys.begin(), keys.end(), [](const CellKey& a, const CellKey& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  s.W_voxels.reserve(keys.size());
  for (const CellKey& k : keys) s.W_voxels.push_back(centerOf(k).cast<float>());
  // A sector is observed when an accepted observation was taken from inside its observation
  // space around the model as it is now, and the sector's Bernoulli test, where its set holds
  // observations, keeps its keyframe; its best one is the largest mask from there. The space is
  // narrowed by a voxel at both radii: the model's box (whole voxels) can stand up to a voxel
  // beyond the object's surface, and a view from just outside the object's observation space
  // must not pass for one from inside.
  s.sectors.resize(sets_.size());
  const Aabb3 b = box();
  const SectorConfig inner = innerSectors(sectors_, config_.resolution_m);
  for (const ObservedFrom& o : observed_from_) {
    s.W_observed_from.push_back(o.W_from);
    if (b.empty()) continue;
    const int m = observationSector(b, Vec2(o.W_from.x(), o.W_from.y()), inner);
    if (m < 0 || m >= static_cast<int>(s.sectors.size())) continue;
    if (sets_[static_cast<std::size_t>(m)].total > 0 && !keyframeKept(m)) continue;
    SectorObservation& so = s.sectors[static_cast<std::size_t>(m)];
    if (so.observed && o.area_px <= so.best_score) continue;
    so.observed = true;
    so.best_score = o.area_px;
    so.stamp = o.stamp;
    so.W_from = o.W_from;
  }
  for (std::size_t m = 0; m < sets_.size(); ++m) {
    s.sectors[m].keyframe = keyframeKept(static_cast<int>(m)) ? static_cast<int>(m) : -1;
  }
  s.observations = accepted_;
  s.confirmed = confirmed();
  s.rejected = rejected_;
  return s;
}

void ObjectModel::noteObservedFrom(const ObservedFrom& o) {
  const CellKey k(static_cast<int>(std::floor(o.W_from.x() / kFromCell_m)),
                  static_cast<int>(std::floor(o.W_from.y() / kFromCell_m)),
                  static_cast<int>(std::floor(o.W_from.z() / kFromCell_m)));
  const auto it = observed_from_cells_.find(k);
  if (it != observed_from_cells_.end()) {
    ObservedFrom& kept = observed_from_[it->second];
    if (o.area_px > kept.area_px) kept = o;
    return;
  }
  if (observed_from_.size() >= kMaxFrom) return;
  observed_from_cells_.emplace(k, observed_from_.size());
  observed_from_.push_back(o);
}

}  // namespace vantage::mapping
