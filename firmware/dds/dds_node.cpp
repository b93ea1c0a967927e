#include "firmware/dds/dds_node.h"

#include <dds/dds.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "drivers/detections/rle.h"
#include "ros_types.h"

namespace vantage::dds {
namespace {

enum class Qos { Reliable, BestEffort };

dds_qos_t* makeQos(Qos q, int depth) {
  dds_qos_t* qos = dds_create_qos();
  if (q == Qos::Reliable) {
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  } else {
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  }
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  return qos;
}

std::string check(dds_return_t rc, const std::string& what) {
  if (rc < 0) throw std::runtime_error("DDS: " + what + ": " + dds_strretcode(rc));
  return {};
}

builtin_interfaces_msg_dds__Time_ toTime(std::int64_t ns) {
  builtin_interfaces_msg_dds__Time_ t{};
  std::int64_t sec = ns / kNsPerSec;
  std::int64_t rem = ns % kNsPerSec;
  if (rem < 0) {
    rem += kNsPerSec;
    --sec;
  }
  t.sec = static_cast<std::int32_t>(sec);
  t.nanosec = static_cast<std::uint32_t>(rem);
  return t;
}

std::int64_t fromTime(const builtin_interfaces_msg_dds__Time_& t) {
  return static_cast<std::int64_t>(t.sec) * kNsPerSec + t.nanosec;
}

void toPose(const Pose3& T, geometry_msgs_msg_dds__Pose_& p) {
  const Quat q(T.linear());
  p.position = {T.translation().x(), T.translation().y(), T.translation().z()};
  p.orientation = {q.x(), q.y(), q.z(), q.w()};
}

bool fromPose(const geometry_msgs_msg_dds__Pose_& p, Pose3& T) {
  const double v[7] = {p.position.x,    p.position.y,    p.position.z,   p.orientation.x,
                       p.orientation.y, p.orientation.z, p.orientation.w};
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  Quat q(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
  if (q.norm() < 1e-6) return false;
  q.normalize();
  T = Pose3::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = Vec3(p.position.x, p.position.y, p.position.z);
  return true;
}

char* cstr(const std::string& s) { return const_cast<char*>(s.c_str()); }

struct Subscription {
  std::function<void(const void*)> deliver;
  dds_listener_t* listener = nullptr;
  dds_entity_t reader = 0;
};

void onDataAvailable(dds_entity_t reader, void* arg) {
  auto* sub = static_cast<Subscription*>(arg);
  constexpr int kBatch = 16;
  for (;;) {
    void* samples[kBatch] = {nullptr};
    dds_sample_info_t infos[kBatch];
    const int n = dds_take(reader, samples, infos, kBatch, kBatch);
    if (n <= 0) return;
    for (int i = 0; i < n; ++i) {
      if (infos[i].valid_data) sub->deliver(samples[i]);
    }
    dds_return_loan(reader, samples, n);
    if (n < kBatch) return;
  }
}

}  // namespace

std::string typeNameOf(const std::string& topic) {
  static const std::map<std::string, std::string> k = {
      {topics::kStatus, "vantage_msgs::msg::dds_::Status_"},
      {topics::kPath, "nav_msgs::msg::dds_::Path_"},
      {topics::kMap, "sensor_msgs::msg::dds_::PointCloud2_"},
      {topics::kCommand, "vantage_msgs::msg::dds_::Command_"},
      {topics::kOdom, "nav_msgs::msg::dds_::Odometry_"},
      {topics::kCloud, "sensor_msgs::msg::dds_::PointCloud2_"},
      {topics::kDetections, "vantage_msgs::msg::dds_::Detections_"},
      {topics::kImage, "sensor_msgs::msg::dds_::CompressedImage_"},
      {topics::kCmdVel, "geometry_msgs::msg::dds_::Twist_"},
  };
  auto it = k.find(topic);
  return it == k.end() ? std::string() : it->second;
}

struct Node::Impl {
  DdsConfig config;
  TimeMapping time;
  dds_entity_t participant = 0;
  std::mutex mutex;
  std::map<std::string, dds_entity_t> topics;   // by DDS topic name
  std::map<std::string, dds_entity_t> writers;  // by DDS topic name
  std::vector<std::unique_ptr<Subscription>> subs;
  std::atomic<std::uint64_t> rejected{0};

