#include "firmware/mission/mission.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "core/control/path_follower.h"
#include "core/planning/footprint.h"
#include "drivers/ouster/metadata.h"
#include "drivers/ouster/scan_assembler.h"
#include "firmware/mission/events.h"
#include "firmware/mission/mission_state.h"
#include "firmware/mission/outputs.h"
#include "firmware/mission/pipeline.h"
#include "firmware/task_table.h"
#include "firmware/watchdog.h"
#include "scheduler/scheduler.h"

namespace vantage {
namespace fs = std::filesystem;

namespace {

sched::TimeNs budgetOf(const TaskRow& row, const TaskSettings& s) {
  const double us = s.budget_ms > 0 ? s.budget_ms * 1000.0 : row.budget_us;
  return static_cast<sched::TimeNs>(us * 1000.0);
}

double rateOf(const TaskRow& row, const TaskSettings& s) {
  return s.rate_hz > 0 ? s.rate_hz : row.rate_hz;
}

}  // namespace

struct Mission::Impl {
  VantageConfig cfg;
  MissionOptions opt;
  std::string out_dir;
  EventLog events;
  Watchdog watchdog;

  // Platform: the simulator (sim) — hil/robot sources live in firmware/mission/realtime.*.
  std::unique_ptr<sim::Simulator> sim;
  const sim::GroundTruth* gt = nullptr;

  // Components, each owned by one task.
  ouster::Metadata meta;
  std::unique_ptr<ouster::ScanAssembler> assembler;        // ouster_rx
  std::unique_ptr<MappingPipeline> pipeline;               // mapping
  std::unique_ptr<planning::Planner> planner;              // planning
  std::unique_ptr<planning::Saesm> saesm;                  // safety
  std::unique_ptr<control::PathFollower> follower;         // safety
  planning::BodyBox body;

  // Channels.
  sched::BoundedQueue<Packet> packets{"packets", 16384};
  sched::BoundedQueue<std::shared_ptr<const LidarScan>> scans{"scans", 8};
  sched::BoundedQueue<std::shared_ptr<const FrameIn>> frames_raw{"frames_raw", 4};
  sched::BoundedQueue<std::shared_ptr<const FrameIn>> frames{"frames", 4};
  sched::BoundedQueue<Odometry> odom_raw{"odom_raw", 2048};
  sched::BoundedQueue<Odometry> odom_map{"odom_map", 4096};
  sched::Latest<Odometry> odom{"odom"};
  sched::Latest<TimeNs> last_scan{"last_scan"};
  sched::Latest<MapSnapshot> map{"map"};
  sched::Latest<VpStatus> vp{"vp"};
  sched::Latest<std::size_t> known_observable{"known_observable"};
  sched::Latest<planning::Plan> plan{"plan"};
  sched::Latest<SafetyStatus> safety{"safety"};
  sched::Latest<VelocityCommand> cmd{"cmd"};
  sched::Latest<SimStatus> sim_status{"sim_status"};
  sched::Latest<Progress> progress{"progress"};

  // Task-private state.
  TimeNs sim_prev_t = -1;
  std::vector<std::vector<std::uint8_t>> packet_buf;
  std::uint64_t map_version_seen = 0;
  std::size_t known_observable_count = 0;
  VpStatus vp_state;
  std::uint64_t last_plan_seq = 0;
  VelocityCommand last_cmd;
  std::string last_stop;
  TimeNs blocked_since = -1;

  // The body (plus the stop margin) swept along a command over the stop lookahead: the first
  // occupied cell it meets in the newest map.
  std::optional<mapping::CellKey> sweepHits(const mapping::OccupancyMap& map, const Pose2& pose,
                                            const VelocityCommand& u) const {
    if (std::abs(u.v_mps) < 1e-3 && std::abs(u.w_radps) < 1e-3) return std::nullopt;
    const double horizon = cfg.safety.stop_lookahead_s;
    const int steps = 6;
    for (int k = 1; k <= steps; ++k) {
      const double t = horizon * k / steps;
      Pose2 q = pose;
      const double yaw = pose.yaw + u.w_radps * t;
      q.x += u.v_mps * t * std::cos(0.5 * (pose.yaw + yaw));
      q.y += u.v_mps * t * std::sin(0.5 * (pose.yaw + yaw));
      q.yaw = yaw;
      auto hit = planning::bodyHitsOccupied(map, q, body, cfg.safety.stop_margin_m,
                                            cfg.safety.saesm.floor_z_m);
      if (hit) return hit;
    }
    return std::nullopt;
  }
  TimeNs last_odom_stamp = -1;
  std::uint64_t odom_rejected = 0;
  std::vector<TrajectoryRow> trajectory;  // status task
  double path_length_m = 0;
  bool have_prev_pose = false;
  Vec3 prev_pose = Vec3::Zero();
  std::string mission_state = "idle";
  std::string failure;
  TimeNs complete_time = -1;
  TimeNs next_checkpoint = 0;
  std::atomic<bool> finished{false};

