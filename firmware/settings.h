// The configuration of one vantage run: a mission file (config/missions/*.yaml) that names a
// robot profile (config/robots/<name>.yaml), plus --set overrides. One struct per component;
// each is read and checked by the config loader (firmware/config/config.h).
#pragma once

#include <string>
#include <vector>

#include "core/common/config_fields.h"
#include "core/robot/profile.h"

namespace vantage {

struct MissionSettings {
  std::string name = "mission";
  std::string platform = "sim";  // sim (lockstep, in-process simulator) | hil | robot
  double max_mission_time_s = 1800;
  bool return_to_start = false;

  template <class V>
  void visit(V& v) {
    v.field("name", name, "mission name (default output folder out/<name>)");
    v.field("platform", platform, "where sensors and base come from",
            cfg::Choices{"sim", "hil", "robot"});
    v.field("max_mission_time_s", max_mission_time_s, "the mission fails after this long",
            cfg::Range{1, 86400}, "s");
    v.field("return_to_start", return_to_start, "drive back to the start when complete");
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
  double rate_hz = 0;    // periodic tasks; 0 = keep the table's value
  double budget_ms = 0;  // 0 = keep the table's value

  template <class V>
  void visit(V& v) {
    v.field("rate_hz", rate_hz, "task rate (0 = table default)", cfg::Range{0, 10000}, "Hz");
    v.field("budget_ms", budget_ms, "execution budget (0 = table default)", cfg::Range{0, 10000},
            "ms");
  }
};

struct SchedulerSettings {
  std::string clock = "";  // "" = lockstep for platform sim, realtime otherwise
  double tick_hz = 1000;
  double stall_timeout_s = 120;
  ThreadSettings lidar, camera, io, mapping, planning, safety, sim, main;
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

struct VantageConfig {
  std::uint64_t seed = 1;
  MissionSettings mission;
  RobotProfile robot;
  SchedulerSettings scheduler;

  template <class V>
  void visit(V& v) {
    v.field("seed", seed, "seed of every random generator", cfg::Range{0, 9.007e15}, "");
    v.section("mission", mission);
    v.section("robot", robot);
    v.section("scheduler", scheduler);
  }
};

// Loads a mission file: a `robot: <name>` reference is replaced by config/robots/<name>.yaml
// (searched next to the mission's config/ folder), then overrides ("a.b=v") apply. Overrides
// of the reference itself (robot=husky) apply before it is resolved. Throws cfg::Error.
VantageConfig loadVantageConfig(const std::string& file, const std::vector<std::string>& overrides,
                                std::string* effective_yaml = nullptr);

}  // namespace vantage