  dds_entity_t topic(const std::string& name, const dds_topic_descriptor_t* desc) {
    const std::string dds_name = "rt/" + name;
    auto it = topics.find(dds_name);
    if (it != topics.end()) return it->second;
    const dds_entity_t t = dds_create_topic(participant, desc, dds_name.c_str(), nullptr, nullptr);
    check(t, "create topic " + dds_name);
    topics[dds_name] = t;
    return t;
  }

  dds_entity_t writer(const std::string& name, const dds_topic_descriptor_t* desc, Qos q,
                      int depth) {
    std::lock_guard<std::mutex> lk(mutex);
    const std::string dds_name = "rt/" + name;
    auto it = writers.find(dds_name);
    if (it != writers.end()) return it->second;
    dds_qos_t* qos = makeQos(q, depth);
    const dds_entity_t w = dds_create_writer(participant, topic(name, desc), qos, nullptr);
    dds_delete_qos(qos);
    check(w, "create writer " + dds_name);
    writers[dds_name] = w;
    return w;
  }

  void subscribe(const std::string& name, const dds_topic_descriptor_t* desc, Qos q, int depth,
                 std::function<void(const void*)> fn) {
    std::lock_guard<std::mutex> lk(mutex);
    auto sub = std::make_unique<Subscription>();
    sub->deliver = std::move(fn);
    sub->listener = dds_create_listener(sub.get());
    dds_lset_data_available(sub->listener, onDataAvailable);
    dds_qos_t* qos = makeQos(q, depth);
    sub->reader = dds_create_reader(participant, topic(name, desc), qos, sub->listener);
    dds_delete_qos(qos);
    check(sub->reader, "create reader rt/" + name);
    subs.push_back(std::move(sub));
  }

  bool write(dds_entity_t w, const void* sample) { return dds_write(w, sample) >= 0; }

  std_msgs_msg_dds__Header_ header(TimeNs stamp, const std::string& frame) const {
    std_msgs_msg_dds__Header_ h{};
    h.stamp = toTime(time.toWire(stamp));
    h.frame_id = cstr(frame);
    return h;
  }
};

Node::Node(const DdsConfig& config, TimeMapping time) : impl_(std::make_unique<Impl>()) {
  impl_->config = config;
  impl_->time = time;
  if (!config.config_file.empty()) {
    const auto abs = std::filesystem::absolute(config.config_file);
    if (!std::filesystem::exists(abs)) {
      throw std::runtime_error("DDS: config_file " + abs.string() + " does not exist");
    }
    setenv("CYCLONEDDS_URI", ("file://" + abs.string()).c_str(), 1);
  }
  impl_->participant = dds_create_participant(config.domain_id, nullptr, nullptr);
  check(impl_->participant, "create participant on domain " + std::to_string(config.domain_id));
}

Node::~Node() {
  if (impl_->participant > 0) dds_delete(impl_->participant);
  for (auto& s : impl_->subs) dds_delete_listener(s->listener);
}

const TimeMapping& Node::time() const { return impl_->time; }
std::uint64_t Node::rejected() const { return impl_->rejected.load(); }

int Node::matchedReaders(const char* topic) const {
  std::lock_guard<std::mutex> lk(impl_->mutex);
  auto it = impl_->writers.find(std::string("rt/") + topic);
  if (it == impl_->writers.end()) return 0;
  dds_publication_matched_status_t st{};
  if (dds_get_publication_matched_status(it->second, &st) < 0) return 0;
  return static_cast<int>(st.current_count);
}

bool Node::publishOdometry(const Odometry& odom, const char* topic) {
  const auto w = impl_->writer(topic, &nav_msgs_msg_dds__Odometry__desc, Qos::Reliable, 10);
  nav_msgs_msg_dds__Odometry_ m{};
  m.header = impl_->header(odom.stamp, impl_->config.world_frame);
  m.child_frame_id = cstr(impl_->config.body_frame);
  toPose(odom.T_W_B, m.pose.pose);
  m.twist.twist.linear = {odom.B_v.x(), odom.B_v.y(), odom.B_v.z()};
  m.twist.twist.angular = {odom.B_w.x(), odom.B_w.y(), odom.B_w.z()};
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      m.pose.covariance[r * 6 + c] = odom.pose_covariance(r, c);
      m.twist.covariance[r * 6 + c] = odom.twist_covariance(r, c);
    }
  }
  return impl_->write(w, &m);
}

