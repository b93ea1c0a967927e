// One object-centric model of §IV-B: a coarse voxel model (0.1 m) of the probability that each
// voxel belongs to the object, with M observation sets, a keyframe per set, Bernoulli keyframe
// validity, the ray-cast back into keyframe masks, merging and re-centring.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <opencv2/core.hpp>

#include "core/common/config_fields.h"
#include "core/common/time.h"
#include "core/geometry/aabb.h"
#include "core/geometry/sectors.h"
#include "core/geometry/types.h"
#include "core/mapping/fusion.h"
#include "core/mapping/object_summary.h"
#include "core/mapping/occupancy_map.h"

namespace vantage::mapping {

struct ObjectModelConfig {
  double resolution_m = 0.1;  // coarse model voxel (§V-A: 0.1 m); the world lattice is shared
  double t_iou = 0.2;         // T_iou: a measurement joins the best model at or above this IoU
  // T_score: an observation is valid when its mask score S = IOMax(V_mask, V_model) · V_mask,
  // taken relative to V_model (so that one threshold fits chairs and forklifts), exceeds this.
  double t_score = 0.3;
  // Also score a measurement in the image (mask box against the model's projected box), taking
  // the larger of the two: a thin object seen edge-on is then a complete view.
  bool image_score = true;
  // … with the model's outline the silhouette of its voxels rather than of its box (which
  // stands out of a chair's outline from close by, the more for a chair askew: 0.22 against
  // 0.96 for a whole view from 0.7 m in the unit test). Off: over seeds 1–4 it measured no
  // better (construction 138 of 160 sectors against 139, lobby 286 of 316 against 287; the
  // lobby's misses are sectors the robot does not get into, not views scored too low); the
  // office (seed 1) took 1361.8 s instead of 1539.3 s but observed 82 of 94 instead of 84.
  bool image_score_voxels = false;
  double t_p = 0.5;     // T_p: a keyframe is kept when valid / all observations of its set > T_p
  double p_hit = 0.7;   // voxel update by an accepted observation's points (Bayes)
  double p_inc = 0.05;  // p_inc: ray-cast back, voxel inside the keyframe mask
  double p_dec = 0.1;   // p_dec: ray-cast back, visible voxel outside the keyframe mask
  double p_min = 0.12;  // probabilities are clamped to [p_min, p_max]
  double p_max = 0.97;
  double p_prune = 0.2;  // voxels that fall below this are dropped from the model
  double t_iom = 0.5;    // T_IOM: two models merge above this IoMin of their boxes
  double t_doc_m = 0.2;  // T_doc: re-centre when centres of geometry and mass are this far
  bool recentre_horizontal = true;  // T_doc on the floor plane only: objects stand on the floor,
                                    // their vertical mass distribution is their shape
  double occlusion_margin_m = 0.2;  // a voxel this much behind the keyframe's depth is hidden
  int confirm_observations = 3;     // accepted observations before the model is an object
  bool match_label = true;          // a measurement only joins a model of its own label
  // Negative evidence (ObjectMapper::noteAbsences): this many camera frames in a row in which
  // the model stood in clear view and no detection of its label covered it, with no accepted
  // observation between, reject the model. 0 = never.
  int reject_misses = 6;
  double miss_min_area_px = 300;  // a frame counts when the visible voxels cover this much
  double miss_max_covered = 0.2;  // … and at most this share of that lies under a mask
  int miss_sample_voxels = 64;    // voxels tested per model and frame (evenly spread)
  int restore_sectors = 3;        // accepted observations from this many sectors after a
                                  // rejection restore the model

