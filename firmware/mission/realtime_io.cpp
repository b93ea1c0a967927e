// The realtime platform I/O (platform robot | hil — one code path; on the bench the counterpart
// is vantage-sim instead of the robot):
//
//   Ouster lidar  UDP (hardware.ouster_bind : hardware.ouster_lidar_port) → channels.packets
//   odometry      DDS rt/odom (nav_msgs/Odometry)                          → channels.odometry
//   camera        DDS rt/spot_cam/image/compressed, or an OpenCV source    → channels.frames
//   detections    DDS rt/detections (vantage_msgs/Detections), paired with the frame of the
//                 same stamp and scaled to the camera model            → channels.frames
//   operator      DDS rt/vantage/command                                   → takeCommands()
//   cmd_vel       sendCommand()  → DDS rt/cmd_vel (geometry_msgs/Twist)
//   status        publish()      → DDS rt/vantage/status, rt/vantage/path
//   map           offerMap()     → DDS rt/vantage/map (sensor_msgs/PointCloud2 of the occupied
//                                  cell centres, dds.map_rate_hz, from the map thread)
//
// Clocks. Everything pushed into the channels is stamped in scheduler time,
// t = CLOCK_MONOTONIC − epoch_monotonic_ns (the epoch start() is given).
//  - DDS stamps are ROS time, i.e. CLOCK_REALTIME ns. The node is created with a zero mapping
//    (it hands over wire stamps untouched) and this file maps them with a dds::TimeMapping
//    whose offset is sampled once in start(): offset = realtime_now − monotonic_now + epoch,
//    so wire = t + offset and t = wire − offset. (Creating the node in the constructor, before
//    the epoch is known, lets DDS errors surface from makeRealtimeIo rather than from start().)
//  - Ouster packets carry their own column timestamps on the sensor's clock (internal
//    oscillator since boot, PTP, or the simulator's time in hil); a Packet is only a payload, so
//    the column timestamps inside each packet are rewritten onto the scheduler clock (and the
//    CRC-64 footer recomputed where the profile has one). The offset sensor → scheduler is the
//    smallest (receive time − last column time) seen, i.e. the least-delayed packet, taken over
//    the last kWindowFrames frames and held fixed within a frame, so the column spacing of the
//    sensor (motion de-skewing depends on it) is kept exactly and stamps never run ahead of the
//    kernel receive time by more than needed to stay monotonic. A jump of the sensor clock by
//    more than kResyncNs (re-initialisation, PTP lock, a restarted simulator) restarts the
//    estimate.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <unordered_set>

#include <opencv2/imgproc.hpp>

#include "drivers/camera/opencv_source.h"
#include "drivers/ouster/metadata.h"
#include "drivers/ouster/packet.h"
#include "drivers/ouster/udp_source.h"
#include "firmware/dds/dds_node.h"
#include "firmware/mission/platform_io.h"
#include "scheduler/clock.h"

