#include "core/mapping/fusion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

#include <opencv2/core.hpp>

#include "core/mapping/occupancy_map.h"

namespace vantage::mapping {

namespace {

int wrapX(int x, int width) {
  const int m = x % width;
  return m < 0 ? m + width : m;
}

// Whether pixel (ix, iy) is within `margin` px of a (possibly wrapping) box.
bool nearBox(const cv::Rect& box, int margin, int image_width, double ix, double iy) {
  const double ly = iy - box.y;
  if (ly < -margin || ly >= box.height + margin) return false;
  const int lx = wrapX(static_cast<int>(ix) - (box.x - margin), image_width);
  return lx < box.width + 2 * margin;
}

// The cell of edge 1 / inv holding p.
CellKey cellOf(const Vec3f& p, double inv) {
  return CellKey(static_cast<int>(std::floor(p.x() * inv)),
                 static_cast<int>(std::floor(p.y() * inv)),
                 static_cast<int>(std::floor(p.z() * inv)));
}

// For each cluster of `db` over `points`, how many of `outside` lie within `eps` of one of its
// points (each outside point counts once per cluster it touches).
std::vector<int> touchingCounts(const std::vector<Vec3f>& points, const DbscanResult& db,
                                const std::vector<Vec3f>& outside, double eps) {
  std::vector<int> n(static_cast<std::size_t>(db.clusters), 0);
  if (outside.empty() || db.clusters == 0 || !(eps > 0.0)) return n;
  const double inv = 1.0 / eps;
  const auto cell = [inv](const Vec3f& p) { return cellOf(p, inv); };
  std::unordered_map<CellKey, std::vector<std::uint32_t>, CellKeyHash> grid;
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (db.labels[k] != kNoise) grid[cell(points[k])].push_back(static_cast<std::uint32_t>(k));
  }
  const double eps2 = eps * eps;
  std::vector<int> seen_by(static_cast<std::size_t>(db.clusters), -1);
  for (std::size_t o = 0; o < outside.size(); ++o) {
    const Vec3f& q = outside[o];
    const CellKey c = cell(q);
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = grid.find(c + CellKey(dx, dy, dz));
          if (it == grid.end()) continue;
          for (std::uint32_t j : it->second) {
            const int l = db.labels[j];
            if (seen_by[l] == static_cast<int>(o)) continue;
            if ((points[j] - q).cast<double>().squaredNorm() <= eps2) {
              seen_by[l] = static_cast<int>(o);
              ++n[l];
            }
          }
        }
      }
    }
  }
  return n;
}

// A sweep's ranges in its own image (row × column), to ask whether a return is thin: whether
// the LiDAR saw past it on both sides along its beam (same row, 360°/columns apart). Its run —
// the neighbouring columns whose returns lie within `margin` of its range — must end on both
// sides at a return more than `margin` farther, or at no return in a column that was measured,
// and span no more than `width` (metres at its range; a run of one column always qualifies).
// Such a return is on something narrower than the LiDAR's column spacing, or close by a few
// columns but still only a few centimetres wide — a wire of a mesh, a chain link — with the
// rays beside it going on through. A closer return next to the run is no evidence either way.
// In the sensor's own image there is no parallax: a surface seen from the camera as solid is
// solid for these rays too, up to its silhouette. A sweep without its image size has no thin
// returns.
class BeamImage {
 public:
  explicit BeamImage(const RegisteredScan& sweep) : sweep_(sweep) {
    if (sweep.rows <= 0 || sweep.columns < 3) return;
    cols_ = sweep.columns;
    measured_.assign(static_cast<std::size_t>(cols_), 0);
    range_.assign(static_cast<std::size_t>(sweep.rows) * cols_,
                  std::numeric_limits<float>::infinity());  // measured, no return
    for (std::size_t i = 0; i < sweep.size(); ++i) {
      const std::uint32_t px = sweep.pixel[i];
      if (px >= range_.size()) continue;
      range_[px] = sweep.range_m[i];
      measured_[px % cols_] = 1;
    }
  }
  // Whether return i of the sweep is thin.
  bool thin(std::size_t i, float margin, float width) const {
    if (range_.empty()) return false;
    const std::uint32_t px = sweep_.pixel[i];
    if (px >= range_.size()) return false;
    const int c = static_cast<int>(px % cols_);
    const std::size_t row0 = px - c;
    const float r = sweep_.range_m[i];
    // Columns a thing `width` wide spans at this range (at least one); never half the circle.
    const float column_m = r * 6.2831853f / static_cast<float>(cols_);
    const int max_run =
        std::clamp(static_cast<int>(width / std::max(column_m, 1e-6f)), 1, cols_ / 2 - 1);
    int run = 1;
    // Walks from the return towards `dir` until the LiDAR saw past the run (true).
    auto sawPast = [&](int dir) {
      for (int k = 1;; ++k) {
        const int cj = ((c + dir * k) % cols_ + cols_) % cols_;
        if (!measured_[cj]) return false;  // no evidence
        const float rj = range_[row0 + cj];
        if (rj > r + margin) return true;
        if (rj < r - margin) return false;  // something in front
        if (++run > max_run) return false;  // too wide to be a wire
      }
    };
    return sawPast(-1) && sawPast(+1);
  }