bool Node::publishCmdVel(const VelocityCommand& cmd, const char* topic) {
  const auto w = impl_->writer(topic, &geometry_msgs_msg_dds__Twist__desc, Qos::Reliable, 10);
  geometry_msgs_msg_dds__Twist_ m{};
  m.linear.x = cmd.v_mps;
  m.linear.y = cmd.vy_mps;
  m.angular.z = cmd.w_radps;
  return impl_->write(w, &m);
}

bool Node::publishPath(const StampedPath& path, const char* topic) {
  const auto w = impl_->writer(topic, &nav_msgs_msg_dds__Path__desc, Qos::Reliable, 2);
  std::vector<geometry_msgs_msg_dds__PoseStamped_> poses(path.W_poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    poses[i].header = impl_->header(path.stamp, impl_->config.world_frame);
    toPose(path.W_poses[i], poses[i].pose);
  }
  nav_msgs_msg_dds__Path_ m{};
  m.header = impl_->header(path.stamp, impl_->config.world_frame);
  m.poses._buffer = poses.data();
  m.poses._length = m.poses._maximum = static_cast<std::uint32_t>(poses.size());
  m.poses._release = false;
  return impl_->write(w, &m);
}

bool Node::publishStatus(const StatusMessage& s, const char* topic) {
  const auto w = impl_->writer(topic, &vantage_msgs_msg_dds__Status__desc, Qos::Reliable, 10);
  vantage_msgs_msg_dds__Status_ m{};
  m.header = impl_->header(s.stamp, impl_->config.world_frame);
  m.mission_state = cstr(s.mission_state);
  m.saesm_state = cstr(s.saesm_state);
  m.failure = cstr(s.failure);
  m.sim_time_s = s.sim_time_s;
  m.map_completeness = s.map_completeness;
  m.vp_completeness = s.vp_completeness;
  m.path_length_m = s.path_length_m;
  m.recoveries = s.recoveries;
  m.objects = s.objects;
  m.realtime_factor = s.realtime_factor;
  m.healthy = s.healthy;
  return impl_->write(w, &m);
}

bool Node::publishCloud(const StampedCloud& cloud, const char* topic) {
  const auto w = impl_->writer(topic, &sensor_msgs_msg_dds__PointCloud2__desc, Qos::Reliable, 1);
  static const std::string names[3] = {"x", "y", "z"};
  sensor_msgs_msg_dds__PointField_ fields[3];
  for (int i = 0; i < 3; ++i) {
    fields[i].name = cstr(names[i]);
    fields[i].offset = 4 * i;
    fields[i].datatype = 7;  // sensor_msgs/PointField FLOAT32
    fields[i].count = 1;
  }
  sensor_msgs_msg_dds__PointCloud2_ m{};
  m.header = impl_->header(cloud.stamp,
                           cloud.frame_id.empty() ? impl_->config.world_frame : cloud.frame_id);
  m.height = 1;
  m.width = static_cast<std::uint32_t>(cloud.points.size());
  m.fields._buffer = fields;
  m.fields._length = m.fields._maximum = 3;
  m.is_bigendian = false;
  m.point_step = 12;
  m.row_step = 12 * m.width;
  static_assert(sizeof(Vec3f) == 12, "Vec3f must be three packed floats");
  m.data._buffer = reinterpret_cast<std::uint8_t*>(const_cast<Vec3f*>(cloud.points.data()));
  m.data._length = m.data._maximum = m.row_step;
  m.is_dense = true;
  return impl_->write(w, &m);
}

