// The whole timing design of vantage in one table (DESIGN.md): every thread, and every task
// with its thread, trigger, rate and budget. The mission binds a body to each row; the config
// may override rates, budgets and thread attributes (scheduler: section).
#pragma once

#include <string>
#include <vector>

namespace vantage {

enum class TaskTrigger { Periodic, OnData };

struct TaskRow {
  const char* name;
  const char* thread;
  TaskTrigger trigger;
  double rate_hz;    // periodic rate, or the expected data rate of an on-data task
  double budget_us;    // 0 = none
  double latency_ms;   // lockstep: outputs visible this long after a run starts (0 = next tick)
  const char* does;
};

struct ThreadRow {
  const char* name;
  int priority;  // default SCHED_FIFO priority in realtime (0 = normal policy)
};

// clang-format off
inline const std::vector<ThreadRow>& threadTable() {
  static const std::vector<ThreadRow> t = {
      {"lidar", 60}, {"camera", 0}, {"io", 0}, {"mapping", 0}, {"planning", 0},
      {"safety", 70}, {"main", 0}, {"sim", 0}, {"simcam", 0},
  };
  return t;
}

inline const std::vector<TaskRow>& taskTable() {
  static const std::vector<TaskRow> t = {
  // ouster_rx's budget is per run: a run decodes the packets that arrived since the last one
  // (in the simulator, one 10 ms batch of ~6 packets).
  //  task         thread      trigger               rate_hz  budget_us latency_ms does
      {"ouster_rx", "lidar",    TaskTrigger::OnData,    640,     2000,   0, "decode UDP packets, assemble a scan, stamp it"},
      {"cam_rx",    "camera",   TaskTrigger::OnData,      2,    20000,   0, "panoramic frame + instance masks in"},
      {"odom_rx",   "io",       TaskTrigger::OnData,    100,      100,   0, "pose from SLAM (or sim)"},
      {"mapping",   "mapping",  TaskTrigger::OnData,     10,    60000,  80, "occupancy, dense clouds, object models (§IV-A,B)"},
      {"planning",  "planning", TaskTrigger::Periodic,    2,   100000, 200, "frontiers, PDLS, ATSP, AGC, A* (§IV-C,D)"},
      {"safety",    "safety",   TaskTrigger::Periodic,  100,     1000,   0, "SAESM, backward path check, recovery, limits, stop"},
      {"status",    "io",       TaskTrigger::Periodic,   10,     1000,   0, "status, map and path out; trajectory; lifecycle"},
      {"watchdog",  "main",     TaskTrigger::Periodic,    2,        0,   0, "sd_notify WATCHDOG=1 only while every task is alive"},
  };
  return t;
}

// Simulator tasks, present only for platform sim (lockstep), on their own thread.
inline const std::vector<TaskRow>& simTaskTable() {
  static const std::vector<TaskRow> t = {
      {"sim_world",  "sim",     TaskTrigger::Periodic,  100,        0,   0, "robot kinematics, collisions, odometry, lidar packets"},
      {"sim_camera", "simcam",  TaskTrigger::Periodic,    2,        0, 150, "render the panorama, simulated detector"},
  };
  return t;
}
// clang-format on

const TaskRow* findTask(const std::string& name);

}  // namespace vantage
