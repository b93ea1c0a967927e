#include "firmware/mission/mission.h"

#include <spdlog/spdlog.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include "core/control/path_follower.h"
#include "core/planning/footprint.h"
#include "drivers/ouster/metadata.h"
#include "drivers/ouster/scan_assembler.h"
#include "firmware/config/config.h"
#include "firmware/mission/events.h"
#include "firmware/mission/mission_state.h"
#include "firmware/mission/outputs.h"
#include "firmware/mission/pipeline.h"
#include "firmware/mission/platform_io.h"
#include "firmware/mission/safety_task.h"
#include "firmware/mission/stuck_watch.h"
#include "firmware/output/atomic_file.h"
#include "firmware/task_table.h"
#include "firmware/watchdog.h"
#include "scheduler/scheduler.h"

namespace vantage {
namespace {
std::atomic<int> g_stop_signal{0};
extern "C" void onStopSignal(int sig) { g_stop_signal.store(sig); }
}  // namespace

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

  // Platform: the in-process simulator (sim, lockstep), or real sockets and DDS (hil, robot).
  std::unique_ptr<sim::Simulator> sim;
  std::unique_ptr<PlatformIo> io;
  const sim::GroundTruth* gt = nullptr;

  // Components, each owned by one task.
  ouster::Metadata meta;
  std::unique_ptr<ouster::ScanAssembler> assembler;  // ouster_rx
  std::unique_ptr<MappingPipeline> pipeline;         // mapping
  std::unique_ptr<planning::Planner> planner;        // planning
  std::unique_ptr<SafetyController> safety_ctl;      // safety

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
  std::uint64_t offered_map_version = 0;  // newest snapshot handed to the platform (rt/vantage/map)
  std::size_t known_observable_count = 0;
  VpStatus vp_state;

  // Before the first message nothing is too old: on the realtime clock a pose published just
  // before the scheduler's epoch is stamped below 0, and it is a valid pose.
  TimeNs last_odom_stamp = std::numeric_limits<TimeNs>::min();
  std::uint64_t odom_rejected = 0;
  std::vector<TrajectoryRow> trajectory;  // status task

  // Checkpoints: every output.checkpoint_period_s the status task hands the log, trajectory
  // and newest map snapshot to this writer thread, which rewrites them atomically (so a kill -9
  // or power loss leaves the last checkpoint, never a torn file).
  struct Checkpoint {
    TimeNs t = 0;
    std::string events, trajectory_csv, summary;
    std::shared_ptr<const mapping::OccupancyMap> occupancy;
  };
  std::mutex ck_mutex;
  std::condition_variable ck_cv;
  std::optional<Checkpoint> ck_pending;
  bool ck_quit = false;
  std::thread ck_thread;
  TimeNs last_checkpoint = 0;
  void checkpointWriter();
  void stopCheckpoints();
  double path_length_m = 0;
  bool have_prev_pose = false;
  Vec3 prev_pose = Vec3::Zero();
  std::string mission_state = "idle";
  std::string failure;
  StuckWatch stuck_watch{0.0, 0.5};  // set from mission settings when exploring starts
  bool stuck = false;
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
  const double gt_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info(
      "ground truth: {} observable voxels, {} objects, {} expected sectors ({} in {:.1f} s)",
      gt->observable.size(), gt->objects.size(), gt->expectedSectors(),
      gt->from_cache ? "cache" : "computed", gt_s);
  meta = ouster::parseMetadata(sim->lidarMetadataJson());
  vp_state.expected = gt->expectedSectors();
}

