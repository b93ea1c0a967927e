// LiDAR–camera fusion of §IV-A: the registered scan is projected into the panorama (Eq. 1–2),
// the points under each instance mask are gathered, ground-filtered and clustered (DBSCAN), and
// the cluster nearest the camera becomes, with the mask and the pose, one measurement z.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/common/config_fields.h"
#include "core/common/time.h"
#include "core/geometry/pose_history.h"
#include "core/geometry/types.h"
#include "core/mapping/dbscan.h"
#include "core/mapping/registered_scan.h"
#include "core/sensors/camera_frame.h"
#include "core/sensors/panorama.h"

namespace vantage::mapping {

struct FusionConfig {
  double time_tolerance_ms = 50.0;   // a frame fuses with a scan whose sweep is this close in time
  double max_range_m = 8.0;          // effective range: farther returns are not gathered
  double ground_height_m = 0.05;     // points below floor + this are ground (floor: under the body)
  double min_detection_score = 0.0;  // detections the detector is less sure of are ignored
  int min_points = 10;               // fewer points left in the nearest cluster: no measurement
  double min_cluster_share = 0.1;    // clusters smaller than this share of the largest one are
                                     // ignored when picking the nearest (stray edge points)
  // Clusters within this share of the camera range of the nearest cluster (transitively) are
  // kept with it: far away, the LiDAR's rings lie r·Δθ / sin(incidence) apart on a surface seen
  // at a grazing angle (a seat seen from 4 m: ~0.3 m), which splits one object into clusters; a
  // gap small against the range is such a sampling gap, not a depth discontinuity. 0 = the
  // nearest cluster only.
  double link_per_m = 0.06;
  // A cluster is a candidate only when at least this share of its surface lies under the mask:
  // its points over its points plus the returns outside the mask (within support_margin_px of
  // the box) that lie within DBSCAN's ε of them. An occluder in front of the object — a stud of
  // a stud wall, a table edge — leaves a sliver of returns under the mask's edge (a return
  // falls in the pixel whose centre ray hits the object just past the occluder's edge; a real
  // detector's mask edge is worse), and that sliver is the nearest cluster: the rest of the
  // occluder's surface, just outside the mask, tells it from the object. 0 = no test.
  double min_mask_share = 0.4;
  int support_margin_px = 8;
  // A cluster is not a candidate when it is see-through: more than this share of its returns
  // from the frame's own sweep are thin — the LiDAR's rays on the same beam either side of the
  // return (or of its run, up to see_through_width_m wide) both went on over
  // see_through_margin_m farther (or returned nothing). A wire-mesh
  // fence, a grating or a chain-link panel in front of the object: the camera sees the object
  // through it (the wires are thinner than a pixel) and the mask covers the wires too, the
  // LiDAR hits a wire now and then and what lies behind with the rays between. The wires are
  // the nearest cluster — with the object past the effective range, the only one — and a plane
  // that fills the mask passes the mask-share test. Tested in the LiDAR's own image, where a
  // solid surface has no parallax to leak through. 0 = no test.
  double see_through_share = 0.5;
  double see_through_margin_m = 0.3;
  // Close by, a wire spans several columns: a run of returns up to this wide still counts as
  // thin when the LiDAR saw past it on both sides (8 mm wires; a chair leg or a pole is wider).
  double see_through_width_m = 0.02;
  int see_through_min_points = 5;   // fewer own returns in the frame's sweep: no evidence, kept
  int depth_cell_px = 4;            // cell of the occlusion depth grid kept with a measurement
  double depth_margin = 0.5;        // depth grid: box grown by this share of its size per side
  std::vector<std::string> labels;  // target labels; empty = every label
  DbscanConfig dbscan;

