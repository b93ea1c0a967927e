// The edge of a realtime mission (platform hil | robot): real sockets and DDS feed the same
// channels the simulator feeds in lockstep, and the safety task's commands leave through it.
// Implemented in firmware/mission/realtime_io.cpp; the mission only sees this interface.
#pragma once

#include <memory>
#include <string>

#include "core/mapping/occupancy_map.h"
#include "core/sensors/odometry.h"
#include "firmware/mission/events.h"
#include "firmware/mission/mission_state.h"
#include "firmware/settings.h"
#include "scheduler/channel.h"

namespace vantage {

// Where a platform pushes what it receives (each push wakes the task fed by that channel).
struct PlatformChannels {
  sched::BoundedQueue<Packet>* packets = nullptr;  // Ouster lidar UDP payloads
  sched::BoundedQueue<std::shared_ptr<const FrameIn>>* frames = nullptr;  // camera + detections
  sched::BoundedQueue<Odometry>* odometry = nullptr;  // SLAM / base odometry (body in world)
};

class PlatformIo {
 public:
  virtual ~PlatformIo() = default;
  // The Ouster metadata JSON of the sensor (from hardware.ouster_metadata).
  virtual std::string lidarMetadataJson() const = 0;
  // Starts receiving on sockets/DDS into the channels (scheduler clock zero = `epoch_ns` of
  // CLOCK_MONOTONIC; stamps arriving on other clocks are mapped onto it).
  virtual void start(const PlatformChannels& channels, std::int64_t epoch_monotonic_ns) = 0;
  virtual void stop() = 0;
  // The safety task's command, 100 Hz (limits applied before it leaves).
  virtual void sendCommand(const VelocityCommand& cmd) = 0;
  // The status task's report, 10 Hz (rt/vantage/status, path).
  virtual void publish(const Progress& progress, const SafetyStatus* safety) = 0;
  // The newest map snapshot (shared, immutable), handed over by the status task: its occupied
  // cells leave as rt/vantage/map at dds.map_rate_hz, converted off the task's thread.
  virtual void offerMap(std::shared_ptr<const mapping::OccupancyMap> map, TimeNs stamp) = 0;
  // Operator commands received since the last call ("abort", "pause", ...).
  virtual std::vector<std::string> takeCommands() = 0;
  // One line on what it is connected to, for the log.
  virtual std::string describe() const = 0;
};

// The platform of cfg.mission.platform ("hil" or "robot"); throws std::runtime_error naming
// what is missing (metadata file, port in use, DDS domain).
std::unique_ptr<PlatformIo> makeRealtimeIo(const VantageConfig& cfg, EventLog& events);

}  // namespace vantage