  void log(TimeNs t, const char* source, const std::string& text) {
    events.add(t, source, text);
    spdlog::debug("{:.3f} {} {}", toSec(t), source, text);
  }

  void setupSim();
  void buildTable(sched::Scheduler& s);
  void taskSimWorld(sched::TickContext& c);
  void taskSimCamera(sched::TickContext& c);
  void taskOusterRx(sched::TickContext& c);
  void taskCamRx(sched::TickContext& c);
  void taskOdomRx(sched::TickContext& c);
  void taskMapping(sched::TickContext& c);
  void taskPlanning(sched::TickContext& c);
  void taskSafety(sched::TickContext& c);
  void taskStatus(sched::TickContext& c, sched::Scheduler& s);
  void taskWatchdog(sched::TickContext& c, sched::Scheduler& s);
  OutputInputs outputInputs(const sched::Scheduler& s, TimeNs end, double wall_s);
};

Mission::Mission(const VantageConfig& config, MissionOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->cfg = config;
  impl_->opt = std::move(options);
  impl_->out_dir = impl_->opt.out_dir.empty() ? "out/" + config.mission.name : impl_->opt.out_dir;
}

Mission::~Mission() = default;

void Mission::Impl::setupSim() {
  sim = std::make_unique<sim::Simulator>(cfg.sim, cfg.seed);
  const auto t0 = std::chrono::steady_clock::now();
  gt = &sim->groundTruth();
  const double gt_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("ground truth: {} observable voxels, {} objects, {} expected sectors ({} in {:.1f} s)",
               gt->observable.size(), gt->objects.size(), gt->expectedSectors(),
               gt->from_cache ? "cache" : "computed", gt_s);
  meta = ouster::parseMetadata(sim->lidarMetadataJson());
  vp_state.expected = gt->expectedSectors();
}

MissionResult Mission::run() {
  Impl& m = *impl_;
  VantageConfig& cfg = m.cfg;
  if (cfg.mission.platform != "sim") {
    throw std::runtime_error("platform '" + cfg.mission.platform +
                             "' needs the realtime drivers: run with platform: sim here, or see "
                             "README 'Running on a robot'");
  }
  fs::create_directories(m.out_dir);
  m.setupSim();
  // The exploration volume V (§III-B) is the simulated building's, unless the mission says.
  if (!m.cfg.planning_bounds_set) {
    const Aabb3& b = m.sim->world().bounds();
    auto& pb = m.cfg.planning.grid.bounds;
    pb.min_x_m = b.min.x() - 0.5;
    pb.min_y_m = b.min.y() - 0.5;
    pb.max_x_m = b.max.x() + 0.5;
    pb.max_y_m = b.max.y() + 0.5;
    pb.min_z_m = std::min(-0.2, b.min.z());
    pb.max_z_m = b.max.z() + 0.2;
  }
  m.assembler = std::make_unique<ouster::ScanAssembler>(m.meta);
  m.pipeline = std::make_unique<MappingPipeline>(cfg.mapping, cfg.robot, cfg.sectors);
  m.planner = std::make_unique<planning::Planner>(cfg.planning, cfg.robot, cfg.sim.camera.model,
                                                  cfg.resolution_m);
  m.saesm = std::make_unique<planning::Saesm>(cfg.safety.saesm, cfg.robot);
  m.follower = std::make_unique<control::PathFollower>(cfg.safety.follower, cfg.robot);
  m.body = planning::BodyBox::of(cfg.robot, cfg.safety.saesm.obstacle_min_height_m);

  const std::string clock = cfg.scheduler.clock.empty() ? "lockstep" : cfg.scheduler.clock;
  sched::SchedulerConfig sc;
  sc.clock = clock == "realtime" ? sched::ClockKind::Realtime : sched::ClockKind::Lockstep;
  sc.tick_hz = cfg.scheduler.tick_hz;
  sc.stall_timeout_s = cfg.scheduler.stall_timeout_s;
  sched::Scheduler s(sc);
  m.buildTable(s);

  // The progress line is an edge: a plain thread reading the status channel and the wall clock.
  const auto wall0 = std::chrono::steady_clock::now();
  const bool tty = isatty(STDOUT_FILENO);
  std::thread printer;
  if (!m.opt.quiet) {
    printer = std::thread([&m, &s, tty, wall0] {
      TimeNs last_print_t = -1;
      double last_line_wall = 0;
      while (!m.finished.load()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(250));
        auto p = m.progress.read();
        if (!p) continue;
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        const double rtf = wall > 0 ? toSec(s.now()) / wall : 0;
        char line[256];
        std::snprintf(line, sizeof line,
                      "t %7.1f s  %-9s %-10s map %5.1f %%  VP %3d/%-3d  path %6.1f m  rec %zu  "
                      "obj %zu  %.1fx",
                      toSec(p->t), p->mission_state.c_str(), p->saesm_state.c_str(),
                      100.0 * p->map_completeness, p->vp_observed, p->vp_expected,
                      p->path_length_m, p->recoveries, p->objects, rtf);
        if (tty) {
          std::printf("\r%s\033[K", line);
          std::fflush(stdout);
        } else if (wall - last_line_wall >= 10.0 && p->t != last_print_t) {
          std::printf("%s\n", line);
          std::fflush(stdout);
          last_line_wall = wall;
          last_print_t = p->t;
        }
      }
      if (tty) std::printf("\n");
    });
  }