bool Node::publishCommand(const std::string& command, TimeNs stamp, const char* topic) {
  const auto w = impl_->writer(topic, &vantage_msgs_msg_dds__Command__desc, Qos::Reliable, 10);
  vantage_msgs_msg_dds__Command_ m{};
  m.header = impl_->header(stamp, impl_->config.world_frame);
  m.command = cstr(command);
  return impl_->write(w, &m);
}

bool Node::publishImage(const CameraFrame& frame, int jpeg_quality, const char* topic) {
  const auto w =
      impl_->writer(topic, &sensor_msgs_msg_dds__CompressedImage__desc, Qos::BestEffort, 2);
  std::vector<std::uint8_t> jpeg;
  if (frame.bgr.empty() ||
      !cv::imencode(".jpg", frame.bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality})) {
    return false;
  }
  static const std::string format = "jpeg";
  sensor_msgs_msg_dds__CompressedImage_ m{};
  m.header = impl_->header(frame.stamp, "spot_cam");
  m.format = cstr(format);
  m.data._buffer = jpeg.data();
  m.data._length = m.data._maximum = static_cast<std::uint32_t>(jpeg.size());
  return impl_->write(w, &m);
}

void Node::onOdometry(std::function<void(const Odometry&)> fn, const char* topic) {
  impl_->subscribe(topic, &nav_msgs_msg_dds__Odometry__desc, Qos::BestEffort, 50,
                   [this, fn](const void* p) {
                     const auto& m = *static_cast<const nav_msgs_msg_dds__Odometry_*>(p);
                     Odometry o;
                     o.stamp = impl_->time.toInternal(fromTime(m.header.stamp));
                     if (!fromPose(m.pose.pose, o.T_W_B)) {
                       ++impl_->rejected;
                       return;
                     }
                     const auto& t = m.twist.twist;
                     o.B_v = Vec3(t.linear.x, t.linear.y, t.linear.z);
                     o.B_w = Vec3(t.angular.x, t.angular.y, t.angular.z);
                     for (int r = 0; r < 6; ++r) {
                       for (int c = 0; c < 6; ++c) {
                         o.pose_covariance(r, c) = m.pose.covariance[r * 6 + c];
                         o.twist_covariance(r, c) = m.twist.covariance[r * 6 + c];
                       }
                     }
                     fn(o);
                   });
}

void Node::onCmdVel(std::function<void(const VelocityCommand&)> fn, const char* topic) {
  impl_->subscribe(topic, &geometry_msgs_msg_dds__Twist__desc, Qos::BestEffort, 10,
                   [this, fn](const void* p) {
                     const auto& m = *static_cast<const geometry_msgs_msg_dds__Twist_*>(p);
                     if (!std::isfinite(m.linear.x) || !std::isfinite(m.linear.y) ||
                         !std::isfinite(m.angular.z)) {
                       ++impl_->rejected;
                       return;
                     }
                     VelocityCommand c;
                     c.v_mps = m.linear.x;
                     c.vy_mps = m.linear.y;
                     c.w_radps = m.angular.z;
                     fn(c);
                   });
}