  template <class V>
  void visit(V& v) {
    v.field("resolution_m", resolution_m, "coarse object model voxel edge", cfg::Range{0.02, 1},
            "m");
    v.field("t_iou", t_iou, "T_iou: association box IoU threshold", cfg::Range{0, 1}, "");
    v.field("t_score", t_score, "T_score: valid observation mask score, relative to V_model",
            cfg::Range{0, 1}, "");
    v.field("image_score", image_score,
            "also score observations in the image (thin objects seen edge-on)");
    v.field("image_score_voxels", image_score_voxels,
            "the image score's model outline is its voxels' silhouette, not its box's");
    v.field("t_p", t_p, "T_p: keyframe true-positive probability threshold", cfg::Range{0, 1}, "");
    v.field("p_hit", p_hit, "voxel probability of an accepted observation's points",
            cfg::Range{0.5, 0.999}, "");
    v.field("p_inc", p_inc, "p_inc: ray-cast back increase inside the mask", cfg::Range{0, 0.5},
            "");
    v.field("p_dec", p_dec, "p_dec: ray-cast back decrease outside the mask", cfg::Range{0, 0.5},
            "");
    v.field("p_min", p_min, "lower clamp of voxel probabilities", cfg::Range{0.001, 0.5}, "");
    v.field("p_max", p_max, "upper clamp of voxel probabilities", cfg::Range{0.5, 0.999}, "");
    v.field("p_prune", p_prune, "voxels below this probability are dropped", cfg::Range{0, 0.5},
            "");
    v.field("t_iom", t_iom, "T_IOM: merge models above this box IoMin", cfg::Range{0, 1}, "");
    v.field("t_doc_m", t_doc_m, "T_doc: centre of geometry to centre of mass re-centring distance",
            cfg::Range{0.01, 10}, "m");
    v.field("recentre_horizontal", recentre_horizontal, "T_doc measured on the floor plane only");
    v.field("occlusion_margin_m", occlusion_margin_m,
            "ray-cast back: a voxel this far behind the keyframe depth is occluded",
            cfg::Range{0, 5}, "m");
    v.field("confirm_observations", confirm_observations,
            "accepted observations before a model is reported as an object", cfg::Range{1, 1000},
            "");
    v.field("match_label", match_label, "associate measurements only with models of their label");
    v.field("reject_misses", reject_misses,
            "frames in a row in clear view without a detection that reject a model (0 = never)",
            cfg::Range{0, 1000}, "frames");
    v.field("miss_min_area_px", miss_min_area_px,
            "least image area of a model's visible voxels for a frame to count as a miss",
            cfg::Range{1, 1e7}, "px");
    v.field("miss_max_covered", miss_max_covered,
            "largest share of that area under a detection of the label for a miss",
            cfg::Range{0, 1}, "");
    v.field("miss_sample_voxels", miss_sample_voxels, "voxels tested per model and frame",
            cfg::Range{1, 100000}, "voxels");
    v.field("restore_sectors", restore_sectors,
            "sectors of accepted observations after a rejection that restore the model",
            cfg::Range{1, 64}, "sectors");
  }
  std::string validate() const {
    if (p_min >= p_max) return "p_min must be below p_max";
    if (p_prune > 0.5) return "p_prune must not exceed 0.5";
    return "";
  }
};

// The keyframe of an observation set: the measurement with the best mask score, kept with what
// the ray-cast back needs (mask, pose, camera model, depth) and the picture for the operator.
struct Keyframe {
  TimeNs stamp = 0;
  double score = 0.0;  // mask score S / V_model when it was taken
  int mask_area_px = 0;
  float detector_score = 0.0f;
  cv::Rect box;
  cv::Mat mask;      // CV_8U box-sized
  cv::Mat integral;  // CV_32S (h+1) × (w+1) summed-area table of mask != 0
  cv::Mat image;     // BGR crop of the box (may be empty)
  PanoramaModel camera;
  Pose3 T_W_C = Pose3::Identity();
  DepthGrid depth;

  static Keyframe from(const Measurement& z, double score);
  // Mask pixels in the square of half-size r_px around pixel (u, v) (box may wrap).
  int maskPixelsNear(double u, double v, double r_px) const;
};

struct ObservationSet {
  int total = 0;                     // observations that fell in this sector
  int valid = 0;                     // of those, with mask score > T_score
  std::optional<Keyframe> keyframe;  // best mask score so far
  // (Whether the sector was observed, and its best view, come from the accepted observations'
  // positions against the model as it is now: ObjectModel::summary.)

  // Bernoulli estimate of the keyframe being a true positive: valid / all observations.
  double truePositive() const { return total > 0 ? static_cast<double>(valid) / total : 0.0; }
};

// Box (voxel extents, world lattice of edge resolution_m) of the voxels the points fall in.
Aabb3 voxelBoxOf(const std::vector<Vec3f>& W_points, double resolution_m);

class ObjectModel {
 public:
  using VoxelMap = std::unordered_map<CellKey, float, CellKeyHash>;

  ObjectModel(int id, std::string label, const ObjectModelConfig& config,
              const SectorConfig& sectors);