  m.watchdog.ready("mission " + cfg.mission.name + " running");
  m.log(0, "mission", "idle -> exploring: mission " + cfg.mission.name + " on " + cfg.robot.name);
  m.mission_state = "exploring";
  const TimeNs until =
      m.opt.duration_s > 0 ? fromSec(m.opt.duration_s)
                           : fromSec(cfg.mission.max_mission_time_s) + kNsPerSec;
  const std::string reason = s.run(until);
  const TimeNs end = s.now();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  m.finished.store(true);
  if (printer.joinable()) printer.join();

  if (m.mission_state == "exploring") {
    // The run ended without the status task deciding: a fault, a stall or the time limit.
    if (!reason.empty() && reason.rfind("task '", 0) == 0) {
      m.mission_state = "failed";
      m.failure = reason;
    } else if (reason.rfind("lockstep stall", 0) == 0) {
      m.mission_state = "failed";
      m.failure = reason;
    } else if (m.opt.duration_s > 0) {
      m.mission_state = "aborted";
      m.failure = "--duration-s " + std::to_string(m.opt.duration_s) + " reached";
    } else {
      m.mission_state = "failed";
      m.failure = "max_mission_time_s (" + std::to_string(cfg.mission.max_mission_time_s) +
                  " s) passed";
    }
    m.log(end, "mission", "exploring -> " + m.mission_state + ": " + m.failure);
  }
  m.watchdog.stopping(m.mission_state);

  MissionResult r;
  r.status = m.mission_state;
  r.failure = m.failure;
  r.out_dir = m.out_dir;
  r.summary = writeOutputs(m.outputInputs(s, end, wall_s));
  return r;
}