void Node::onStatus(std::function<void(const StatusMessage&)> fn, const char* topic) {
  impl_->subscribe(topic, &vantage_msgs_msg_dds__Status__desc, Qos::BestEffort, 10,
                   [this, fn](const void* p) {
                     const auto& m = *static_cast<const vantage_msgs_msg_dds__Status_*>(p);
                     StatusMessage s;
                     s.stamp = impl_->time.toInternal(fromTime(m.header.stamp));
                     s.mission_state = m.mission_state ? m.mission_state : "";
                     s.saesm_state = m.saesm_state ? m.saesm_state : "";
                     s.failure = m.failure ? m.failure : "";
                     s.sim_time_s = m.sim_time_s;
                     s.map_completeness = m.map_completeness;
                     s.vp_completeness = m.vp_completeness;
                     s.path_length_m = m.path_length_m;
                     s.recoveries = m.recoveries;
                     s.objects = m.objects;
                     s.realtime_factor = m.realtime_factor;
                     s.healthy = m.healthy;
                     fn(s);
                   });
}

void Node::onCommand(std::function<void(const std::string&)> fn, const char* topic) {
  impl_->subscribe(topic, &vantage_msgs_msg_dds__Command__desc, Qos::Reliable, 10,
                   [fn](const void* p) {
                     const auto& m = *static_cast<const vantage_msgs_msg_dds__Command_*>(p);
                     fn(m.command ? m.command : "");
                   });
}

void Node::onCloud(std::function<void(const StampedCloud&)> fn, const char* topic) {
  impl_->subscribe(
      topic, &sensor_msgs_msg_dds__PointCloud2__desc, Qos::BestEffort, 5,
      [this, fn](const void* p) {
        const auto& m = *static_cast<const sensor_msgs_msg_dds__PointCloud2_*>(p);
        // Find float32 x, y, z fields; anything else is rejected with a count.
        int off[3] = {-1, -1, -1};
        for (std::uint32_t i = 0; i < m.fields._length; ++i) {
          const auto& f = m.fields._buffer[i];
          if (!f.name || f.datatype != 7) continue;
          if (!std::strcmp(f.name, "x")) off[0] = static_cast<int>(f.offset);
          if (!std::strcmp(f.name, "y")) off[1] = static_cast<int>(f.offset);
          if (!std::strcmp(f.name, "z")) off[2] = static_cast<int>(f.offset);
        }
        const std::uint64_t n = static_cast<std::uint64_t>(m.width) * m.height;
        if (off[0] < 0 || off[1] < 0 || off[2] < 0 || m.is_bigendian || m.point_step < 12 ||
            n * m.point_step > m.data._length || off[0] + 4 > static_cast<int>(m.point_step) ||
            off[1] + 4 > static_cast<int>(m.point_step) ||
            off[2] + 4 > static_cast<int>(m.point_step)) {
          ++impl_->rejected;
          return;
        }
        StampedCloud c;
        c.stamp = impl_->time.toInternal(fromTime(m.header.stamp));
        c.frame_id = m.header.frame_id ? m.header.frame_id : "";
        c.points.reserve(n);
        for (std::uint64_t i = 0; i < n; ++i) {
          const std::uint8_t* base = m.data._buffer + i * m.point_step;
          float xyz[3];
          for (int k = 0; k < 3; ++k) std::memcpy(&xyz[k], base + off[k], 4);
          if (std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2])) {
            c.points.emplace_back(xyz[0], xyz[1], xyz[2]);
          }
        }
        fn(c);
      });
}

void Node::onImage(std::function<void(const CameraFrame&)> fn, const char* topic) {
  impl_->subscribe(topic, &sensor_msgs_msg_dds__CompressedImage__desc, Qos::BestEffort, 2,
                   [this, fn](const void* p) {
                     const auto& m = *static_cast<const sensor_msgs_msg_dds__CompressedImage_*>(p);
                     CameraFrame f;
                     f.stamp = impl_->time.toInternal(fromTime(m.header.stamp));
                     if (m.data._length == 0) {
                       ++impl_->rejected;
                       return;
                     }
                     const cv::Mat raw(1, static_cast<int>(m.data._length), CV_8U,
                                       const_cast<std::uint8_t*>(m.data._buffer));
                     f.bgr = cv::imdecode(raw, cv::IMREAD_COLOR);
                     if (f.bgr.empty()) {
                       ++impl_->rejected;
                       return;
                     }
                     f.model.width = f.bgr.cols;
                     f.model.height = f.bgr.rows;
                     fn(f);
                   });
}