 private:
  const RegisteredScan& sweep_;
  int cols_ = 0;
  std::vector<std::uint8_t> measured_;  // [columns] any return in the column
  std::vector<float> range_;            // [rows * columns]
};

// For each cluster of `db` over the above-ground points (point k is gathered[above_of[k]]),
// whether it is see-through (FusionConfig::see_through_share): the share of its returns from
// the frame's own sweep that are thin (BeamImage::thin). `thin` per gathered point: 0 = not from
// that sweep, 1 = from it, 2 = from it and thin.
std::vector<bool> seeThrough(const DbscanResult& db, const std::vector<std::uint32_t>& above_of,
                             const std::vector<std::uint8_t>& thin, const FusionConfig& config) {
  std::vector<bool> out(static_cast<std::size_t>(db.clusters), false);
  if (!(config.see_through_share > 0.0) || db.clusters == 0) return out;
  std::vector<int> own(static_cast<std::size_t>(db.clusters), 0);
  std::vector<int> thin_own(static_cast<std::size_t>(db.clusters), 0);
  for (std::size_t k = 0; k < above_of.size(); ++k) {
    const int l = db.labels[k];
    const std::uint8_t t = thin[above_of[k]];
    if (l == kNoise || t == 0) continue;
    ++own[l];
    if (t == 2) ++thin_own[l];
  }
  for (int l = 0; l < db.clusters; ++l) {
    out[l] =
        own[l] >= config.see_through_min_points && thin_own[l] > config.see_through_share * own[l];
  }
  return out;
}

}  // namespace

std::vector<bool> linkedClusters(const std::vector<Vec3f>& points, const DbscanResult& db, int seed,
                                 double link_m) {
  std::vector<bool> keep(static_cast<std::size_t>(db.clusters), false);
  if (seed < 0 || seed >= db.clusters) return keep;
  keep[seed] = true;
  if (!(link_m > 0.0)) return keep;
  // Kept points bucketed in cells of link_m: a point is within link_m of a kept point only if
  // one lies in its 27 neighbouring cells.
  const double inv = 1.0 / link_m;
  const auto cell = [inv](const Vec3f& p) { return cellOf(p, inv); };
  std::unordered_map<CellKey, std::vector<std::uint32_t>, CellKeyHash> kept;
  const auto add = [&](int cluster) {
    for (std::size_t k = 0; k < points.size(); ++k) {
      if (db.labels[k] == cluster) kept[cell(points[k])].push_back(static_cast<std::uint32_t>(k));
    }
  };
  add(seed);
  const double link2 = link_m * link_m;
  for (bool grew = true; grew;) {
    grew = false;
    std::vector<bool> near(keep.size(), false);
    for (std::size_t k = 0; k < points.size(); ++k) {
      const int l = db.labels[k];
      if (l == kNoise || keep[l] || near[l]) continue;
      const CellKey c = cell(points[k]);
      for (int dz = -1; dz <= 1 && !near[l]; ++dz) {
        for (int dy = -1; dy <= 1 && !near[l]; ++dy) {
          for (int dx = -1; dx <= 1 && !near[l]; ++dx) {
            const auto it = kept.find(c + CellKey(dx, dy, dz));
            if (it == kept.end()) continue;
            for (std::uint32_t j : it->second) {
              if ((points[j] - points[k]).cast<double>().squaredNorm() <= link2) {
                near[l] = true;
                break;
              }
            }
          }
        }
      }
    }
    for (int l = 0; l < db.clusters; ++l) {
      if (!near[l]) continue;
      keep[l] = true;
      add(l);
      grew = true;
    }
  }
  return keep;
}