void Mission::Impl::buildTable(sched::Scheduler& s) {
  const SchedulerSettings& ss = cfg.scheduler;
  const std::map<std::string, const ThreadSettings*> thread_cfg = {
      {"lidar", &ss.lidar},       {"camera", &ss.camera}, {"io", &ss.io},
      {"mapping", &ss.mapping},   {"planning", &ss.planning}, {"safety", &ss.safety},
      {"main", &ss.main},         {"sim", &ss.sim},           {"simcam", &ss.simcam}};
  for (const ThreadRow& t : threadTable()) {
    const ThreadSettings* ts = thread_cfg.at(t.name);
    s.addThread({t.name, ts->priority > 0 ? ts->priority : t.priority, ts->cpu});
  }
  const std::map<std::string, const TaskSettings*> task_cfg = {
      {"ouster_rx", &ss.ouster_rx}, {"cam_rx", &ss.cam_rx},   {"odom_rx", &ss.odom_rx},
      {"mapping", &ss.mapping_task}, {"planning", &ss.planning_task}, {"safety", &ss.safety_task},
      {"status", &ss.status},       {"watchdog", &ss.watchdog}};
  static const TaskSettings kNone;
  auto add = [&](const TaskRow& row, sched::ChannelBase* on,
                 std::function<void(sched::TickContext&)> fn) {
    auto it = task_cfg.find(row.name);
    const TaskSettings& ts = it == task_cfg.end() ? kNone : *it->second;
    sched::TaskSpec t;
    t.name = row.name;
    t.thread = row.thread;
    t.trigger = row.trigger == TaskTrigger::OnData ? sched::Trigger::OnData
                                                   : sched::Trigger::Periodic;
    t.rate_hz = rateOf(row, ts);
    t.on = on;
    t.budget_ns = budgetOf(row, ts);
    const double latency_ms = ts.latency_ms >= 0 ? ts.latency_ms : row.latency_ms;
    t.latency_ns = static_cast<sched::TimeNs>(latency_ms * 1e6);
    t.fn = std::move(fn);
    s.addTask(std::move(t));
  };
  // Channels in a fixed commit order.
  for (sched::ChannelBase* c : std::initializer_list<sched::ChannelBase*>{
           &packets, &scans, &frames_raw, &frames, &odom_raw, &odom_map, &odom, &last_scan, &map,
           &vp, &known_observable, &plan, &safety, &cmd, &sim_status, &progress}) {
    s.addChannel(*c);
  }
  // Simulator first: its outputs of a tick are the sensors' inputs of the next.
  for (const TaskRow& row : simTaskTable()) {
    TaskRow r = row;
    if (std::string(row.name) == "sim_camera") r.rate_hz = cfg.sim.camera.rate_hz;
    if (std::string(row.name) == "sim_world") add(r, nullptr, [this](auto& c) { taskSimWorld(c); });
    if (std::string(row.name) == "sim_camera") add(r, nullptr, [this](auto& c) { taskSimCamera(c); });
  }
  for (const TaskRow& row : taskTable()) {
    const std::string n = row.name;
    if (n == "ouster_rx") add(row, &packets, [this](auto& c) { taskOusterRx(c); });
    if (n == "cam_rx") add(row, &frames_raw, [this](auto& c) { taskCamRx(c); });
    if (n == "odom_rx") add(row, &odom_raw, [this](auto& c) { taskOdomRx(c); });
    if (n == "mapping") add(row, &scans, [this](auto& c) { taskMapping(c); });
    if (n == "planning") add(row, nullptr, [this](auto& c) { taskPlanning(c); });
    if (n == "safety") add(row, nullptr, [this](auto& c) { taskSafety(c); });
    if (n == "status") add(row, nullptr, [this, &s](auto& c) { taskStatus(c, s); });
    if (n == "watchdog") add(row, nullptr, [this, &s](auto& c) { taskWatchdog(c, s); });
  }
}

void Mission::Impl::taskSimWorld(sched::TickContext& c) {
  auto cmd_now = cmd.read();
  const VelocityCommand u = cmd_now ? *cmd_now : VelocityCommand{};
  sim->step(c.now, u);
  Odometry o = sim->odometry();
  o.stamp = c.now;
  odom_raw.push(o);
  if (sim_prev_t >= 0) {
    packet_buf.clear();
    sim->lidarPackets(sim_prev_t, c.now, packet_buf);
    for (auto& p : packet_buf) packets.push(std::move(p));
  }
  sim_prev_t = c.now;
  SimStatus st;
  st.stamp = c.now;
  st.T_W_B = sim->groundTruthPose();
  for (const auto& e : sim->takeCollisions()) {
    log(c.now, "sim", "collision: " + describeCollision(e));
    st.last_collision = describeCollision(e);
  }
  st.collisions = sim->collisionCount();
  sim_status.write(std::move(st));
}

