#include "tools/sim/hil.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <ctime>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "scheduler/clock.h"

namespace vantage::sim {
namespace {

void sleepUntil(TimeNs t) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(t / kNsPerSec);
  ts.tv_nsec = static_cast<long>(t % kNsPerSec);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

class UdpSender {
 public:
  UdpSender(const std::string& host, int port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (fd_ < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
    std::memset(&addr_, 0, sizeof(addr_));
    addr_.sin_family = AF_INET;
    addr_.sin_port = htons(static_cast<std::uint16_t>(port));
    if (::inet_pton(AF_INET, host.c_str(), &addr_.sin_addr) != 1) {
      ::close(fd_);
      throw std::runtime_error("hil: '" + host + "' is not an IPv4 address");
    }
  }
  ~UdpSender() { ::close(fd_); }
  bool send(const std::vector<std::uint8_t>& p) {
    return ::sendto(fd_, p.data(), p.size(), 0, reinterpret_cast<const sockaddr*>(&addr_),
                    sizeof(addr_)) == static_cast<ssize_t>(p.size());
  }

 private:
  int fd_ = -1;
  sockaddr_in addr_{};
};

}  // namespace

HilStats runHil(Simulator& sim, const HilOptions& opt, HilBridge& bridge,
                const std::atomic<bool>& stop) {
  if (opt.lidar_port <= 0 || opt.lidar_port > 65535) {
    throw std::runtime_error("hil: lidar port " + std::to_string(opt.lidar_port) + " out of range");
  }
  UdpSender lidar(opt.dest_host, opt.lidar_port);
  HilStats stats;
  const DurationNs tick = static_cast<DurationNs>(std::llround(1e9 / opt.tick_hz));
  const DurationNs cam_period =
      static_cast<DurationNs>(std::llround(1e9 / sim.config().camera.rate_hz));
  const DurationNs odom_period = static_cast<DurationNs>(std::llround(1e9 / opt.odometry_hz));
  // Simulated time = real time since start, offset by the simulator's current time.
  const TimeNs sim0 = sim.time();
  const TimeNs wall0 = sched::monotonicNs();
  TimeNs prev = sim0, next_cam = sim0, next_odom = sim0;
  std::vector<std::vector<std::uint8_t>> packets;
  // The panorama is rendered (tens of ms) on a thread of its own, so that the LiDAR packets and
  // odometry keep their rate; a frame due while the previous one is still rendering is skipped.
  std::mutex cam_mutex;
  std::condition_variable cam_cv;
  bool cam_busy = false, cam_quit = false;
  TimeNs cam_t = 0;
  std::thread cam_thread;
  if (bridge.wantsCamera()) {
    cam_thread = std::thread([&] {
      for (;;) {
        TimeNs t = 0;
        {
          std::unique_lock<std::mutex> lk(cam_mutex);
          cam_cv.wait(lk, [&] { return cam_quit || cam_busy; });
          if (cam_quit) return;
          t = cam_t;
        }
        bridge.publishCamera(sim.camera(t));
        std::lock_guard<std::mutex> lk(cam_mutex);
        cam_busy = false;
        ++stats.camera_frames;
      }
    });
  }
  for (std::int64_t k = 1; !stop.load(); ++k) {
    const TimeNs deadline = wall0 + k * tick;
    if (sched::monotonicNs() > deadline + tick) ++stats.late_ticks;
    sleepUntil(deadline);
    const TimeNs now = sim0 + k * tick;
    sim.step(now, bridge.command(now));
    packets.clear();
    sim.lidarPackets(prev, now, packets);
    for (const auto& p : packets) {
      if (lidar.send(p)) {
        ++stats.packets_sent;
      } else {
        ++stats.send_errors;
      }
    }
    if (now >= next_odom) {
      bridge.publishOdometry(sim.odometry());
      next_odom += odom_period;
    }
    if (bridge.wantsCamera() && now >= next_cam) {
      {
        std::lock_guard<std::mutex> lk(cam_mutex);
        if (cam_busy) {
          ++stats.camera_frames_skipped;
        } else {
          cam_t = now;
          cam_busy = true;
        }
      }
      cam_cv.notify_one();
      next_cam += cam_period;
    }
    prev = now;
    stats.sim_seconds = toSec(now - sim0);
    if (opt.duration_s > 0 && stats.sim_seconds >= opt.duration_s) break;
  }
  if (cam_thread.joinable()) {
    {
      std::lock_guard<std::mutex> lk(cam_mutex);
      cam_quit = true;
    }
    cam_cv.notify_one();
    cam_thread.join();
  }
  return stats;
}

}  // namespace vantage::sim