PanoramaProjector::PanoramaProjector(const PanoramaModel& model)
    : width_(static_cast<float>(model.width)),
      height_(static_cast<float>(model.height)),
      w_over_2pi_(static_cast<float>(model.width / (2.0 * kPi))),
      fy_(static_cast<float>(model.fy())),
      y0_(static_cast<float>(model.y0())),
      cylindrical_(model.cylindrical()) {}

std::optional<Vec2> PanoramaProjector::project(const Vec3& C_p) const {
  const Vec3f p = C_p.cast<float>();
  float ix = 0, iy = 0, rho = 0;
  if (!column(p, ix, rho) || !row(p, rho, iy)) return std::nullopt;
  return Vec2(ix, iy);
}

DepthGrid DepthGrid::around(const cv::Rect& box, int image_width, int image_height, int cell_px,
                            double margin) {
  DepthGrid g;
  if (image_width <= 0 || image_height <= 0 || box.width <= 0 || box.height <= 0) return g;
  g.cell_px = std::max(1, cell_px);
  g.image_width = image_width;
  const int gx = static_cast<int>(std::ceil(margin * box.width));
  const int gy = static_cast<int>(std::ceil(margin * box.height));
  int width = box.width + 2 * gx;
  int x0 = box.x - gx;
  if (width >= image_width) {
    width = image_width;
    x0 = 0;
  }
  const int y0 = std::clamp(box.y - gy, 0, image_height);
  const int y1 = std::clamp(box.y + box.height + gy, 0, image_height);
  g.x0 = wrapX(x0, image_width);
  g.y0 = y0;
  g.cols = (width + g.cell_px - 1) / g.cell_px;
  g.rows = (y1 - y0 + g.cell_px - 1) / g.cell_px;
  if (g.rows <= 0) g.cols = g.rows = 0;
  g.range_m.assign(static_cast<std::size_t>(g.rows) * g.cols,
                   std::numeric_limits<float>::infinity());
  return g;
}

int DepthGrid::cellOf(double ix, double iy) const {
  if (empty() || !(ix >= 0.0) || !(iy >= 0.0)) return -1;
  double lx = ix - x0;
  if (lx < 0) lx += image_width;
  const double ly = iy - y0;
  if (ly < 0) return -1;
  const int cx = static_cast<int>(lx / cell_px);
  const int cy = static_cast<int>(ly / cell_px);
  if (cx >= cols || cy >= rows) return -1;
  return cy * cols + cx;
}

void DepthGrid::add(double ix, double iy, float range) {
  const int c = cellOf(ix, iy);
  if (c >= 0) range_m[c] = std::min(range_m[c], range);
}

std::optional<float> DepthGrid::at(double ix, double iy) const {
  const int c = cellOf(ix, iy);
  if (c < 0 || !std::isfinite(range_m[c])) return std::nullopt;
  return range_m[c];
}

bool maskContains(const cv::Rect& box, const cv::Mat& mask, int image_width, double ix, double iy) {
  if (image_width <= 0 || !(ix >= 0.0) || !(iy >= 0.0)) return false;
  const int py = static_cast<int>(iy);
  const int ly = py - box.y;
  if (ly < 0 || ly >= box.height || ly >= mask.rows) return false;
  const int lx = wrapX(static_cast<int>(ix) - box.x, image_width);
  if (lx >= box.width || lx >= mask.cols) return false;
  return mask.at<std::uint8_t>(ly, lx) != 0;
}