void Mission::Impl::taskSimCamera(sched::TickContext& c) {
  // Runs beside sim_world (another thread): render at the previous physics step, whose pose is
  // certainly in the robot's history, so the frame is the same however the threads interleave.
  const TimeNs physics_dt = static_cast<TimeNs>(1e9 / findTask("sim_world")->rate_hz);
  if (c.now < physics_dt) return;
  auto out = sim->camera(c.now - physics_dt);
  auto f = std::make_shared<FrameIn>();
  f->frame = std::move(out.frame);
  f->detections = std::move(out.detections);
  frames_raw.push(std::move(f));
}

void Mission::Impl::taskOusterRx(sched::TickContext& c) {
  std::vector<Packet> batch;
  packets.drain(batch);
  for (const auto& p : batch) assembler->addPacket(p);
  while (auto scan = assembler->popScan()) {
    if (!scan->column_time_ns.empty()) last_scan.write(scan->column_time_ns.back());
    scans.push(std::make_shared<const LidarScan>(std::move(*scan)));
  }
  (void)c;
}

void Mission::Impl::taskCamRx(sched::TickContext& c) {
  std::vector<std::shared_ptr<const FrameIn>> batch;
  frames_raw.drain(batch);
  for (auto& f : batch) frames.push(std::move(f));
  (void)c;
}

void Mission::Impl::taskOdomRx(sched::TickContext& c) {
  std::vector<Odometry> batch;
  odom_raw.drain(batch);
  for (const auto& o : batch) {
    const bool finite = o.T_W_B.matrix().allFinite() && o.B_v.allFinite() && o.B_w.allFinite();
    if (!finite || o.stamp <= last_odom_stamp) {
      if (odom_rejected++ < 5) {
        log(c.now, "driver", finite ? "odometry rejected: time went backwards"
                                    : "odometry rejected: NaN/Inf pose");
      }
      continue;
    }
    last_odom_stamp = o.stamp;
    odom_map.push(o);
    odom.write(o);
  }
}

void Mission::Impl::taskMapping(sched::TickContext& c) {
  std::vector<Odometry> poses;
  odom_map.drain(poses);
  for (const auto& o : poses) pipeline->addOdometry(o);
  std::vector<std::shared_ptr<const FrameIn>> fr;
  frames.drain(fr);
  for (const auto& f : fr) pipeline->addFrame(f->frame, f->detections);
  std::vector<std::shared_ptr<const LidarScan>> sc;
  scans.drain(sc);
  for (const auto& s : sc) pipeline->addScan(*s);

  // Valid detections taken from inside an observation space mark that sector observed.
  if (gt) {
    bool changed = false;
    for (const auto& z : pipeline->takeMeasurements()) {
      if (z.track_id < 0) continue;
      for (const auto& o : gt->objects) {
        if (o.instance != z.track_id) continue;
        const Vec3 from = z.W_from();
        const int sector = observationSector(o.W_box, Vec2(from.x(), from.y()), cfg.sectors);
        if (sector >= 0 && o.sector_expected[sector] &&
            vp_state.observed.insert({o.instance, sector}).second) {
          log(c.now, "mapping",
              "sector " + std::to_string(sector) + " of " + o.label + " " + o.name + " observed");
          changed = true;
        }
      }
    }
    if (changed) vp.write(vp_state);
    // Live map completeness from the change journal.
    std::vector<mapping::CellChange> changes;
    const auto& occ = pipeline->occupancy();
    if (occ.changesSince(map_version_seen, changes)) {
      for (const auto& ch : changes) {
        const bool was = ch.before != mapping::Occupancy::Unknown;
        const bool is = ch.after != mapping::Occupancy::Unknown;
        if (was != is && gt->observable.contains(ch.key)) {
          known_observable_count += is ? 1 : -1;
        }
      }
    }
    map_version_seen = occ.version();
    known_observable.write(known_observable_count);
  }
  map.write(pipeline->snapshot(c.now));
}

void Mission::Impl::taskPlanning(sched::TickContext& c) {
  auto snap = map.read();
  auto o = odom.read();
  if (!snap || !o || !snap->occupancy) return;
  planning::PlanInput in;
  in.map = snap->occupancy.get();
  in.objects = snap->objects;
  in.robot = toPose2(o->T_W_B);
  in.stamp = c.now;
  planning::Plan p = planner->plan(in);
  for (const auto& e : p.events) log(c.now, "planning", e.what + ": " + e.reason);
  plan.write(std::move(p));
}