namespace vantage {
namespace {

// Two's-complement arithmetic on sensor timestamps (arbitrary 64-bit values on the wire).
TimeNs wrapSub(TimeNs a, TimeNs b) {
  return static_cast<TimeNs>(static_cast<std::uint64_t>(a) - static_cast<std::uint64_t>(b));
}
TimeNs wrapAdd(TimeNs a, TimeNs b) {
  return static_cast<TimeNs>(static_cast<std::uint64_t>(a) + static_cast<std::uint64_t>(b));
}

std::string readMetadataFile(const std::string& path) {
  if (path.empty()) {
    throw std::runtime_error(
        "hardware.ouster_metadata is not set: the realtime platforms need the sensor's metadata "
        "JSON file");
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::runtime_error(
        "ouster metadata file '" + path + "' (hardware.ouster_metadata) " +
        (std::filesystem::exists(path, ec) ? "is not a regular file" : "does not exist"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error(
        "ouster metadata file '" + path +
        "' (hardware.ouster_metadata) cannot be read: " + std::strerror(errno));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) {
    throw std::runtime_error("ouster metadata file '" + path +
                             "' (hardware.ouster_metadata): read "
                             "error");
  }
  return ss.str();
}

// UdpSource binds with SO_REUSEADDR, which on Linux lets a second UDP socket share a port that
// another SO_REUSEADDR socket (another vantage, a replay tool) already holds — and silently
// steal its datagrams. A probe bind without SO_REUSEADDR conflicts with any socket on the port.
void checkPortFree(const std::string& bind_address, int port) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (inet_pton(AF_INET, bind_address.c_str(), &addr.sin_addr) != 1) return;  // UdpSource says
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return;
  const int r = ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  const int err = errno;
  ::close(fd);
  if (r != 0 && err == EADDRINUSE) {
    throw std::runtime_error("ouster lidar port " + bind_address + ":" + std::to_string(port) +
                             " (hardware.ouster_bind / hardware.ouster_lidar_port) is in use by "
                             "another socket: " +
                             std::strerror(err));
  }
}

// Ouster column timestamps → scheduler time (see the top of the file).
class LidarClock {
 public:
  static constexpr int kWindowFrames = 10;
  static constexpr TimeNs kResyncNs = 2 * kNsPerSec;

  explicit LidarClock(const ouster::Metadata& m) : format_(m) {}

  // Rewrites the column timestamps of `p` received at scheduler time `receive_t`. Returns
  // false (packet untouched; the assembler will count why) when it does not parse.
  bool restamp(Packet& p, TimeNs receive_t) {
    ouster::LidarPacketView v;
    if (ouster::parseLidarPacket(format_, p, v) != ouster::PacketStatus::Ok) {
      ++unparsed_;
      return false;
    }
    const int cols = format_.columnsPerPacket();
    // The packet leaves the sensor after its last column fired: its newest valid column time is
    // the closest to the receive time. Columns without the valid bit (outside the column window)
    // may carry no time at all; they only follow the offset.
    int ref = -1;
    for (int c = 0; c < cols && ref < 0; ++c)
      if (v.columnValid(c)) ref = c;
    if (ref < 0 && !have_) {
      ++unstamped_;
      return false;
    }
    if (ref >= 0) {
      const auto base = static_cast<TimeNs>(v.columnTimestampNs(ref));
      TimeNs lo = 0, hi = 0;  // relative to base
      for (int c = ref + 1; c < cols; ++c) {
        if (!v.columnValid(c)) continue;
        const TimeNs d = wrapSub(static_cast<TimeNs>(v.columnTimestampNs(c)), base);
        lo = std::min(lo, d);
        hi = std::max(hi, d);
      }
      const TimeNs t_first = wrapAdd(base, lo), t_last = wrapAdd(base, hi);
      const TimeNs sample = wrapSub(receive_t, t_last);
      const std::uint32_t frame = v.frameId();
      const TimeNs jump = have_ ? wrapSub(sample, offset_) : 0;
      bool new_offset = true;
      if (!have_ || jump > kResyncNs || jump < -kResyncNs) {
        if (have_) ++resyncs_;
        have_ = true;
        window_.clear();
        offset_ = sample;
      } else if (frame != frame_) {
        window_.push_back(frame_min_);
        if (window_.size() > static_cast<std::size_t>(kWindowFrames)) window_.pop_front();
        offset_ = sample;
        for (const TimeNs w : window_) offset_ = std::min(offset_, w);
      } else {
        frame_min_ = std::min(frame_min_, sample);
        new_offset = false;
      }
      if (new_offset) {
        frame_ = frame;
        frame_min_ = sample;
        // A less-delayed packet (or a resync) may lower the offset: never let this frame's
        // first column go back behind what was already stamped.
        const TimeNs first = wrapAdd(t_first, offset_);
        if (last_stamp_ != std::numeric_limits<TimeNs>::min() && first <= last_stamp_)
          offset_ = wrapAdd(offset_, last_stamp_ + 1 - first);
      }
      last_stamp_ = std::max(last_stamp_, wrapAdd(t_last, offset_));
    }

    std::uint8_t* d = p.data();
    for (int c = 0; c < cols; ++c) {
      std::uint8_t* at = d + format_.columnOffset(c);  // the column timestamp, both layouts
      std::uint64_t t = 0;
      std::memcpy(&t, at, sizeof t);
      t = static_cast<std::uint64_t>(wrapAdd(static_cast<TimeNs>(t), offset_));
      std::memcpy(at, &t, sizeof t);
    }
    if (format_.hasCrc()) {
      const std::size_t n = p.size() - sizeof(std::uint64_t);
      const std::uint64_t crc = ouster::crc64(d, n);
      std::memcpy(d + n, &crc, sizeof crc);
    }
    return true;
  }

  std::uint64_t unparsed() const { return unparsed_; }
  std::uint64_t unstamped() const { return unstamped_; }
  std::uint64_t resyncs() const { return resyncs_; }

 private:
  ouster::PacketFormat format_;
  bool have_ = false;
  std::uint32_t frame_ = 0;
  TimeNs offset_ = 0;     // applied to the current frame
  TimeNs frame_min_ = 0;  // smallest sample of the current frame
  std::deque<TimeNs> window_;
  TimeNs last_stamp_ = std::numeric_limits<TimeNs>::min();
  std::uint64_t unparsed_ = 0, unstamped_ = 0, resyncs_ = 0;
};

class RealtimeIo final : public PlatformIo {
 public:
  RealtimeIo(const VantageConfig& cfg, EventLog& events) : cfg_(cfg), events_(events) {
    const HardwareSettings& hw = cfg.hardware;
    metadata_json_ = readMetadataFile(hw.ouster_metadata);
    try {
      meta_ = ouster::parseMetadata(metadata_json_);
    } catch (const std::exception& e) {
      throw std::runtime_error("ouster metadata file '" + hw.ouster_metadata + "': " + e.what());
    }
    format_size_ = ouster::PacketFormat(meta_).packetSize();
    lidar_.emplace(meta_);

    checkPortFree(hw.ouster_bind, hw.ouster_lidar_port);
    ouster::UdpSourceConfig uc;
    uc.bind_address = hw.ouster_bind;
    uc.lidar_port = hw.ouster_lidar_port;
    uc.imu_port = -1;  // the mission has no IMU channel
    try {
      udp_ = std::make_unique<ouster::UdpSource>(uc, format_size_);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("ouster lidar: ") + e.what());
    }

    camera_.model = cfg.sim.camera.model;  // the Eq. 1–2 model the planner uses as well
    camera_.mount = cfg.robot.camera;
    camera_dds_ = hw.camera_source == "dds";
    if (hw.detections != "dds" && hw.detections != "none")
      throw std::runtime_error("hardware.detections is '" + hw.detections + "': 'dds' or 'none'");
    detections_dds_ = hw.detections == "dds";
    if (!camera_dds_) {
      if (hw.camera_source.empty())
        throw std::runtime_error("hardware.camera_source is empty: 'dds' or an OpenCV source");
      camera::OpenCvSourceConfig oc;
      oc.uri = hw.camera_source;
      oc.start_time_ns = 0;  // a recording starts with the mission (scheduler time 0)
      opencv_ = std::make_unique<camera::OpenCvFrameSource>(oc, camera_, [this] { return now(); });
    }

    if (!cfg.dds.enabled) {
      throw std::runtime_error("platform " + cfg.mission.platform +
                               " needs DDS (dds.enabled is false): odometry, cmd_vel and the "
                               "operator's commands travel over it");
    }
    try {
      node_ = std::make_unique<dds::Node>(cfg.dds, dds::TimeMapping{0});
    } catch (const std::exception& e) {
      throw std::runtime_error("DDS domain " + std::to_string(cfg.dds.domain_id) + ": " + e.what());
    }
  }

  ~RealtimeIo() override { stop(); }

  std::string lidarMetadataJson() const override { return metadata_json_; }

  void start(const PlatformChannels& channels, std::int64_t epoch_monotonic_ns) override {
    std::lock_guard<std::mutex> lk(node_mutex_);
    if (started_ || stopped_) return;
    channels_ = channels;
    epoch_.store(epoch_monotonic_ns);
    // wire (ROS, CLOCK_REALTIME) = scheduler + offset.
    const TimeNs mono = sched::clockNs(CLOCK_MONOTONIC);
    const TimeNs real = sched::clockNs(CLOCK_REALTIME);
    wire_offset_.store(real - mono + epoch_monotonic_ns);
    started_ = true;
    running_.store(true);

    if (channels_.odometry) {
      node_->onOdometry([this](const Odometry& o) {
        Odometry m = o;
        m.stamp = time().toInternal(o.stamp);
        channels_.odometry->push(std::move(m));
      });
    }
    node_->onCommand([this](const std::string& c) {
      std::lock_guard<std::mutex> lk(commands_mutex_);
      commands_.push_back(c);
    });
    if (camera_dds_ && channels_.frames) {
      node_->onImage([this](const CameraFrame& f) {
        auto in = std::make_shared<FrameIn>();
        {
          std::lock_guard<std::mutex> lk(camera_mutex_);
          if (!camera::makeFrame(f.bgr, time().toInternal(f.stamp), camera_, true, in->frame,
                                 camera_counters_))
            return;
        }
        frameArrived(std::move(in));
      });
    }
    if (detections_dds_ && channels_.frames) {
      node_->onDetections([this](const DetectionFrame& d, int image_width, int image_height) {
        DetectionFrame scaled = scaleDetections(d, image_width, image_height);
        scaled.stamp = time().toInternal(d.stamp);
        detectionsArrived(std::move(scaled));
      });
    }
    if (channels_.packets) lidar_thread_ = std::thread([this] { lidarLoop(); });
    if (opencv_ && channels_.frames) camera_thread_ = std::thread([this] { cameraLoop(); });
    map_thread_ = std::thread([this] { mapLoop(); });
  }

  void stop() override {
    {
      std::lock_guard<std::mutex> lk(node_mutex_);
      if (stopped_) return;
      stopped_ = true;
      running_.store(false);
    }
    { std::lock_guard<std::mutex> lk(map_mutex_); }  // the map thread is waiting or sees it
    map_cv_.notify_all();
    if (lidar_thread_.joinable()) lidar_thread_.join();
    if (camera_thread_.joinable()) camera_thread_.join();
    if (map_thread_.joinable()) map_thread_.join();
    std::lock_guard<std::mutex> lk(node_mutex_);
    if (node_ && started_) {
      // Leave the base with a zero command rather than the last one.
      node_->publishCmdVel(VelocityCommand{now(), 0.0, 0.0});
      events_.add(now(), "driver",
                  "realtime io stopped: " + std::to_string(lidar_packets_.load()) +
                      " lidar packets (" + std::to_string(lidar_->unparsed()) + " unparsed, " +
                      std::to_string(lidar_->unstamped()) + " before the first valid column, " +
                      std::to_string(lidar_->resyncs()) + " sensor clock resyncs), " +
                      std::to_string(frames_.load()) + " camera frames");
    }
    node_.reset();  // deletes the participant: no callback runs after this
    udp_.reset();   // closes the socket
    opencv_.reset();
  }

  void sendCommand(const VelocityCommand& cmd) override {
    std::lock_guard<std::mutex> lk(node_mutex_);
    if (node_ && !stopped_) node_->publishCmdVel(cmd);
  }

  void publish(const Progress& p, const SafetyStatus* safety) override {
    dds::StatusMessage m;
    m.stamp = time().toWire(p.t);
    m.mission_state = p.mission_state;
    m.saesm_state = p.saesm_state;
    m.sim_time_s = toSec(p.t);
    m.map_completeness = p.map_completeness;
    m.vp_completeness = p.vp_completeness;
    m.path_length_m = p.path_length_m;
    m.recoveries = static_cast<std::uint32_t>(p.recoveries);
    m.objects = static_cast<std::uint32_t>(p.objects);
    m.realtime_factor = 1.0;
    m.healthy = p.mission_state != "failed";
    std::lock_guard<std::mutex> lk(node_mutex_);
    if (!node_ || stopped_) return;
    node_->publishStatus(m);
    if (safety && safety->path != last_path_) {
      last_path_ = safety->path;
      dds::StampedPath path;
      path.stamp = time().toWire(p.t);
      for (const Vec2& q : safety->path)
        path.W_poses.push_back(poseFromXyzRpy(q.x(), q.y(), 0, 0, 0, 0));
      node_->publishPath(path);
    }
  }

  void offerMap(std::shared_ptr<const mapping::OccupancyMap> map, TimeNs stamp) override {
    if (!map) return;
    {
      std::lock_guard<std::mutex> lk(map_mutex_);
      offered_map_ = std::move(map);
      offered_stamp_ = stamp;
    }
    map_cv_.notify_one();
  }

  std::vector<std::string> takeCommands() override {
    std::lock_guard<std::mutex> lk(commands_mutex_);
    std::vector<std::string> out;
    out.swap(commands_);
    return out;
  }

  std::string describe() const override {
    const HardwareSettings& hw = cfg_.hardware;
    std::string s = "lidar udp " + hw.ouster_bind + ":" +
                    std::to_string(udp_ ? udp_->lidarPort() : hw.ouster_lidar_port) + " (" +
                    (meta_.prod_line.empty() ? "ouster" : meta_.prod_line) + " " +
                    meta_.lidar_mode + " " + ouster::profileName(meta_.udp_profile_lidar) + ", " +
                    hw.ouster_metadata +
                    ", column times mapped onto the scheduler clock); DDS domain " +
                    std::to_string(cfg_.dds.domain_id) +
                    (cfg_.dds.config_file.empty() ? "" : " (" + cfg_.dds.config_file + ")") +
                    ": in rt/" + dds::topics::kOdom + ", rt/" + dds::topics::kCommand;
    s += camera_dds_ ? std::string(", rt/") + dds::topics::kImage : "; camera " + hw.camera_source;
    if (detections_dds_) s += std::string(", rt/") + dds::topics::kDetections;
    s += std::string("; out rt/") + dds::topics::kCmdVel + ", rt/" + dds::topics::kStatus +
         ", rt/" + dds::topics::kPath + ", rt/" + dds::topics::kMap;
    if (!detections_dds_) s += "; no detections (hardware.detections: none)";
    return s;
  }

 private:
  dds::TimeMapping time() const { return dds::TimeMapping{wire_offset_.load()}; }
  TimeNs now() const { return sched::clockNs(CLOCK_MONOTONIC) - epoch_.load(); }

  void pushFrame(std::shared_ptr<FrameIn> in) {
    in->detections.stamp = in->frame.stamp;  // its own detections, or an empty set
    ++frames_;
    channels_.frames->push(std::move(in));
  }

  // Detections made on an image_width × image_height image, in the camera model's pixels.
  DetectionFrame scaleDetections(const DetectionFrame& d, int image_width, int image_height) const {
    const int W = camera_.model.width, H = camera_.model.height;
    if (image_width == W && image_height == H) return d;
    const double sx = static_cast<double>(W) / image_width;
    const double sy = static_cast<double>(H) / image_height;
    DetectionFrame out;
    out.stamp = d.stamp;
    for (const Detection& in : d.detections) {
      Detection o = in;
      const int x0 = static_cast<int>(std::lround(in.box.x * sx));
      const int y0 = static_cast<int>(std::lround(in.box.y * sy));
      const int x1 = static_cast<int>(std::lround((in.box.x + in.box.width) * sx));
      const int y1 = std::min(H, static_cast<int>(std::lround((in.box.y + in.box.height) * sy)));
      o.box = cv::Rect(x0 % W, y0, std::max(1, x1 - x0), std::max(1, y1 - y0));
      cv::resize(in.mask, o.mask, o.box.size(), 0, 0, cv::INTER_NEAREST);
      out.detections.push_back(std::move(o));
    }
    return out;
  }

  // Pairing by stamp: a frame waits (up to detections_wait_s) for the detections made on it,
  // detections that come first wait for their frame; frames older than a paired one, or
  // waiting too long, go on with none.
  void frameArrived(std::shared_ptr<FrameIn> in) {
    if (!detections_dds_) {
      pushFrame(std::move(in));
      return;
    }
    std::vector<std::shared_ptr<FrameIn>> ready;
    {
      std::lock_guard<std::mutex> lk(pairing_mutex_);
      auto it = std::find_if(early_detections_.begin(), early_detections_.end(),
                             [&](const DetectionFrame& d) { return d.stamp == in->frame.stamp; });
      if (it != early_detections_.end()) {
        in->detections = std::move(*it);
        early_detections_.erase(early_detections_.begin(), it + 1);
        ready.push_back(std::move(in));
      } else {
        waiting_frames_.push_back({std::move(in), now()});
      }
      expireWaiting(ready);
    }
    for (auto& f : ready) pushFrame(std::move(f));
  }

  void detectionsArrived(DetectionFrame d) {
    std::vector<std::shared_ptr<FrameIn>> ready;
    {
      std::lock_guard<std::mutex> lk(pairing_mutex_);
      auto it = std::find_if(waiting_frames_.begin(), waiting_frames_.end(),
                             [&](const Waiting& w) { return w.in->frame.stamp == d.stamp; });
      if (it != waiting_frames_.end()) {
        for (auto o = waiting_frames_.begin(); o != it; ++o) ready.push_back(std::move(o->in));
        it->in->detections = std::move(d);
        ready.push_back(std::move(it->in));
        waiting_frames_.erase(waiting_frames_.begin(), it + 1);
      } else {
        early_detections_.push_back(std::move(d));
        while (early_detections_.size() > 8) early_detections_.pop_front();
      }
      expireWaiting(ready);
    }
    for (auto& f : ready) pushFrame(std::move(f));
  }

  void expireWaiting(std::vector<std::shared_ptr<FrameIn>>& ready) {
    const TimeNs limit =
        static_cast<TimeNs>(cfg_.hardware.detections_wait_s * static_cast<double>(kNsPerSec));
    const TimeNs t = now();
    while (!waiting_frames_.empty() && t - waiting_frames_.front().arrived > limit) {
      ready.push_back(std::move(waiting_frames_.front().in));
      waiting_frames_.pop_front();
    }
  }

  void lidarLoop() {
    const TimeNs epoch = epoch_.load();
    while (running_.load()) {
      ouster::RawPacket raw;
      if (udp_->read(raw, 50) != ouster::ReadResult::Packet) continue;
      if (raw.kind != ouster::PacketKind::Lidar) continue;
      Packet p = std::move(raw.bytes);
      lidar_->restamp(p, raw.receive_time_ns - epoch);
      ++lidar_packets_;
      channels_.packets->push(std::move(p));
    }
  }

  // rt/vantage/map: at most every 1 / dds.map_rate_hz, the newest offered snapshot's occupied
  // cells. The set is kept from the snapshots' change journal (a full pass over the known cells
  // only at first and when the journal no longer reaches back), so a large map costs the
  // changes, not the map, per message.
  void mapLoop() {
    const auto period = std::chrono::nanoseconds(
        static_cast<std::int64_t>(1e9 / std::max(1e-3, cfg_.dds.map_rate_hz)));
    std::unordered_set<mapping::CellKey, mapping::CellKeyHash> occupied;
    std::uint64_t version = 0;
    bool have = false;
    std::vector<mapping::CellChange> changes;
    auto next = std::chrono::steady_clock::now();
    while (running_.load()) {
      std::shared_ptr<const mapping::OccupancyMap> map;
      TimeNs stamp = 0;
      {
        std::unique_lock<std::mutex> lk(map_mutex_);
        map_cv_.wait_until(lk, next, [this] { return !running_.load(); });
        if (!running_.load()) return;
        if (std::chrono::steady_clock::now() < next) continue;
        map = std::move(offered_map_);
        offered_map_.reset();
        stamp = offered_stamp_;
      }
      if (!map) {
        // Nothing new offered: wait for the next offer.
        std::unique_lock<std::mutex> lk(map_mutex_);
        map_cv_.wait(lk, [this] { return !running_.load() || offered_map_ != nullptr; });
        continue;
      }
      if (have && map->version() == version) continue;
      changes.clear();
      if (!have || !map->changesSince(version, changes)) {
        occupied.clear();
        map->forEachKnown([&](const mapping::CellKey& k, mapping::Occupancy s) {
          if (s == mapping::Occupancy::Occupied) occupied.insert(k);
        });
      } else {
        for (const mapping::CellChange& c : changes) {
          if (c.after == mapping::Occupancy::Occupied)
            occupied.insert(c.key);
          else
            occupied.erase(c.key);
        }
      }
      version = map->version();
      have = true;
      dds::StampedCloud cloud;
      cloud.stamp = time().toWire(stamp);
      cloud.points.reserve(occupied.size());
      for (const mapping::CellKey& k : occupied)
        cloud.points.push_back(map->centerOf(k).cast<float>());
      {
        std::lock_guard<std::mutex> lk(node_mutex_);
        if (!node_ || stopped_) return;
        node_->publishCloud(cloud);
      }
      next = std::chrono::steady_clock::now() + period;
    }
  }

  void cameraLoop() {
    while (running_.load()) {
      auto in = std::make_shared<FrameIn>();
      const camera::FrameStatus st = opencv_->read(in->frame);
      if (st == camera::FrameStatus::End) {
        events_.add(now(), "driver", "camera " + opencv_->describe() + ": end of the recording");
        return;
      }
      if (st == camera::FrameStatus::NotReady) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        continue;
      }
      if (!opencv_->live()) {
        // A recording is played at its own rate: each frame leaves at its stamp.
        while (running_.load() && now() < in->frame.stamp)
          std::this_thread::sleep_for(std::chrono::milliseconds(
              std::clamp<TimeNs>((in->frame.stamp - now()) / kNsPerMs, 1, 20)));
        if (!running_.load()) return;
      }
      pushFrame(std::move(in));
    }
  }