  template <class V>
  void visit(V& v) {
    v.field("time_tolerance_ms", time_tolerance_ms,
            "largest gap between a camera frame and the LiDAR sweep it is fused with",
            cfg::Range{0, 1000}, "ms");
    v.field("max_range_m", max_range_m, "farthest return gathered into a measurement",
            cfg::Range{0.5, 200}, "m");
    v.field("ground_height_m", ground_height_m,
            "points lower than the floor under the robot plus this are ground", cfg::Range{-1, 2},
            "m");
    v.field("min_detection_score", min_detection_score, "lowest detector confidence used",
            cfg::Range{0, 1}, "");
    v.field("min_points", min_points, "fewest points of a measurement", cfg::Range{1, 1e6},
            "points");
    v.field("min_cluster_share", min_cluster_share,
            "clusters below this share of the largest are not candidates", cfg::Range{0, 1}, "");
    v.field("link_per_m", link_per_m,
            "clusters closer to the nearest one than this times its range are kept with it "
            "(0 = the nearest cluster only)",
            cfg::Range{0, 1}, "m/m");
    v.field("min_mask_share", min_mask_share,
            "least share of a cluster's surface under the mask for it to be the object "
            "(0 = no test)",
            cfg::Range{0, 1}, "");
    v.field("support_margin_px", support_margin_px,
            "margin around the box in which returns outside the mask count against a cluster",
            cfg::Range{0, 200}, "px");
    v.field("see_through_share", see_through_share,
            "a cluster with more than this share of returns the LiDAR saw past on both sides "
            "is see-through (a mesh fence), not the object (0 = no test)",
            cfg::Range{0, 1}, "");
    v.field("see_through_margin_m", see_through_margin_m,
            "how much farther both neighbouring returns must lie for a return to be thin",
            cfg::Range{0, 10}, "m");
    v.field("see_through_width_m", see_through_width_m,
            "widest run of returns along a beam that still counts as thin (a wire close by)",
            cfg::Range{0, 1}, "m");
    v.field("see_through_min_points", see_through_min_points,
            "fewest returns of a cluster in the frame's own sweep for the see-through test",
            cfg::Range{1, 1e6}, "points");
    v.field("depth_cell_px", depth_cell_px, "cell of the occlusion depth grid", cfg::Range{1, 64},
            "px");
    v.field("depth_margin", depth_margin, "depth grid margin around the box, share of its size",
            cfg::Range{0, 4}, "");
    v.field("labels", labels, "target labels (empty = all)");
    v.section("dbscan", dbscan);
  }
  std::string validate() const { return ""; }
};

// Eq. 1–2 of a PanoramaModel with its parameters evaluated once, in float (the points are
// float: double buys nothing), split so that a scan can be culled by column before the row.
class PanoramaProjector {
 public:
  explicit PanoramaProjector(const PanoramaModel& model);
  // Eq. 1: the column of C_p in [0, W); false on the camera's vertical axis. rho = √(X² + Y²).
  bool column(const Vec3f& C_p, float& ix, float& rho) const {
    rho = std::sqrt(C_p.x() * C_p.x() + C_p.y() * C_p.y());
    if (rho < 1e-9f) return false;
    ix = w_over_2pi_ * (-std::atan2(C_p.y(), C_p.x()) + static_cast<float>(kPi));
    if (ix >= width_) ix -= width_;
    return true;
  }
  // Eq. 2: the row of C_p; false outside the image rows.
  bool row(const Vec3f& C_p, float rho, float& iy) const {
    const float t = -C_p.z() / rho;
    iy = fy_ * (cylindrical_ ? t : std::atan(t)) + y0_;
    return iy >= 0.0f && iy < height_;
  }
  // Same as PanoramaModel::project, to float rounding.
  std::optional<Vec2> project(const Vec3& C_p) const;

 private:
  float width_, height_, w_over_2pi_, fy_, y0_;
  bool cylindrical_;
};

// The nearest scan range (from the camera) per cell of a pixel grid around a detection box:
// what the ray-cast back of §IV-B compares against to tell a hidden voxel from a missing one.
struct DepthGrid {
  int x0 = 0, y0 = 0;  // pixel of the grid's top-left corner (x wraps around the panorama)
  int cell_px = 4;
  int cols = 0, rows = 0;
  int image_width = 0;
  std::vector<float> range_m;  // [rows * cols], +inf where no return fell