MissionResult Mission::run() {
  Impl& m = *impl_;
  // SIGINT (Ctrl-C) and SIGTERM (systemctl stop) abort the mission cleanly: the status task
  // sees the flag, the run stops and every output is written. A second signal kills at once.
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sa.sa_flags = static_cast<int>(SA_RESETHAND);
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  VantageConfig& cfg = m.cfg;
  const bool simulated = cfg.mission.platform == "sim";
  fs::create_directories(m.out_dir);
  if (simulated) {
    m.setupSim();
  } else {
    if (!m.cfg.planning_bounds_set) {
      throw cfg::Error("platform " + cfg.mission.platform +
                       ": set planning.grid.bounds (the exploration volume V of §III-B) in the "
                       "mission file");
    }
    m.io = makeRealtimeIo(cfg, m.events);
    m.meta = ouster::parseMetadata(m.io->lidarMetadataJson());
    spdlog::info("platform {}: {}", cfg.mission.platform, m.io->describe());
  }
  // The exploration volume V (§III-B) is the simulated building's, unless the mission says.
  if (simulated && !m.cfg.planning_bounds_set) {
    const Aabb3& b = m.sim->world().bounds();
    auto& pb = m.cfg.planning.grid.bounds;
    pb.min_x_m = b.min.x() - 0.5;
    pb.min_y_m = b.min.y() - 0.5;
    pb.max_x_m = b.max.x() + 0.5;
    pb.max_y_m = b.max.y() + 0.5;
    pb.min_z_m = std::min(-0.2, b.min.z());
    pb.max_z_m = b.max.z() + 0.2;
  }
  // The last sweep must leave the mission its time to end complete.
  m.cfg.planning.sweep.deadline_s = std::max(0.0, m.cfg.mission.max_mission_time_s - 60.0);
  m.assembler = std::make_unique<ouster::ScanAssembler>(m.meta);
  m.pipeline = std::make_unique<MappingPipeline>(cfg.mapping, cfg.robot, cfg.sectors);
  m.planner = std::make_unique<planning::Planner>(cfg.planning, cfg.robot, cfg.sim.camera.model,
                                                  cfg.resolution_m);
  m.safety_ctl = std::make_unique<SafetyController>(m.cfg, m.events);

  const std::string clock =
      cfg.scheduler.clock.empty() ? (simulated ? "lockstep" : "realtime") : cfg.scheduler.clock;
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
                      100.0 * p->map_completeness, p->vp_observed, p->vp_expected, p->path_length_m,
                      p->recoveries, p->objects, rtf);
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

  if (m.io) {
    const auto* rt = dynamic_cast<const sched::RealtimeClock*>(&s.clock());
    m.io->start({&m.packets, &m.frames_raw, &m.odom_raw}, rt ? rt->epochMonotonicNs() : 0);
  }
  m.watchdog.ready("mission " + cfg.mission.name + " running");
  m.log(0, "mission", "idle -> exploring: mission " + cfg.mission.name + " on " + cfg.robot.name);
  m.mission_state = "exploring";
  m.stuck_watch = StuckWatch(cfg.mission.stuck_timeout_s, cfg.mission.stuck_radius_m);
  const TimeNs until = m.opt.duration_s > 0 ? fromSec(m.opt.duration_s)
                                            : fromSec(cfg.mission.max_mission_time_s) + kNsPerSec;
  if (cfg.output.checkpoint_period_s > 0) m.ck_thread = std::thread([&m] { m.checkpointWriter(); });
  const std::string reason = s.run(until);
  m.stopCheckpoints();
  const TimeNs end = s.now();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  m.finished.store(true);
  if (printer.joinable()) printer.join();
  if (m.io) m.io->stop();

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
      m.failure = "--duration-s " + fmt::format("{:g}", m.opt.duration_s) + " reached";
    } else {
      m.mission_state = "failed";
      m.failure = "max_mission_time_s (" + fmt::format("{:g}", cfg.mission.max_mission_time_s) +
                  " s) passed";
    }
    m.log(end, "mission", "exploring -> " + m.mission_state + ": " + m.failure);
  }
  m.watchdog.stopping(m.mission_state);

  MissionResult r;
  r.status = m.mission_state;
  r.failure = m.failure;
  r.out_dir = m.out_dir;
  OutputInputs outputs = m.outputInputs(s, end, wall_s);
  // A signal from now on (the first one since the start: the mission ran to its end) cuts the
  // output phase short; after an abort by signal the handler is reset and a second one kills
  // at once, leaving the last checkpoint.
  if (g_stop_signal.load() == 0) outputs.interrupted = [] { return g_stop_signal.load() != 0; };
  spdlog::info("writing the outputs to {}", m.out_dir);
  r.summary = writeOutputs(outputs);
  return r;
}

