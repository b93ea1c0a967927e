// The mapping task's pipeline (§IV-A, §IV-B): registers each LiDAR scan with the pose at every
// column's time, integrates it into the occupancy map and the dense cloud, and fuses the camera
// frames it covers into the object models. Owned by the mapping task; others see snapshots.
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "core/common/config_fields.h"
#include "core/geometry/pose_history.h"
#include "core/geometry/sectors.h"
#include "core/mapping/dense_cloud.h"
#include "core/mapping/fusion.h"
#include "core/mapping/low_obstacles.h"
#include "core/mapping/object_mapper.h"
#include "core/mapping/occupancy_map.h"
#include "core/mapping/registered_scan.h"
#include "core/robot/profile.h"
#include "core/sensors/camera_frame.h"
#include "core/sensors/lidar_scan.h"
#include "core/sensors/odometry.h"

namespace vantage {

struct MappingSettings {
  // Every ray of every sweep unless a mission asks for one per end cell
  // (occupancy.discretize: the office, for its real-time factor; see office.yaml).
  mapping::OccupancyConfig occupancy;
  mapping::DenseCloudConfig dense;
  mapping::FusionConfig fusion;
  mapping::ObjectModelConfig objects;
  mapping::LowObstacleConfig low_obstacles;  // below the occupancy map's body band
  double max_frame_wait_ms = 300;  // a frame no scan covers within this is fused with the nearest
  // The earlier sweeps that ended within this before a frame are fused with it too, with the one
  // nearest it (see mapping::fuse): 400 ms = the sim camera's 2 Hz period less one 10 Hz sweep,
  // so that every sweep's returns reach the object models once. 0 = the nearest sweep only (the
  // paper's rule, and the default): in cluttered scenes the window also grows many more
  // false-positive models (construction: 21 → 53 models, office coverage at 1500 s 92 % → 46 %,
  // from the semantic viewpoints they bring), so only the lobby mission turns it on for now.
  double fusion_window_ms = 0;
  // The low-obstacle layer and the dense cloud take each scan on a helper thread while the
  // mapping thread inserts it into the occupancy map (the three are independent: the same maps
  // come out either way). Off: on this 2-core machine it shortened the mapping thread's part
  // (p50 23.1 → 16.3 ms per sweep) but not the office mission's real-time factor (2.82× against
  // 2.86× over its first 450 s), the cores being busy anyway.
  bool parallel_insert = false;

  template <class V>
  void visit(V& v) {
    v.section("occupancy", occupancy);
    v.section("dense", dense);
    v.section("fusion", fusion);
    v.section("objects", objects);
    v.section("low_obstacles", low_obstacles);
    v.field("max_frame_wait_ms", max_frame_wait_ms,
            "longest a camera frame waits for the scan that covers its time", cfg::Range{0, 5000},
            "ms");
    v.field("fusion_window_ms", fusion_window_ms,
            "earlier sweeps that ended within this before a camera frame are fused with it too",
            cfg::Range{0, 2000}, "ms");
    v.field("parallel_insert", parallel_insert,
            "low obstacles and the dense cloud take a scan on a helper thread meanwhile");
  }
};

// What the planner and the safety task read: an immutable, consistent view.
struct MapSnapshot {
  TimeNs stamp = 0;
  std::uint64_t version = 0;  // occupancy map version
  std::shared_ptr<const mapping::OccupancyMap> occupancy;
  std::shared_ptr<const mapping::LowObstacleSet> low;  // obstacles below the body band
  std::vector<mapping::ObjectSummary> objects;
  std::uint64_t scans = 0;
};

struct PipelineCounters {
  std::uint64_t scans = 0;
  std::uint64_t incomplete_scans = 0;
  std::uint64_t points = 0;
  std::uint64_t columns_without_pose = 0;
  std::uint64_t frames = 0;
  std::uint64_t frames_fused = 0;
  std::uint64_t frames_dropped = 0;
  std::uint64_t measurements = 0;
  std::uint64_t odometry_rejected = 0;
  std::uint64_t models_rejected = 0;  // object models rejected on negative evidence
  // CPU time of the helper thread's part of the inserts (mapping.parallel_insert), which the
  // mapping task's own figures (its thread's CPU time) leave out.
  double helper_cpu_s = 0.0;
};

class MappingPipeline {
 public:
  MappingPipeline(const MappingSettings& settings, const RobotProfile& robot,
                  const SectorConfig& sectors);
  ~MappingPipeline();
  MappingPipeline(const MappingPipeline&) = delete;
  MappingPipeline& operator=(const MappingPipeline&) = delete;

  // Pose of the body; out-of-order stamps are rejected and counted.
  void addOdometry(const Odometry& odom);
  // Registers and integrates one scan, then fuses the frames it covers.
  void addScan(const LidarScan& scan);
  // Buffers a frame with its detections until a scan covers its time.
  void addFrame(const CameraFrame& frame, const DetectionFrame& detections);

  MapSnapshot snapshot(TimeNs now) const;
  const mapping::OccupancyMap& occupancy() const { return occupancy_; }
  const mapping::LowObstacleMap& lowObstacles() const { return low_; }
  const mapping::DenseCloud& dense() const { return dense_; }
  const mapping::ObjectMapper& objects() const { return objects_; }
  const PoseHistory& poses() const { return poses_; }
  const PipelineCounters& counters() const { return counters_; }
  // The measurements fused since the last call (the mission records observations with them).
  std::vector<mapping::Measurement> takeMeasurements();
  // What happened to the object models since the last call, for the event log.
  std::vector<std::string> takeNotes();

 private:
  struct PendingFrame {
    CameraFrame frame;
    DetectionFrame detections;
  };
  void fusePending(bool flush_old, TimeNs now);
  // Fuses a frame with the sweep nearest it (first) and the earlier ones of its window.
  void fuse(const PendingFrame& f, std::span<const mapping::RegisteredScan* const> sweeps);
  // The frame's negative evidence against the models it did not update (ObjectMapper), with the
  // occupancy map's line of sight.
  void noteAbsences(const PendingFrame& f, std::span<const int> updated);

  MappingSettings settings_;
  RobotProfile robot_;
  Pose3 T_B_S_;
  PoseHistory poses_;
  mapping::OccupancyMap occupancy_;
  mapping::LowObstacleMap low_;
  mapping::DenseCloud dense_;
  mapping::ObjectMapper objects_;
  std::deque<std::shared_ptr<const mapping::RegisteredScan>> recent_;
  std::deque<PendingFrame> pending_;
  std::vector<mapping::Measurement> measurements_;
  std::vector<std::string> notes_;
  PipelineCounters counters_;
  // One job at a time on a helper thread, started by the first job (so that it inherits the
  // scheduling policy and priority of the thread that runs the pipeline: the mapping thread).
  class Helper {
   public:
    ~Helper();
    void start(std::function<void()> job);
    void wait();  // rethrows what the job threw

   private:
    void loop();
    std::thread thread_;
    std::mutex mutex_;
    std::condition_variable cv_;
    std::function<void()> job_;
    bool busy_ = false, stop_ = false;
    std::exception_ptr error_;
  };
  Helper helper_;  // last: it stops before the maps its job uses go
};

}  // namespace vantage
