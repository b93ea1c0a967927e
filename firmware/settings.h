// The configuration of one vantage run: a mission file (config/missions/*.yaml) that names a
// robot profile (config/robots/<name>.yaml), plus --set overrides. One struct per component;
// each is read and checked by the config loader (firmware/config/config.h).
#pragma once

#include <string>
#include <vector>

#include "core/common/config_fields.h"
#include "core/control/path_follower.h"
#include "core/geometry/sectors.h"
#include "core/planning/planner.h"
#include "core/planning/saesm.h"
#include "core/robot/profile.h"
#include "firmware/dds/dds_node.h"
#include "firmware/mission/pipeline.h"
#include "tools/sim/simulator.h"

namespace vantage {

struct MissionSettings {
  std::string name = "mission";
  std::string platform = "sim";  // sim (lockstep, in-process simulator) | hil | robot
  double max_mission_time_s = 1800;
  // The planner's "no active region remains" ends the mission only once the map holds this many
  // scans: a robot whose first scans come late (no pose yet, a loaded computer) has a map with
  // no frontier at all, which is not a finished one.
  int min_scans_to_complete = 20;
  // The mission fails when the robot stays within stuck_radius_m of one place this long while
  // it explores (0 = never). The default missions stay at most 49 s in one place; a Husky wedged
  // between two low obstacles stayed there for good.
  double stuck_timeout_s = 300;
  double stuck_radius_m = 0.5;

  template <class V>
  void visit(V& v) {
    v.field("name", name, "mission name (default output folder out/<name>)");
    v.field("platform", platform, "where sensors and base come from",
            cfg::Choices{"sim", "hil", "robot"});
    v.field("max_mission_time_s", max_mission_time_s, "the mission fails after this long",
            cfg::Range{1, 86400}, "s");
    v.field("min_scans_to_complete", min_scans_to_complete,
            "scans the map must hold before exploration can be complete", cfg::Range{0, 1e6}, "");
    v.field("stuck_timeout_s", stuck_timeout_s,
            "the mission fails when the robot stays in one place this long (0 = never)",
            cfg::Range{0, 86400}, "s");
    v.field("stuck_radius_m", stuck_radius_m, "how far the robot must move to count as moving",
            cfg::Range{0.01, 100}, "m");
  }
};

// Real-time attributes of one scheduler thread (ignored in lockstep).
struct ThreadSettings {
  int priority = 0;  // SCHED_FIFO 1..99; 0 = normal policy
  int cpu = -1;      // pin to CPU; -1 = any

  template <class V>
  void visit(V& v) {
    v.field("priority", priority, "SCHED_FIFO priority (0 = normal policy)", cfg::Range{0, 99}, "");
    v.field("cpu", cpu, "CPU to pin the thread to (-1 = any)", cfg::Range{-1, 1023}, "");
  }
};

// Rate and budget of one task of the table (firmware/task_table.cpp has the defaults).
struct TaskSettings {
  double rate_hz = 0;      // periodic tasks; 0 = keep the table's value
  double budget_ms = 0;    // 0 = keep the table's value
  double latency_ms = -1;  // < 0 = keep the table's value

  template <class V>
  void visit(V& v) {
    v.field("rate_hz", rate_hz, "task rate (0 = table default)", cfg::Range{0, 10000}, "Hz");
    v.field("budget_ms", budget_ms, "execution budget (0 = table default)", cfg::Range{0, 10000},
            "ms");
    v.field("latency_ms", latency_ms, "lockstep output latency (-1 = table default)",
            cfg::Range{-1, 10000}, "ms");
  }
};

struct SchedulerSettings {
  std::string clock = "";  // "" = lockstep for platform sim, realtime otherwise
  double tick_hz = 1000;
  double stall_timeout_s = 120;
  ThreadSettings lidar, camera, io, mapping, planning, safety, sim, simcam, main;
  TaskSettings ouster_rx, cam_rx, odom_rx, mapping_task, planning_task, safety_task, status,
      watchdog;

