#include "firmware/mission/pipeline.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <limits>
#include <utility>

#include "scheduler/clock.h"

namespace vantage {

MappingPipeline::MappingPipeline(const MappingSettings& settings, const RobotProfile& robot,
                                 const SectorConfig& sectors)
    : settings_(settings),
      robot_(robot),
      T_B_S_(robot.lidar.pose()),
      poses_(10 * kNsPerSec),
      occupancy_(settings.occupancy),
      low_(settings.low_obstacles, settings.occupancy.resolution_m, robot.ground_clearance_m),
      dense_(settings.dense),
      objects_(settings.objects, sectors) {}

MappingPipeline::~MappingPipeline() = default;

MappingPipeline::Helper::~Helper() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void MappingPipeline::Helper::start(std::function<void()> job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = std::move(job);
    busy_ = true;
  }
  if (!thread_.joinable()) thread_ = std::thread([this] { loop(); });
  cv_.notify_all();
}

void MappingPipeline::Helper::wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return !busy_; });
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void MappingPipeline::Helper::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || job_; });
    if (stop_) return;
    std::function<void()> job = std::move(job_);
    job_ = nullptr;
    lock.unlock();
    std::exception_ptr error;
    try {
      job();
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    error_ = error;
    busy_ = false;
    cv_.notify_all();
  }
}

void MappingPipeline::addOdometry(const Odometry& odom) {
  if (!poses_.push(odom.stamp, odom.T_W_B)) ++counters_.odometry_rejected;
}

void MappingPipeline::addScan(const LidarScan& scan) {
  ++counters_.scans;
  if (!scan.complete) ++counters_.incomplete_scans;
  auto reg = std::make_shared<mapping::RegisteredScan>(
      mapping::registerScan(scan, poses_, T_B_S_, settings_.occupancy.min_range_m, 60 * kNsPerMs));
  counters_.columns_without_pose += reg->columns_without_pose;
  counters_.points += reg->size();
  if (!reg->empty()) {
    const auto others = [this, &reg] {
      low_.integrate(reg->W_origins, reg->W_points);
      dense_.insert(*reg);
    };
    if (settings_.parallel_insert) {
      helper_.start([this, &others] {
        const TimeNs t0 = sched::threadCpuNs();
        others();
        counters_.helper_cpu_s += toSec(sched::threadCpuNs() - t0);
      });
      try {
        occupancy_.insertScan(reg->W_origins, reg->W_points);
      } catch (...) {
        helper_.wait();  // the helper still uses the scan
        throw;
      }
      helper_.wait();
    } else {
      occupancy_.insertScan(reg->W_origins, reg->W_points);
      others();
    }
    recent_.push_back(reg);
    // Held for the frames still to come (max_frame_wait_ms late at most) and their windows.
    const auto keep_ns =
        static_cast<DurationNs>((settings_.max_frame_wait_ms + settings_.fusion_window_ms) * 1e6);
    while (recent_.size() > 3 && recent_.front()->t_end_ns < reg->t_end_ns - keep_ns) {
      recent_.pop_front();
    }
  }
  fusePending(/*flush_old=*/true, reg->empty() ? scan.stamp() : reg->t_end_ns);
}

void MappingPipeline::addFrame(const CameraFrame& frame, const DetectionFrame& detections) {
  ++counters_.frames;
  pending_.push_back({frame, detections});
  fusePending(/*flush_old=*/false, 0);
}

void MappingPipeline::fusePending(bool flush_old, TimeNs now) {
  const auto wait = static_cast<DurationNs>(settings_.max_frame_wait_ms * 1e6);
  while (!pending_.empty()) {
    const PendingFrame& f = pending_.front();
    const TimeNs tf = f.frame.stamp;
    // The best scan is the one whose sweep contains the frame time; a scan that ended before
    // the frame is only good enough once no later scan can come in time.
    std::shared_ptr<const mapping::RegisteredScan> best;
    DurationNs best_off = std::numeric_limits<DurationNs>::max();
    bool covered_later = false;
    for (const auto& s : recent_) {
      const DurationNs off = s->timeOffset(tf);
      if (off < best_off) {
        best_off = off;
        best = s;
      }
      covered_later = covered_later || s->t_end_ns >= tf;
    }
    const bool too_old = flush_old && now - tf > wait;
    if (best && (best_off == 0 || covered_later || too_old)) {
      std::vector<const mapping::RegisteredScan*> sweeps{best.get()};
      const auto window = static_cast<DurationNs>(settings_.fusion_window_ms * 1e6);
      for (const auto& s : recent_) {
        if (s != best && s->t_end_ns < best->t_end_ns && s->t_end_ns > tf - window) {
          sweeps.push_back(s.get());
        }
      }
      fuse(f, sweeps);
      pending_.pop_front();
      continue;
    }
    if (too_old) {  // no scan at all: nothing to fuse with
      ++counters_.frames_dropped;
      pending_.pop_front();
      continue;
    }
    break;
  }
  while (pending_.size() > 8) {  // never hold more than a few seconds of frames
    pending_.pop_front();
    ++counters_.frames_dropped;
  }
}