  VantageConfig cfg_;
  EventLog& events_;
  std::string metadata_json_;
  ouster::Metadata meta_;
  std::size_t format_size_ = 0;
  camera::CameraConfig camera_;
  bool camera_dds_ = true;
  bool detections_dds_ = true;
  struct Waiting {
    std::shared_ptr<FrameIn> in;
    TimeNs arrived = 0;
  };
  std::mutex pairing_mutex_;
  std::deque<Waiting> waiting_frames_;           // frames waiting for their detections
  std::deque<DetectionFrame> early_detections_;  // detections waiting for their frame

  PlatformChannels channels_;
  std::atomic<TimeNs> epoch_{0};
  std::atomic<TimeNs> wire_offset_{0};
  std::atomic<bool> running_{false};
  bool started_ = false, stopped_ = false;  // under node_mutex_

  std::unique_ptr<ouster::UdpSource> udp_;  // the lidar thread's
  std::optional<LidarClock> lidar_;         // the lidar thread's
  std::atomic<std::uint64_t> lidar_packets_{0};
  std::thread lidar_thread_;

  std::unique_ptr<camera::OpenCvFrameSource> opencv_;  // the camera thread's
  std::thread camera_thread_;
  std::mutex camera_mutex_;  // DDS image callbacks
  camera::FrameSourceCounters camera_counters_;
  std::atomic<std::uint64_t> frames_{0};

  std::mutex map_mutex_;  // the offered snapshot
  std::condition_variable map_cv_;
  std::shared_ptr<const mapping::OccupancyMap> offered_map_;
  TimeNs offered_stamp_ = 0;
  std::thread map_thread_;

  mutable std::mutex node_mutex_;
  std::unique_ptr<dds::Node> node_;
  std::vector<Vec2> last_path_;

  std::mutex commands_mutex_;
  std::vector<std::string> commands_;
};

}  // namespace

std::unique_ptr<PlatformIo> makeRealtimeIo(const VantageConfig& cfg, EventLog& events) {
  if (cfg.mission.platform != "robot" && cfg.mission.platform != "hil") {
    throw std::runtime_error("platform " + cfg.mission.platform +
                             ": the realtime platform I/O serves 'robot' and 'hil' only");
  }
  return std::make_unique<RealtimeIo>(cfg, events);
}

}  // namespace vantage