  template <class V>
  void visit(V& v) {
    v.field("clock", clock, "lockstep | realtime ('' = by platform)",
            cfg::Choices{"", "lockstep", "realtime"});
    v.field("tick_hz", tick_hz, "lockstep time quantum", cfg::Range{10, 100000}, "Hz");
    v.field("stall_timeout_s", stall_timeout_s, "lockstep: a tick longer than this aborts",
            cfg::Range{0.1, 3600}, "s");
    v.section("thread_lidar", lidar);
    v.section("thread_camera", camera);
    v.section("thread_io", io);
    v.section("thread_mapping", mapping);
    v.section("thread_planning", planning);
    v.section("thread_safety", safety);
    v.section("thread_sim", sim);
    v.section("thread_simcam", simcam);
    v.section("thread_main", main);
    v.section("ouster_rx", ouster_rx);
    v.section("cam_rx", cam_rx);
    v.section("odom_rx", odom_rx);
    v.section("mapping", mapping_task);
    v.section("planning", planning_task);
    v.section("safety", safety_task);
    v.section("status", status);
    v.section("watchdog", watchdog);
  }
};

// The safety task (100 Hz): SAESM, path following, the stops.
struct SafetySettings {
  double lidar_timeout_ms = 400;   // stop when the newest scan is older than this
  double odom_timeout_ms = 200;    // stop when the newest odometry is older than this
  double stop_margin_m = 0.05;     // obstacle stop: body + this along the motion (the planner
                                   // keeps the full safe distance; this is the last resort)
  double blocked_replan_s = 1.0;   // blocked this long: drop the path, SAESM explores again
  double no_progress_s = 8.0;      // executing without getting nearer the goal (or moving away
                                   // 0.3 m) this long: a pseudo-collision, as when blocked
  double slow_margin_m = 0.5;      // occupied cells this close to the body: the slow speed
  double stop_lookahead_s = 0.6;   // how far ahead along the motion the body is checked
  double unknown_speed_mps = 0.0;  // speed cap where the path is unverified (0 = slow profile)
  // Where turning on the spot towards a path that leads off behind is blocked, drive the path
  // backwards instead of escaping (on in warehouse.yaml; the office loses sectors with it).
  bool back_along_path = false;
  control::FollowerConfig follower;
  planning::SaesmConfig saesm;

  template <class V>
  void visit(V& v) {
    v.field("lidar_timeout_ms", lidar_timeout_ms, "stop when the LiDAR is older than this",
            cfg::Range{50, 10000}, "ms");
    v.field("odom_timeout_ms", odom_timeout_ms, "stop when odometry is older than this",
            cfg::Range{10, 10000}, "ms");
    v.field("stop_margin_m", stop_margin_m, "obstacle stop margin around the body",
            cfg::Range{0, 1}, "m");
    v.field("slow_margin_m", slow_margin_m,
            "obstacles this close to the body limit the speed to linear_speed_min_mps",
            cfg::Range{0, 5}, "m");
    v.field("no_progress_s", no_progress_s, "executing without progress this long recovers",
            cfg::Range{1, 600}, "s");
    v.field("back_along_path", back_along_path,
            "a robot that cannot turn towards a path leading off behind it drives it backwards");
    v.field("blocked_replan_s", blocked_replan_s,
            "time blocked by the obstacle stop before the path is dropped", cfg::Range{0.05, 60},
            "s");
    v.field("stop_lookahead_s", stop_lookahead_s, "time ahead the body is checked along the motion",
            cfg::Range{0, 5}, "s");
    v.field("unknown_speed_mps", unknown_speed_mps,
            "speed cap on unverified path parts (0 = the profile's slow speed)", cfg::Range{0, 5},
            "m/s");
    v.section("follower", follower);
    v.section("saesm", saesm);
  }
};

struct OutputSettings {
  double checkpoint_period_s = 30;  // maps and logs are rewritten atomically this often
  bool report = true;               // report.html (with the cloud renders)
  double topdown_px_per_m = 20;
  double trajectory_rate_hz = 10;