bool maskNear(const cv::Rect& box, const cv::Mat& mask, int image_width, double ix, double iy,
              double r_px) {
  if (image_width <= 0 || !std::isfinite(ix) || !std::isfinite(iy) || r_px < 0) return false;
  const int y0 = std::max(0, static_cast<int>(std::floor(iy - r_px)) - box.y);
  const int y1 =
      std::min({box.height, mask.rows, static_cast<int>(std::floor(iy + r_px)) - box.y + 1});
  if (y0 >= y1) return false;
  const int r = static_cast<int>(std::ceil(r_px));
  const int cx = static_cast<int>(std::floor(ix));
  for (int dx = -r; dx <= r; ++dx) {
    const int lx = wrapX(cx + dx - box.x, image_width);
    if (lx >= box.width || lx >= mask.cols) continue;
    for (int ly = y0; ly < y1; ++ly) {
      if (mask.at<std::uint8_t>(ly, lx) != 0) return true;
    }
  }
  return false;
}

cv::Mat cropWrapped(const cv::Mat& image, const cv::Rect& box) {
  if (image.empty() || box.width <= 0 || box.height <= 0) return {};
  const int W = image.cols;
  const int y0 = std::clamp(box.y, 0, image.rows);
  const int y1 = std::clamp(box.y + box.height, 0, image.rows);
  if (y1 <= y0) return {};
  const int width = std::min(box.width, W);
  const int x0 = wrapX(box.x, W);
  if (x0 + width <= W) return image(cv::Rect(x0, y0, width, y1 - y0)).clone();
  cv::Mat out;
  cv::hconcat(image(cv::Rect(x0, y0, W - x0, y1 - y0)),
              image(cv::Rect(0, y0, width - (W - x0), y1 - y0)), out);
  return out;
}

FusionResult fuse(const RegisteredScan& scan, const CameraFrame& frame,
                  const DetectionFrame& detections, const PoseHistory& poses,
                  const FusionConfig& config) {
  const RegisteredScan* const one[] = {&scan};
  return fuse(one, frame, detections, poses, config);
}