  struct Update {
    int sector = -1;             // observation set the measurement went to
    double score = 0.0;          // mask score S / V_model
    double true_positive = 0.0;  // the set's Bernoulli estimate after counting it
    bool valid = false;          // score > T_score
    bool accepted = false;       // valid and the set's true-positive estimate > T_p: integrated
    bool keyframe = false;       // became its set's keyframe
  };
  // Files a measurement in its sector's set, scores it, updates the keyframe and integrates its
  // points if accepted. Does not ray-cast back or re-centre (the mapper does, per frame).
  Update addObservation(const Measurement& z);

  // §IV-B: every kept keyframe's mask is compared with the model projected from its pose:
  // voxels inside the mask gain p_inc, visible voxels outside it lose p_dec, voxels hidden
  // behind the keyframe's depth (or without depth) keep their probability.
  void raycastBack();
  // §IV-B re-centring: while the centre of geometry (box centre) and the centre of mass are more
  // than T_doc apart, the box is moved onto the centre of mass and the voxels outside it are
  // dropped. Returns whether voxels were dropped.
  bool recentre();
  // §IV-B merging: this model takes `other`'s voxels (probabilities averaged where both have
  // one), observation sets and keyframes.
  void absorb(const ObjectModel& other);

  // Negative evidence, beyond §IV-B: a camera frame in which the model stood in clear view and
  // no detection of its label covered it (ObjectMapper::noteAbsences). reject_misses of them in a
  // row, with no accepted observation between, reject the model — a false positive such as an
  // occluder's sliver under another object's mask, which no other view confirms. A rejected
  // model is no object (confirmed() is false) and takes no part in merging; it keeps absorbing
  // the measurements that match it, so that the same spurious view does not start a new model,
  // and accepted observations from restore_sectors sectors after the rejection restore it.
  // Returns whether this miss rejected the model.
  bool noteMiss();
  bool rejected() const { return rejected_; }
  int misses() const { return misses_; }  // in a row, since the last accepted observation

  int id() const { return id_; }
  const std::string& label() const { return label_; }
  const ObjectModelConfig& config() const { return config_; }
  const SectorConfig& sectorConfig() const { return sectors_; }
  const VoxelMap& voxels() const { return voxels_; }
  // Probability of a voxel; 0 when the model has no such voxel.
  float probability(const CellKey& key) const;
  void setProbability(const CellKey& key, float p);
  const std::vector<ObservationSet>& sets() const { return sets_; }
  // A set's keyframe is kept when it exists and the set's true-positive estimate exceeds T_p.
  bool keyframeKept(int sector) const;
  const Keyframe* keyframe(int sector) const;
  int observations() const { return accepted_; }
  int validObservations() const;
  double groundZ() const { return ground_z_m_; }

  // Box (voxel extents) of the voxels with p > 0.5; empty when there are none.
  Aabb3 box() const;
  // Centre of mass of the voxels with p > 0.5, each weighing its log-odds (its evidence).
  Vec3 centerOfMass() const;
  bool confirmed() const;
  ObjectSummary summary() const;

  CellKey keyOf(const Vec3& W_p) const;
  Vec3 centerOf(const CellKey& key) const;
  // Box (voxel extents) of the voxels a point set falls in: a measurement's V_mask.
  Aabb3 voxelBox(const std::vector<Vec3f>& W_points) const;

 private:
  int sectorFor(const Vec3& W_from) const;
  float clampP(double p) const;

  int id_;
  std::string label_;
  ObjectModelConfig config_;
  SectorConfig sectors_;
  VoxelMap voxels_;
  std::vector<ObservationSet> sets_;
  int accepted_ = 0;
  // Positions of the accepted observations, one per cell of kFromCell_m (ObjectSummary). Which
  // sector each lies in is decided against the model's box when a summary is made: observed
  // while the model was a part of the object, a position may lie in another sector of the whole.
  static constexpr double kFromCell_m = 0.1;
  static constexpr std::size_t kMaxFrom = 4096;
  struct ObservedFrom {
    Vec3 W_from;
    int area_px;  // largest mask among the accepted observations from this cell
    TimeNs stamp;
  };
  std::vector<ObservedFrom> observed_from_;
  std::unordered_map<CellKey, std::size_t, CellKeyHash> observed_from_cells_;
  void noteObservedFrom(const ObservedFrom& o);
  double ground_z_m_ = 0.0;
  int misses_ = 0;
  bool rejected_ = false;
  std::uint64_t sectors_since_rejected_ = 0;  // bit m: accepted from sector m since rejected
};

}  // namespace vantage::mapping