void Mission::Impl::buildTable(sched::Scheduler& s) {
  const SchedulerSettings& ss = cfg.scheduler;
  const std::map<std::string, const ThreadSettings*> thread_cfg = {
      {"lidar", &ss.lidar},     {"camera", &ss.camera},     {"io", &ss.io},
      {"mapping", &ss.mapping}, {"planning", &ss.planning}, {"safety", &ss.safety},
      {"main", &ss.main},       {"sim", &ss.sim},           {"simcam", &ss.simcam}};
  for (const ThreadRow& t : threadTable()) {
    const ThreadSettings* ts = thread_cfg.at(t.name);
    s.addThread({t.name, ts->priority > 0 ? ts->priority : t.priority, ts->cpu});
  }
  const std::map<std::string, const TaskSettings*> task_cfg = {
      {"ouster_rx", &ss.ouster_rx},  {"cam_rx", &ss.cam_rx},          {"odom_rx", &ss.odom_rx},
      {"mapping", &ss.mapping_task}, {"planning", &ss.planning_task}, {"safety", &ss.safety_task},
      {"status", &ss.status},        {"watchdog", &ss.watchdog}};
  static const TaskSettings kNone;
  auto add = [&](const TaskRow& row, sched::ChannelBase* on,
                 std::function<void(sched::TickContext&)> fn) {
    auto it = task_cfg.find(row.name);
    const TaskSettings& ts = it == task_cfg.end() ? kNone : *it->second;
    sched::TaskSpec t;
    t.name = row.name;
    t.thread = row.thread;
    t.trigger =
        row.trigger == TaskTrigger::OnData ? sched::Trigger::OnData : sched::Trigger::Periodic;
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
  for (const TaskRow& row : sim ? simTaskTable() : std::vector<TaskRow>{}) {
    TaskRow r = row;
    if (std::string(row.name) == "sim_camera") r.rate_hz = cfg.sim.camera.rate_hz;
    if (std::string(row.name) == "sim_world") add(r, nullptr, [this](auto& c) { taskSimWorld(c); });
    if (std::string(row.name) == "sim_camera")
      add(r, nullptr, [this](auto& c) { taskSimCamera(c); });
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
        log(c.now, "driver",
            !finite ? "odometry rejected: NaN/Inf pose"
            : o.stamp == last_odom_stamp
                ? fmt::format("odometry rejected: stamp {:.3f} s repeats the previous one",
                              toSec(o.stamp))
                : fmt::format("odometry rejected: time went backwards ({:.3f} s after {:.3f} s)",
                              toSec(o.stamp), toSec(last_odom_stamp)));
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
  for (const auto& note : pipeline->takeNotes()) log(c.now, "mapping", note);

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
  in.low = snap->low.get();
  in.objects = snap->objects;
  in.robot = toPose2(o->T_W_B);
  in.stamp = c.now;
  if (auto st = safety.read()) in.refused_plan = st->refused_plan;
  planning::Plan p = planner->plan(in);
  for (const auto& e : p.events) log(c.now, "planning", e.what + ": " + e.reason);
  if (spdlog::should_log(spdlog::level::debug)) {
    std::string pts;
    for (const auto& q : p.path) pts += fmt::format(" ({:.2f}, {:.2f})", q.p.x(), q.p.y());
    spdlog::debug("{:.3f} plan {} from ({:.2f}, {:.2f}, yaw {:.2f}){}{}:{}", toSec(c.now),
                  planning::toString(p.status), in.robot.x, in.robot.y, in.robot.yaw,
                  p.exit ? " exit" : "", p.reverse ? " reverse" : "", pts);
  }
  plan.write(std::move(p));
}

void Mission::Impl::taskSafety(sched::TickContext& c) {
  auto o = odom.read();
  auto snap = map.read();
  auto p = plan.read();
  auto scan_t = last_scan.read();
  SafetyStatus st = safety_ctl->step(c.now, o.get(), snap.get(), p.get(), scan_t.get());
  if (io) io->sendCommand(st.cmd);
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
  // The path driven: the simulator's ground truth, or on a realtime platform the odometry.
  const bool realtime_platform = cfg.mission.platform != "sim";
  if (simst || (realtime_platform && o)) {
    const Vec3 p = simst ? simst->T_W_B.translation() : o->T_W_B.translation();
    if (have_prev_pose) path_length_m += (p - prev_pose).head<2>().norm();
    prev_pose = p;
    have_prev_pose = true;
    if (mission_state == "exploring") stuck = stuck_watch.update(c.now, p.head<2>());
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
  const double ck_period = cfg.output.checkpoint_period_s;
  if (ck_period > 0 && c.now - last_checkpoint >= fromSec(ck_period)) {
    last_checkpoint = c.now;
    Checkpoint ck;
    ck.t = c.now;
    ck.events = events.text();
    ck.trajectory_csv = trajectoryCsv(trajectory);
    ck.occupancy = snap ? snap->occupancy : nullptr;
    nlohmann::json j;
    j["scene"] = cfg.sim.scene;
    j["planner"] = cfg.planning.planner;
    j["seed"] = cfg.seed;
    j["status"] = "running";
    j["failure"] = nullptr;
    j["checkpoint_t_s"] = toSec(c.now);
    j["path_length_m"] = pr.path_length_m;
    j["map_completeness"] = pr.map_completeness;
    j["vp_completeness"] = pr.vp_completeness;
    j["vp_expected"] = pr.vp_expected;
    j["vp_observed"] = pr.vp_observed;
    j["collisions"] = pr.collisions;
    j["recoveries"] = pr.recoveries;
    ck.summary = j.dump(2) + "\n";
    {
      std::lock_guard<std::mutex> lk(ck_mutex);
      ck_pending = std::move(ck);  // a checkpoint still waiting is superseded
    }
    ck_cv.notify_one();
  }
  std::vector<std::string> commands;
  if (io) {
    io->publish(pr, st.get());
    if (snap && snap->occupancy && snap->version != offered_map_version) {
      io->offerMap(snap->occupancy, snap->stamp);
      offered_map_version = snap->version;
    }
    commands = io->takeCommands();
  }

  if (mission_state != "exploring") return;
  if (const int sig = g_stop_signal.load()) {
    mission_state = "aborted";
    failure = std::string(sig == SIGINT ? "SIGINT" : "SIGTERM") +
              " received: the maps so far are written";
  }
  for (const auto& command : commands) {
    if (command == "abort") {
      mission_state = "aborted";
      failure = "aborted by the operator (rt/vantage/command)";
    } else {
      log(c.now, "mission", "command '" + command + "' ignored: only 'abort' is supported");
    }
  }
  if (mission_state != "exploring") {
    log(c.now, "mission", "exploring -> aborted: " + failure);
    c.requestStop(mission_state);
    return;
  }
  if (simst && simst->collisions > 0) {
    mission_state = "failed";
    failure = "collision: " + simst->last_collision;
  } else if (st && st->exploration_complete && snap &&
             snap->scans >= static_cast<std::uint64_t>(cfg.mission.min_scans_to_complete)) {
    mission_state = "complete";
    complete_time = c.now;
  } else if (stuck) {
    mission_state = "failed";
    failure = fmt::format("stuck: the robot stayed within {:g} m of ({:.2f}, {:.2f}) for {:g} s",
                          cfg.mission.stuck_radius_m, stuck_watch.anchor().x(),
                          stuck_watch.anchor().y(), cfg.mission.stuck_timeout_s);
  } else if (c.now > fromSec(cfg.mission.max_mission_time_s)) {
    mission_state = "failed";
    failure =
        "max_mission_time_s (" + fmt::format("{:g}", cfg.mission.max_mission_time_s) + " s) passed";
  }
  if (mission_state != "exploring") {
    log(c.now, "mission",
        "exploring -> " + mission_state +
            (failure.empty() ? ": no active region remains" : ": " + failure));
    c.requestStop(mission_state);
  }
  (void)s;
}

void Mission::Impl::checkpointWriter() {
  for (;;) {
    Checkpoint ck;
    {
      std::unique_lock<std::mutex> lk(ck_mutex);
      ck_cv.wait(lk, [&] { return ck_pending.has_value() || ck_quit; });
      if (!ck_pending) return;
      ck = std::move(*ck_pending);
      ck_pending.reset();
    }
    try {
      const fs::path dir(out_dir);
      out::writeFileAtomic((dir / "events.log").string(), std::string_view(ck.events));
      out::writeFileAtomic((dir / "trajectory.csv").string(), std::string_view(ck.trajectory_csv));
      if (ck.occupancy) {
        out::writeFileAtomic((dir / "occupancy.bt").string(),
                             [&](std::ostream& o) { ck.occupancy->writeBinaryOctomap(o); });
      }
      out::writeFileAtomic((dir / "summary.json").string(), std::string_view(ck.summary));
    } catch (const std::exception& e) {
      // A full disk must not stop the robot; the next checkpoint tries again.
      spdlog::warn("checkpoint at t={:.1f} s not written: {}", toSec(ck.t), e.what());
    }
  }
}

void Mission::Impl::stopCheckpoints() {
  {
    std::lock_guard<std::mutex> lk(ck_mutex);
    ck_quit = true;
    ck_pending.reset();
  }
  ck_cv.notify_all();
  if (ck_thread.joinable()) ck_thread.join();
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