FusionResult fuse(std::span<const RegisteredScan* const> scans, const CameraFrame& frame,
                  const DetectionFrame& detections, const PoseHistory& poses,
                  const FusionConfig& config) {
  FusionResult res;
  const PanoramaModel& cam = frame.model;
  if (detections.stamp != frame.stamp) {
    res.status = FusionStatus::BadInput;
    res.message = "detections stamped " + std::to_string(detections.stamp) +
                  " ns do not belong to the frame stamped " + std::to_string(frame.stamp) + " ns";
    return res;
  }
  if (cam.width <= 0 || cam.height <= 0) {
    res.status = FusionStatus::BadInput;
    res.message = "camera model has no size";
    return res;
  }
  if (scans.empty() || !scans.front() || scans.front()->empty()) {
    res.status = FusionStatus::BadInput;
    res.message = "scan has no registered points";
    return res;
  }
  const RegisteredScan& scan = *scans.front();
  const DurationNs tolerance_ns = fromSec(config.time_tolerance_ms * 1e-3);
  const DurationNs offset_ns = scan.timeOffset(frame.stamp);
  if (offset_ns > tolerance_ns) {
    res.status = FusionStatus::TimeMismatch;
    res.message = "frame is " + std::to_string(toSec(offset_ns) * 1e3) +
                  " ms from the sweep, tolerance " + std::to_string(config.time_tolerance_ms) +
                  " ms";
    return res;
  }
  const auto T_W_B = poses.at(frame.stamp);
  if (!T_W_B) {
    res.status = FusionStatus::NoPose;
    res.message = "no pose at the frame time " + std::to_string(frame.stamp) + " ns";
    return res;
  }
  const Pose3 T_W_C = *T_W_B * frame.T_B_C;
  const Eigen::Matrix<float, 3, 4> T_C_W = T_W_C.inverse().matrix().topRows<3>().cast<float>();
  const Vec3 W_cam = T_W_C.translation();
  const double ground_z = T_W_B->translation().z() + config.ground_height_m;

  struct Active {
    const Detection* det;
    DepthGrid depth;
    std::vector<Vec3f> gathered;
    std::vector<std::uint8_t> thin;  // per gathered point, see seeThrough (see-through test)
    std::vector<Vec3f> outside;      // returns near the box but outside the mask (mask-share test)
  };
  std::vector<Active> active;
  for (const Detection& d : detections.detections) {
    if (!config.labels.empty() &&
        std::find(config.labels.begin(), config.labels.end(), d.label) == config.labels.end()) {
      continue;
    }
    if (d.score < config.min_detection_score) continue;
    if (d.box.width <= 0 || d.box.height <= 0 || d.mask.type() != CV_8U ||
        d.mask.rows != d.box.height || d.mask.cols != d.box.width) {
      continue;  // malformed detection: the mask must be the box-sized crop
    }
    active.push_back(
        {&d,
         DepthGrid::around(d.box, cam.width, cam.height, config.depth_cell_px, config.depth_margin),
         {},
         {},
         {}});
  }
  res.detections_used = static_cast<int>(active.size());
  if (active.empty()) return res;

  const float max_range = static_cast<float>(config.max_range_m);
  const PanoramaProjector projector(cam);
  // Each detection's depth grid spans a range of columns (it may wrap): a point outside all of
  // them needs no row (the second arctangent) and no mask test.
  struct Span {
    float x0, width;
  };
  std::vector<Span> spans;
  const bool support = config.min_mask_share > 0.0;
  const int margin = std::max(0, config.support_margin_px);
  for (const Active& a : active) {
    spans.push_back(
        {static_cast<float>(a.depth.x0), static_cast<float>(a.depth.cols * a.depth.cell_px)});
    if (support) {
      spans.push_back({static_cast<float>(wrapX(a.det->box.x - margin, cam.width)),
                       static_cast<float>(a.det->box.width + 2 * margin)});
    }
  }
  const float W = static_cast<float>(cam.width);
  const bool see_through = config.see_through_share > 0.0;
  const float thin_margin = static_cast<float>(config.see_through_margin_m);
  const float thin_width = static_cast<float>(config.see_through_width_m);
  const std::optional<BeamImage> beams =
      see_through ? std::optional<BeamImage>(std::in_place, scan) : std::nullopt;
  for (const RegisteredScan* sweep : scans) {
    if (!sweep) continue;
    const bool front = sweep == scans.front();
    for (std::size_t i = 0; i < sweep->size(); ++i) {
      if (sweep->range_m[i] > max_range) continue;
      const Vec3f& W_p = sweep->W_points[i];
      const Vec3f C_p = T_C_W.leftCols<3>() * W_p + T_C_W.col(3);
      float ix = 0, iy = 0, rho = 0;
      if (!projector.column(C_p, ix, rho)) continue;
      bool any = false;
      for (const Span& s : spans) {
        float lx = ix - s.x0;
        if (lx < 0) lx += W;
        any = any || lx < s.width;
      }
      if (!any || !projector.row(C_p, rho, iy)) continue;
      ++res.points_projected;
      const float range = C_p.norm();
      for (Active& a : active) {
        a.depth.add(ix, iy, range);
        if (maskContains(a.det->box, a.det->mask, cam.width, ix, iy)) {
          a.gathered.push_back(W_p);
          if (see_through)
            a.thin.push_back(front ? 1 + beams->thin(i, thin_margin, thin_width) : 0);
        } else if (support && nearBox(a.det->box, margin, cam.width, ix, iy)) {
          a.outside.push_back(W_p);
        }
      }
    }
  }

  for (Active& a : active) {
    Measurement z;
    z.gathered_points = static_cast<int>(a.gathered.size());
    // Ground first: the floor would otherwise join an object to its neighbours in DBSCAN.
    std::vector<Vec3f> above;
    std::vector<std::uint32_t> above_of;  // index of above[k] in a.gathered
    above.reserve(a.gathered.size());
    for (std::size_t j = 0; j < a.gathered.size(); ++j) {
      if (a.gathered[j].z() < ground_z) continue;
      above.push_back(a.gathered[j]);
      if (see_through) above_of.push_back(static_cast<std::uint32_t>(j));
    }
    Unmeasured u;
    u.track_id = a.det->track_id;
    u.label = a.det->label;
    u.gathered = z.gathered_points;
    u.above = static_cast<int>(above.size());
    auto unmeasured = [&](const char* reason) {
      u.unsupported = z.unsupported_clusters;
      u.see_through = z.see_through_clusters;
      u.reason = reason;
      res.unmeasured.push_back(u);
    };
    if (u.above < config.min_points) {
      unmeasured("too few points under the mask");
      continue;
    }
    const DbscanResult db = dbscan(above, config.dbscan);
    u.clusters = db.clusters;
    if (db.clusters == 0) {
      unmeasured("no cluster");
      continue;
    }
    std::vector<int> count(db.clusters, 0);
    std::vector<Vec3> sum(db.clusters, Vec3::Zero());
    for (std::size_t k = 0; k < above.size(); ++k) {
      const int l = db.labels[k];
      if (l == kNoise) continue;
      ++count[l];
      sum[l] += above[k].cast<double>();
    }
    // The mask-share test: a cluster whose surface goes on outside the mask is an occluder's
    // sliver (or the background), not the object.
    std::vector<bool> supported(db.clusters, true);
    if (support) {
      std::vector<Vec3f> outside;
      outside.reserve(a.outside.size());
      for (const Vec3f& p : a.outside) {
        if (p.z() >= ground_z) outside.push_back(p);
      }
      const std::vector<int> touching = touchingCounts(above, db, outside, config.dbscan.eps_m);
      for (int l = 0; l < db.clusters; ++l) {
        supported[l] = count[l] >= config.min_mask_share * (count[l] + touching[l]);
        if (!supported[l]) ++z.unsupported_clusters;
      }
    }
    if (see_through) {
      const std::vector<bool> porous = seeThrough(db, above_of, a.thin, config);
      for (int l = 0; l < db.clusters; ++l) {
        if (!porous[l] || !supported[l]) continue;
        supported[l] = false;
        ++z.see_through_clusters;
      }
    }
    int largest = 0;
    for (int l = 0; l < db.clusters; ++l) {
      if (supported[l]) largest = std::max(largest, count[l]);
    }
    int best = -1;
    double best_dist = std::numeric_limits<double>::max();
    for (int l = 0; l < db.clusters; ++l) {
      if (!supported[l] || count[l] < config.min_cluster_share * largest) continue;
      const double dist = (sum[l] / count[l] - W_cam).norm();
      if (dist < best_dist) {
        best_dist = dist;
        best = l;
      }
    }
    if (best < 0) {
      unmeasured("every cluster rejected");
      continue;
    }
    u.best = count[best];
    if (count[best] < config.min_points) {
      unmeasured("too few points in the nearest cluster");
      continue;
    }
    const std::vector<bool> keep = linkedClusters(above, db, best, config.link_per_m * best_dist);
    for (std::size_t k = 0; k < above.size(); ++k) {
      const int l = db.labels[k];
      if (l != kNoise && keep[l] && supported[l]) z.W_points.push_back(above[k]);
    }
    const Detection& d = *a.det;
    z.stamp = frame.stamp;
    z.label = d.label;
    z.detector_score = d.score;
    z.track_id = d.track_id;
    z.box = d.box;
    z.mask = d.mask.clone();
    z.mask_area_px = cv::countNonZero(d.mask);
    z.image = cropWrapped(frame.bgr, d.box);
    z.camera = cam;
    z.T_W_C = T_W_C;
    z.ground_z_m = ground_z;
    z.depth = std::move(a.depth);
    res.measurements.push_back(std::move(z));
  }
  return res;
}

}  // namespace vantage::mapping