void MappingPipeline::fuse(const PendingFrame& f,
                           std::span<const mapping::RegisteredScan* const> sweeps) {
  mapping::FusionResult r = mapping::fuse(sweeps, f.frame, f.detections, poses_, settings_.fusion);
  if (r.status != mapping::FusionStatus::Ok) {
    ++counters_.frames_dropped;
    return;
  }
  ++counters_.frames_fused;
  counters_.measurements += r.measurements.size();
  if (spdlog::should_log(spdlog::level::debug)) {
    for (const auto& u : r.unmeasured) {
      spdlog::debug(
          "object detection t={:.2f} track {} ({}) not measured: {} (points {}, above ground {}, "
          "clusters {}, mask-share rejected {}, see-through {}, nearest {})",
          toSec(f.frame.stamp), u.track_id, u.label, u.reason, u.gathered, u.above, u.clusters,
          u.unsupported, u.see_through, u.best);
    }
  }
  if (r.measurements.empty()) {
    noteAbsences(f, {});
    return;
  }
  const auto rep = objects_.integrate(r.measurements);
  noteAbsences(f, rep.model_of);
  if (spdlog::should_log(spdlog::level::debug)) {
    for (std::size_t i = 0; i < r.measurements.size() && i < rep.updates.size(); ++i) {
      const auto& z = r.measurements[i];
      const auto& u = rep.updates[i];
      const Vec3 from = z.W_from();
      const mapping::ObjectModel* mdl = objects_.find(rep.model_of[i]);
      const Aabb3 mb = mdl ? mdl->box() : Aabb3();
      Aabb3 zb;
      for (const Vec3f& q : z.W_points) zb.extend(q.cast<double>());
      spdlog::debug(
          "object box model [{:.2f} {:.2f} {:.2f}]-[{:.2f} {:.2f} {:.2f}] z [{:.2f} {:.2f} "
          "{:.2f}]-[{:.2f} {:.2f} {:.2f}]",
          mb.min.x(), mb.min.y(), mb.min.z(), mb.max.x(), mb.max.y(), mb.max.z(), zb.min.x(),
          zb.min.y(), zb.min.z(), zb.max.x(), zb.max.y(), zb.max.z());
      spdlog::debug(
          "object measurement t={:.2f} track {} -> model {} from ({:.2f}, {:.2f}) sector {} "
          "score {:.3f} tp {:.2f} valid {} accepted {} points {}",
          toSec(z.stamp), z.track_id, rep.model_of[i], from.x(), from.y(), u.sector, u.score,
          u.true_positive, u.valid, u.accepted, z.W_points.size());
    }
  }
  for (auto& m : r.measurements) measurements_.push_back(std::move(m));
}

void MappingPipeline::noteAbsences(const PendingFrame& f, std::span<const int> updated) {
  const auto T_W_B = poses_.at(f.frame.stamp);
  if (!T_W_B) return;
  mapping::ObjectMapper::FrameView view;
  view.camera = &f.frame.model;
  view.T_W_C = *T_W_B * f.frame.T_B_C;
  view.detections = f.detections.detections;
  view.updated = updated;
  view.max_range_m = settings_.fusion.max_range_m;
  const auto visible = mapping::occupancyLineOfSight(occupancy_);
  for (int id : objects_.noteAbsences(view, visible)) {
    ++counters_.models_rejected;
    const mapping::ObjectModel* m = objects_.find(id);
    if (!m) continue;
    const Vec3 c = m->box().center();
    notes_.push_back(fmt::format(
        "object {} ({}) at ({:.1f}, {:.1f}) rejected: in clear view in {} frames in a row "
        "without a detection",
        id, m->label(), c.x(), c.y(), m->misses()));
  }
}

std::vector<std::string> MappingPipeline::takeNotes() {
  std::vector<std::string> out;
  out.swap(notes_);
  return out;
}

std::vector<mapping::Measurement> MappingPipeline::takeMeasurements() {
  std::vector<mapping::Measurement> out;
  out.swap(measurements_);
  return out;
}

MapSnapshot MappingPipeline::snapshot(TimeNs now) const {
  MapSnapshot s;
  s.stamp = now;
  s.version = occupancy_.version();
  s.occupancy = occupancy_.snapshot();
  s.low = low_.snapshot();
  s.objects = objects_.summaries();
  s.scans = counters_.scans;
  return s;
}

}  // namespace vantage