  template <class V>
  void visit(V& v) {
    v.field("checkpoint_period_s", checkpoint_period_s, "checkpoint period (0 = only at the end)",
            cfg::Range{0, 3600}, "s");
    v.field("report", report, "write report.html");
    v.field("topdown_px_per_m", topdown_px_per_m,
            "top-down map scale (at least; small sites are drawn larger)", cfg::Range{1, 200},
            "px/m");
    v.field("trajectory_rate_hz", trajectory_rate_hz, "trajectory.csv rate", cfg::Range{0.1, 100},
            "Hz");
  }
};

// Real sensors (platform hil | robot).
struct HardwareSettings {
  std::string ouster_metadata;  // metadata JSON of the sensor (file); required on a robot
  std::string ouster_bind = "0.0.0.0";
  int ouster_lidar_port = 7502;
  int ouster_imu_port = 7503;
  std::string camera_source = "dds";  // dds | a video file, image sequence or stream URL
  // dds: instance detections on rt/detections (vantage_msgs/Detections, e.g. from a YOLOv8-seg
  // node), each paired with the camera frame of the same stamp; a frame whose detections have
  // not come within detections_wait_s goes on without any. none: frames carry no detections.
  std::string detections = "dds";
  double detections_wait_s = 0.5;

  template <class V>
  void visit(V& v) {
    v.field("ouster_metadata", ouster_metadata, "Ouster metadata JSON file");
    v.field("ouster_bind", ouster_bind, "address the lidar UDP socket binds to");
    v.field("ouster_lidar_port", ouster_lidar_port, "lidar UDP port", cfg::Range{1, 65535}, "");
    v.field("ouster_imu_port", ouster_imu_port, "IMU UDP port", cfg::Range{1, 65535}, "");
    v.field("camera_source", camera_source, "dds or an OpenCV VideoCapture source");
    v.field("detections", detections, "dds (rt/detections, paired by stamp) or none");
    v.field("detections_wait_s", detections_wait_s,
            "longest a camera frame waits for its detections", cfg::Range{0, 10}, "s");
  }
};

struct VantageConfig {
  std::uint64_t seed = 1;
  // The mission settings of §V-A, each set once here and handed to every component that
  // needs it (setting a component's own copy to something else is an error).
  double resolution_m = 0.1;
  double effective_range_m = 8.0;
  double safe_distance_m = 0.1;
  SectorConfig sectors;
  MissionSettings mission;
  RobotProfile robot;
  SchedulerSettings scheduler;
  MappingSettings mapping;
  planning::PlannerConfig planning;
  SafetySettings safety;
  sim::SimConfig sim;
  dds::DdsConfig dds;
  OutputSettings output;
  HardwareSettings hardware;
  bool planning_bounds_set = false;  // planning.grid.bounds given in the file (else: the world's)

  template <class V>
  void visit(V& v) {
    v.field("seed", seed, "seed of every random generator", cfg::Range{0, 9.007e15}, "");
    v.field("resolution_m", resolution_m, "occupancy, object model and ground-truth voxel",
            cfg::Range{0.02, 1}, "m");
    v.field("effective_range_m", effective_range_m, "effective LiDAR mapping range",
            cfg::Range{0.5, 200}, "m");
    v.field("safe_distance_m", safe_distance_m, "safe distance around the body", cfg::Range{0, 2},
            "m");
    v.section("sectors", sectors);
    v.section("mission", mission);
    v.section("robot", robot);
    v.section("scheduler", scheduler);
    v.section("mapping", mapping);
    v.section("planning", planning);
    v.section("safety", safety);
    v.section("sim", sim);
    v.section("dds", dds);
    v.section("output", output);
    v.section("hardware", hardware);
  }
};

namespace cfg {
class Source;
}
// Hands the mission-wide settings (resolution, effective range, safe distance, sectors, seed,
// robot) to every component, in the YAML tree before it is loaded; throws cfg::Error when a
// component's copy was set differently.
void deriveMissionSettings(cfg::Source& src);

// Loads a mission file: a `robot: <name>` reference is replaced by config/robots/<name>.yaml
// (searched next to the mission's config/ folder), then overrides ("a.b=v") apply. Overrides
// of the reference itself (robot=husky) apply before it is resolved. Throws cfg::Error.
VantageConfig loadVantageConfig(const std::string& file, const std::vector<std::string>& overrides,
                                std::string* effective_yaml = nullptr);

}  // namespace vantage
