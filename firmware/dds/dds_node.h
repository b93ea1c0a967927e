// The DDS bridge: vantage's topics on Cyclone DDS with ROS 2 names and types (rt/<topic>,
// pkg::msg::dds_::Name_), so ROS 2 nodes — FAST-LIO2's odometry, a YOLOv8-seg detector, a Spot
// driver's cmd_vel — and tools on the same domain talk to vantage without a ROS install.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/common/config_fields.h"
#include "core/common/time.h"
#include "core/geometry/types.h"
#include "core/sensors/camera_frame.h"
#include "core/sensors/odometry.h"

namespace vantage::dds {

struct DdsConfig {
  bool enabled = true;
  int domain_id = 0;
  std::string config_file;  // Cyclone XML (CYCLONEDDS_URI) if set, e.g. config/dds/loopback.xml
  std::string world_frame = "map";
  std::string body_frame = "base_link";
  double map_rate_hz = 0.5;  // rt/vantage/map is rate limited

  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled, "publish and subscribe over DDS");
    v.field("domain_id", domain_id, "DDS domain (ROS_DOMAIN_ID)", cfg::Range{0, 232}, "");
    v.field("config_file", config_file, "Cyclone DDS XML configuration ('' = environment)");
    v.field("world_frame", world_frame, "frame_id of world-frame messages");
    v.field("body_frame", body_frame, "frame_id of the robot body");
    v.field("map_rate_hz", map_rate_hz, "rate of rt/vantage/map", cfg::Range{0.01, 10}, "Hz");
  }
};

// Stamps on the wire are ROS time (ns since the Unix epoch, or sim time); inside vantage they
// are scheduler time. wire = internal + offset_ns.
struct TimeMapping {
  std::int64_t offset_ns = 0;
  TimeNs toInternal(std::int64_t wire_ns) const { return wire_ns - offset_ns; }
  std::int64_t toWire(TimeNs t) const { return t + offset_ns; }
};

// vantage_msgs/Status.
struct StatusMessage {
  TimeNs stamp = 0;
  std::string mission_state;
  std::string saesm_state;
  std::string failure;
  double sim_time_s = 0;
  double map_completeness = 0;
  double vp_completeness = 0;
  double path_length_m = 0;
  std::uint32_t recoveries = 0;
  std::uint32_t objects = 0;
  double realtime_factor = 0;
  bool healthy = true;
};

struct StampedPath {
  TimeNs stamp = 0;
  std::vector<Pose3> W_poses;
};

struct StampedCloud {
  TimeNs stamp = 0;
  std::string frame_id;
  std::vector<Vec3f> points;
};

// Topic names (without the rt/ prefix DDS carries for ROS 2).
namespace topics {
inline constexpr const char* kStatus = "vantage/status";
inline constexpr const char* kPath = "vantage/path";
inline constexpr const char* kMap = "vantage/map";
inline constexpr const char* kCommand = "vantage/command";
inline constexpr const char* kOdom = "odom";
inline constexpr const char* kCloud = "cloud_registered";
inline constexpr const char* kDetections = "detections";
inline constexpr const char* kImage = "spot_cam/image/compressed";
inline constexpr const char* kCmdVel = "cmd_vel";
}  // namespace topics

// The DDS type name of a topic's message, e.g. "nav_msgs::msg::dds_::Odometry_".
std::string typeNameOf(const std::string& topic);

class Node {
 public:
  // Creates the participant; throws std::runtime_error naming the DDS error.
  Node(const DdsConfig& config, TimeMapping time = {});
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  // Publishers (each creates its writer on first use). Return false if DDS refused the write.
  bool publishOdometry(const Odometry& odom, const char* topic = topics::kOdom);
  bool publishCmdVel(const VelocityCommand& cmd, const char* topic = topics::kCmdVel);
  bool publishPath(const StampedPath& path, const char* topic = topics::kPath);
  bool publishStatus(const StatusMessage& status, const char* topic = topics::kStatus);
  bool publishCloud(const StampedCloud& cloud, const char* topic = topics::kMap);
  bool publishCommand(const std::string& command, TimeNs stamp,
                      const char* topic = topics::kCommand);
  // JPEG-encodes the frame (sensor_msgs/CompressedImage, format "jpeg").
  bool publishImage(const CameraFrame& frame, int jpeg_quality = 85,
                    const char* topic = topics::kImage);
  // vantage_msgs/Detections: the detections made on the image stamped frame.stamp, of
  // image_width × image_height pixels; masks run-length encoded over their boxes.
  bool publishDetections(const DetectionFrame& frame, int image_width, int image_height,
                         const char* topic = topics::kDetections);

  // Subscriptions: the callback runs on a DDS receive thread; keep it short (push into a
  // channel). Malformed messages are counted in rejected() and not delivered.
  void onOdometry(std::function<void(const Odometry&)> fn, const char* topic = topics::kOdom);
  void onCmdVel(std::function<void(const VelocityCommand&)> fn,
                const char* topic = topics::kCmdVel);
  void onStatus(std::function<void(const StatusMessage&)> fn, const char* topic = topics::kStatus);
  void onCommand(std::function<void(const std::string&)> fn, const char* topic = topics::kCommand);
  void onCloud(std::function<void(const StampedCloud&)> fn, const char* topic = topics::kCloud);
  // Decodes JPEG/PNG into frame.bgr; the camera model is left at its defaults for the caller.
  void onImage(std::function<void(const CameraFrame&)> fn, const char* topic = topics::kImage);
  // Delivers (frame, image_width, image_height). A message with a box outside its image, a
  // score outside [0, 1], runs that do not cover the box, or more than 4096 detections is
  // counted in rejected() and not delivered.
  void onDetections(std::function<void(const DetectionFrame&, int, int)> fn,
                    const char* topic = topics::kDetections);

  // Number of matched remote readers of a topic we publish (0 before first publish).
  int matchedReaders(const char* topic) const;
  std::uint64_t rejected() const;
  const TimeMapping& time() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage::dds