bool Node::publishDetections(const DetectionFrame& frame, int image_width, int image_height,
                             const char* topic) {
  const auto w = impl_->writer(topic, &vantage_msgs_msg_dds__Detections__desc, Qos::Reliable, 4);
  std::vector<vantage_msgs_msg_dds__Detection_> dets(frame.detections.size());
  std::vector<detections::RleMask> runs(frame.detections.size());
  for (std::size_t i = 0; i < frame.detections.size(); ++i) {
    const Detection& d = frame.detections[i];
    runs[i] = detections::encodeMask(d.mask);
    vantage_msgs_msg_dds__Detection_& m = dets[i];
    m.track_id = d.track_id;
    m.label = cstr(d.label);
    m.score = d.score;
    m.x = d.box.x;
    m.y = d.box.y;
    m.width = d.box.width;
    m.height = d.box.height;
    m.mask_rle._buffer = runs[i].runs.data();
    m.mask_rle._length = m.mask_rle._maximum = static_cast<std::uint32_t>(runs[i].runs.size());
  }
  vantage_msgs_msg_dds__Detections_ m{};
  m.header = impl_->header(frame.stamp, "spot_cam");
  m.image_width = static_cast<std::uint32_t>(image_width);
  m.image_height = static_cast<std::uint32_t>(image_height);
  m.detections._buffer = dets.data();
  m.detections._length = m.detections._maximum = static_cast<std::uint32_t>(dets.size());
  return impl_->write(w, &m);
}

void Node::onDetections(std::function<void(const DetectionFrame&, int, int)> fn,
                        const char* topic) {
  impl_->subscribe(
      topic, &vantage_msgs_msg_dds__Detections__desc, Qos::Reliable, 4, [this, fn](const void* p) {
        const auto& m = *static_cast<const vantage_msgs_msg_dds__Detections_*>(p);
        const std::int64_t iw = m.image_width, ih = m.image_height;
        DetectionFrame f;
        f.stamp = impl_->time.toInternal(fromTime(m.header.stamp));
        if (detections::checkImageSize(iw, ih) != detections::DecodeError::None ||
            m.detections._length > detections::kMaxDetections) {
          ++impl_->rejected;
          return;
        }
        std::uint64_t area = 0;
        for (std::uint32_t i = 0; i < m.detections._length; ++i) {
          const auto& d = m.detections._buffer[i];
          area += static_cast<std::uint64_t>(std::max(0, d.width)) *
                  static_cast<std::uint64_t>(std::max(0, d.height));
          if (!d.label ||
              detections::checkDetection(d.x, d.y, d.width, d.height, d.score, std::strlen(d.label),
                                         iw, ih) != detections::DecodeError::None ||
              area > detections::kMaxTotalMaskArea) {
            ++impl_->rejected;
            return;
          }
          Detection det;
          det.track_id = d.track_id;
          det.label = d.label;
          det.score = d.score;
          det.box = cv::Rect(d.x, d.y, d.width, d.height);
          detections::RleMask rle;
          rle.width = d.width;
          rle.height = d.height;
          rle.runs.assign(d.mask_rle._buffer, d.mask_rle._buffer + d.mask_rle._length);
          try {
            det.mask = detections::decodeMask(rle);
          } catch (const std::invalid_argument&) {
            ++impl_->rejected;
            return;
          }
          f.detections.push_back(std::move(det));
        }
        fn(f, static_cast<int>(iw), static_cast<int>(ih));
      });
}

}  // namespace vantage::dds