void Mission::Impl::taskSafety(sched::TickContext& c) {
  const double dt = 1.0 / rateOf(*findTask("safety"), cfg.scheduler.safety_task);
  SafetyStatus st;
  st.stamp = c.now;
  auto o = odom.read();
  auto snap = map.read();
  auto scan_t = last_scan.read();
  auto hold = [&](const std::string& why) {
    st.hold = true;
    st.stop = why;
    st.cmd = control::limitCommand({c.now, 0, 0}, last_cmd, cfg.robot, dt);
    if (why != last_stop && !why.empty()) log(c.now, "safety", "stop: " + why);
    last_stop = why;
  };
  if (!o || !snap || !snap->occupancy) {
    hold("waiting for odometry and a map");
  } else if (c.now - o->stamp > static_cast<TimeNs>(cfg.safety.odom_timeout_ms * 1e6)) {
    hold("odometry is " + std::to_string((c.now - o->stamp) / kNsPerMs) + " ms old");
  } else if (!scan_t || c.now - *scan_t > static_cast<TimeNs>(cfg.safety.lidar_timeout_ms * 1e6)) {
    hold(scan_t ? "LiDAR is " + std::to_string((c.now - *scan_t) / kNsPerMs) + " ms old"
                : "no LiDAR scan yet");
  } else {
    auto p = plan.read();
    if (p && p->sequence != last_plan_seq) {
      saesm->onPlan(*p);
      last_plan_seq = p->sequence;
    }
    const Pose2 pose = toPose2(o->T_W_B);
    planning::SaesmOutput out = saesm->update(c.now, pose, *snap->occupancy);
    for (const auto& e : out.events) {
      log(c.now, "safety",
          std::string(planning::toString(e.from)) + " -> " + planning::toString(e.to) + ": " +
              e.reason);
    }
    st.state = out.state;
    st.recoveries = saesm->recoveries();
    st.exploration_complete = out.exploration_complete;
    st.path = out.path;
    st.reverse = out.reverse;
    if (out.path != follower->path() || out.reverse != follower->reverse()) {
      if (out.path.empty()) {
        follower->clear();
      } else {
        follower->setPath(out.path, out.reverse);
      }
    }
    if (out.hold || out.path.empty()) {
      hold("");
    } else {
      // Never faster than what stops the robot within the verified-free distance ahead.
      const double a = cfg.robot.linear_accel_mps2;
      const double ahead = std::max(0.0, out.free_distance_m - out.progress_m);
      double limit = std::sqrt(2.0 * a * std::max(0.0, ahead - 0.05));
      limit = std::max(limit, cfg.safety.unknown_speed_mps > 0 ? cfg.safety.unknown_speed_mps
                                                               : 0.3 * cfg.robot.linear_speed_min_mps);
      const control::FollowResult fr = follower->step(pose, last_cmd, dt, limit);
      st.cmd = fr.cmd;
      st.hold = false;
      // Last resort: the body, a safe distance larger, along the commanded motion must not meet
      // an occupied cell of the newest map. Turning in place is still allowed if it is clear.
      std::optional<mapping::CellKey> hit = sweepHits(*snap->occupancy, pose, st.cmd);
      if (hit) {
        // Turning on the spot towards the path may still be clear: the follower realigns.
        VelocityCommand turn{c.now, 0.0, st.cmd.w_radps};
        if (std::abs(turn.w_radps) > 1e-3 && !sweepHits(*snap->occupancy, pose, turn)) {
          st.cmd = control::limitCommand(turn, last_cmd, cfg.robot, dt);
        } else {
          const Vec3 w = snap->occupancy->centerOf(*hit);
          char b[128];
          std::snprintf(b, sizeof b, "obstacle at (%.2f, %.2f, %.2f) within the safe distance",
                        w.x(), w.y(), w.z());
          hold(b);
          if (blocked_since < 0) blocked_since = c.now;
          if (c.now - blocked_since > static_cast<TimeNs>(cfg.safety.blocked_replan_s * 1e9)) {
            if (auto e = saesm->pathBlocked(c.now, b)) {
              log(c.now, "safety",
                  std::string(planning::toString(e->from)) + " -> " +
                      planning::toString(e->to) + ": " + e->reason);
            }
            follower->clear();
            blocked_since = -1;
          }
        }
      } else {
        blocked_since = -1;
        last_stop.clear();
      }
    }
  }
  last_cmd = st.cmd;
  cmd.write(st.cmd);
  safety.write(std::move(st));
}