  // The grid covering `box` grown by `margin` of its size on each side, clipped to the image.
  static DepthGrid around(const cv::Rect& box, int image_width, int image_height, int cell_px,
                          double margin);
  bool empty() const { return cols == 0 || rows == 0; }
  // Cell index of pixel (ix, iy), or -1 outside the grid.
  int cellOf(double ix, double iy) const;
  void add(double ix, double iy, float range);
  // Nearest range at (ix, iy); nullopt when outside the grid or no return fell in its cell.
  std::optional<float> at(double ix, double iy) const;
};

// Whether pixel (ix, iy) is inside an instance mask whose box may wrap past the image width.
bool maskContains(const cv::Rect& box, const cv::Mat& mask, int image_width, double ix, double iy);
// Whether any mask pixel lies in the square of half-size r_px around (ix, iy) (box may wrap).
bool maskNear(const cv::Rect& box, const cv::Mat& mask, int image_width, double ix, double iy,
              double r_px);

// One measurement z (§IV-A): mask + instance points + pose.
struct Measurement {
  TimeNs stamp = 0;  // camera frame time
  std::string label;
  float detector_score = 0.0f;
  std::int32_t track_id = -1;
  cv::Rect box;  // image pixels; x + width may exceed the image width (wraps)
  cv::Mat mask;  // CV_8U, box-sized, nonzero = instance
  int mask_area_px = 0;
  cv::Mat image;  // BGR crop of the box: the keyframe picture (empty without an image)
  PanoramaModel camera;
  Pose3 T_W_C = Pose3::Identity();  // camera pose at the frame time
  double ground_z_m = 0.0;          // world z below which points were taken as ground
  std::vector<Vec3f> W_points;      // the instance's points (nearest cluster, ground removed)
  int gathered_points = 0;          // points under the mask before ground removal/clustering
  int unsupported_clusters = 0;     // clusters rejected by the mask-share test (occluder slivers)
  int see_through_clusters = 0;     // clusters rejected as see-through (mesh fences, gratings)
  DepthGrid depth;

  Vec3 W_from() const { return T_W_C.translation(); }
};

enum class FusionStatus { Ok, TimeMismatch, NoPose, BadInput };

// A detection that gave no measurement, and where it fell short (for diagnosis).
struct Unmeasured {
  std::int32_t track_id = -1;
  std::string label;
  int gathered = 0;     // points under the mask
  int above = 0;        // of them above the ground
  int clusters = 0;     // DBSCAN clusters of those
  int unsupported = 0;  // clusters the mask-share test rejected
  int see_through = 0;  // clusters rejected as see-through
  int best = 0;         // points of the cluster chosen (0: none chosen)
  const char* reason = "";
};

struct FusionResult {
  FusionStatus status = FusionStatus::Ok;
  std::string message;  // why, when status is not Ok
  std::vector<Measurement> measurements;
  std::vector<Unmeasured> unmeasured;  // the active detections that gave none
  int detections_used = 0;             // detections that passed the label and score filters
  int points_projected = 0;            // scan points that landed in the image
};

// Fuses one camera frame (and the detections made on it) with a registered scan. The camera
// pose is the body pose at the frame time times frame.T_B_C; the points are already placed with
// the pose at their own column times. A frame farther than time_tolerance_ms from the sweep is
// not fused (TimeMismatch).
FusionResult fuse(const RegisteredScan& scan, const CameraFrame& frame,
                  const DetectionFrame& detections, const PoseHistory& poses,
                  const FusionConfig& config);
// The same with several sweeps: scans.front() is the one nearest the frame (the time tolerance
// is checked against it), the others add their points. The points are in the world frame, so a
// static object's returns from earlier sweeps fall under its mask as the frame's own do: with a
// camera slower than the LiDAR (2 Hz against 10 Hz), one sweep holds a fifth of the surface the
// rings sampled while the frame was current, and what only the other sweeps hit (the rings move
// over an object as the robot drives) would never enter the object's model.
FusionResult fuse(std::span<const RegisteredScan* const> scans, const CameraFrame& frame,
                  const DetectionFrame& detections, const PoseHistory& poses,
                  const FusionConfig& config);

// The clusters of a DBSCAN result to keep with cluster `seed`: those with a point within link_m
// of a kept point, transitively (single linkage between clusters); noise stays out. `keep` is
// indexed by cluster label.
std::vector<bool> linkedClusters(const std::vector<Vec3f>& points, const DbscanResult& db, int seed,
                                 double link_m);

// The BGR crop of a (possibly wrapping) box, for keyframe pictures; empty when there is no image.
cv::Mat cropWrapped(const cv::Mat& image, const cv::Rect& box);

}  // namespace vantage::mapping