void Mission::Impl::taskStatus(sched::TickContext& c, sched::Scheduler& s) {
  auto o = odom.read();
  auto st = safety.read();
  auto simst = sim_status.read();
  auto snap = map.read();
  auto vps = vp.read();
  auto known = known_observable.read();
  if (simst) {
    const Vec3 p = simst->T_W_B.translation();
    if (have_prev_pose) path_length_m += (p - prev_pose).head<2>().norm();
    prev_pose = p;
    have_prev_pose = true;
  }
  const std::string saesm_state = st ? planning::toString(st->state) : "exploring";
  if (o) {
    TrajectoryRow r;
    r.t = c.now;
    r.x = o->T_W_B.translation().x();
    r.y = o->T_W_B.translation().y();
    r.z = o->T_W_B.translation().z();
    r.yaw = yawOf(o->T_W_B);
    r.v = o->B_v.x();
    r.state = mission_state == "exploring" ? saesm_state : mission_state;
    trajectory.push_back(r);
  }
  Progress pr;
  pr.t = c.now;
  pr.mission_state = mission_state;
  pr.saesm_state = saesm_state;
  pr.path_length_m = path_length_m;
  pr.recoveries = st ? st->recoveries : 0;
  pr.objects = snap ? snap->objects.size() : 0;
  pr.collisions = simst ? simst->collisions : 0;
  if (gt) {
    pr.vp_expected = vp_state.expected;
    pr.vp_observed = vps ? vps->observedExpected() : 0;
    pr.vp_completeness = pr.vp_expected > 0 ? double(pr.vp_observed) / pr.vp_expected : 1.0;
    const std::size_t obs = gt->observable.size();
    pr.map_completeness = obs > 0 && known ? double(*known) / double(obs) : 0.0;
  }
  progress.write(pr);

  if (mission_state != "exploring") return;
  if (simst && simst->collisions > 0) {
    mission_state = "failed";
    failure = "collision: " + simst->last_collision;
  } else if (st && st->exploration_complete) {
    mission_state = "complete";
    complete_time = c.now;
  } else if (c.now > fromSec(cfg.mission.max_mission_time_s)) {
    mission_state = "failed";
    failure = "max_mission_time_s (" + std::to_string(cfg.mission.max_mission_time_s) +
              " s) passed";
  }
  if (mission_state != "exploring") {
    log(c.now, "mission",
        "exploring -> " + mission_state + (failure.empty() ? ": no active region remains"
                                                            : ": " + failure));
    c.requestStop(mission_state);
  }
  (void)s;
}

void Mission::Impl::taskWatchdog(sched::TickContext& c, sched::Scheduler& s) {
  std::string why;
  const bool alive = s.alive(&why);
  char status[160];
  std::snprintf(status, sizeof status, "%s t=%.1f s", mission_state.c_str(), toSec(c.now));
  watchdog.tick(alive, alive ? status : why);
  if (!alive) log(c.now, "watchdog", "not alive: " + why);
}

OutputInputs Mission::Impl::outputInputs(const sched::Scheduler& s, TimeNs end, double wall_s) {
  OutputInputs in;
  in.cfg = &cfg;
  in.out_dir = out_dir;
  in.effective_yaml = opt.effective_yaml;
  in.status = mission_state;
  in.failure = failure;
  in.end = end;
  in.complete_time = complete_time;
  in.wall_s = wall_s;
  in.pipeline = pipeline.get();
  in.gt = gt;
  in.vp = vp_state;
  in.events = &events;
  in.trajectory = &trajectory;
  in.path_length_m = path_length_m;
  in.perf = s.perf();
  auto st = safety.read();
  in.recoveries = st ? st->recoveries : 0;
  auto simst = sim_status.read();
  in.collisions = simst ? simst->collisions : 0;
  auto p = plan.read();
  if (p) in.last_plan = *p;
  return in;
}

}  // namespace vantage
