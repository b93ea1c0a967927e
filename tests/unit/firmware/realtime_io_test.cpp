// The realtime platform I/O against real sockets and a real DDS domain on loopback: Ouster
// packets in over UDP, odometry / images / operator commands in and cmd_vel out over DDS.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "core/mapping/occupancy_map.h"
#include "drivers/ouster/metadata.h"
#include "drivers/ouster/packet.h"
#include "drivers/ouster/scan_assembler.h"
#include "drivers/ouster/udp_source.h"
#include "firmware/dds/dds_node.h"
#include "firmware/mission/platform_io.h"
#include "scheduler/clock.h"
#include "tests/unit/dds_test_util.h"

namespace vantage {
namespace {
namespace fs = std::filesystem;

using sched::monotonicNs;  // the scheduler's CLOCK_MONOTONIC reading
using test::realtimeNs;
using test::waitFor;

// A UDP port nobody holds right now (the kernel's pick for port 0).
int freeUdpPort() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

// 512x10 keeps the test small: 32 packets of 16 columns per frame.
ouster::Metadata testMetadata() {
  return ouster::makeOs1_128(512, 10, ouster::Profile::Rng19Rfl8Sig16Nir16);
}

class RealtimeIoTest : public ::testing::Test {
 protected:
  // Each DDS test passes its own domain (ctest runs tests in parallel processes; dds_test uses
  // 100..199; ROS 2 allows at most 232).
  VantageConfig config(int domain) {
    VantageConfig c;
    c.mission.platform = "hil";
    c.hardware.ouster_metadata = metadata_file_.string();
    c.hardware.ouster_bind = "127.0.0.1";
    c.hardware.ouster_lidar_port = freeUdpPort();
    c.hardware.camera_source = "dds";
    c.dds.domain_id = domain;
    c.dds.config_file = std::string(VANTAGE_SOURCE_DIR) + "/config/dds/loopback.xml";
    return c;
  }
  dds::DdsConfig peer(const VantageConfig& c) { return c.dds; }

  void SetUp() override {
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = fs::temp_directory_path() / ("vantage_rtio_" + name + "_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    metadata_file_ = dir_ / "os1.json";
    std::ofstream(metadata_file_) << ouster::toJson(testMetadata());
  }
  void TearDown() override { fs::remove_all(dir_); }

  PlatformChannels channels() { return {&packets_, &frames_, &odometry_}; }

  fs::path dir_, metadata_file_;
  EventLog events_;
  sched::BoundedQueue<Packet> packets_{"packets", 16384};
  sched::BoundedQueue<std::shared_ptr<const FrameIn>> frames_{"frames", 16};
  sched::BoundedQueue<Odometry> odometry_{"odometry", 1024};
};

TEST_F(RealtimeIoTest, LidarPacketsArriveStampedOnTheSchedulerClock) {
  const VantageConfig cfg = config(201);
  auto io = makeRealtimeIo(cfg, events_);
  EXPECT_NE(io->describe().find("127.0.0.1:" + std::to_string(cfg.hardware.ouster_lidar_port)),
            std::string::npos)
      << io->describe();
  EXPECT_NE(io->describe().find("domain 201"), std::string::npos) << io->describe();
  EXPECT_EQ(ouster::parseMetadata(io->lidarMetadataJson()).columns_per_frame, 512);

  const TimeNs epoch = monotonicNs();
  io->start(channels(), epoch);

  // Two frames of real sensor packets, on a sensor clock unrelated to ours (2 h since boot),
  // sent at the sensor's rate.
  const ouster::Metadata meta = testMetadata();
  const ouster::PacketFormat format(meta);
  const int per_packet = format.columnsPerPacket();
  const int packets_per_frame = meta.columns_per_frame / per_packet;
  const double dt_col = 1e9 / meta.frame_rate_hz / meta.columns_per_frame;
  const TimeNs sensor0 = 7200 * kNsPerSec;
  auto sensorTime = [&](int frame, int mid) {
    return sensor0 + std::llround((frame * meta.columns_per_frame + mid) * dt_col);
  };
  std::vector<Packet> sent;
  for (int f = 0; f < 2; ++f) {
    for (int k = 0; k < packets_per_frame; ++k) {
      ouster::LidarPacketColumns in;
      in.resize(format);
      in.frame_id = static_cast<std::uint32_t>(100 + f);
      for (int c = 0; c < per_packet; ++c) {
        auto& col = in.columns[c];
        col.measurement_id = static_cast<std::uint16_t>(k * per_packet + c);
        col.timestamp_ns = static_cast<std::uint64_t>(sensorTime(f, col.measurement_id));
        col.valid = true;
        for (int p = 0; p < format.pixelsPerColumn(); ++p)
          col.pixels[p].range_mm = 1000u + static_cast<std::uint32_t>(p * 10 + c);
      }
      Packet bytes;
      ouster::encodeLidarPacket(format, in, bytes);
      sent.push_back(std::move(bytes));
    }
  }
  ouster::UdpSender sender("127.0.0.1", cfg.hardware.ouster_lidar_port);
  const TimeNs before = monotonicNs() - epoch;
  const auto period = std::chrono::nanoseconds(std::llround(per_packet * dt_col));
  auto next = std::chrono::steady_clock::now();
  const std::array<std::uint8_t, 40> junk{};  // a stray datagram mid-frame changes nothing
  for (std::size_t i = 0; i < sent.size(); ++i) {
    std::this_thread::sleep_until(next);  // pacing, as the sensor sends
    ASSERT_TRUE(sender.send(sent[i].data(), sent[i].size()));
    if (i == 5) {
      ASSERT_TRUE(sender.send(junk.data(), junk.size()));
    }
    next += period;
  }
  // Only this test's packets count: the port is the kernel's pick of a free one, and another
  // process's traffic (a DDS participant's datagrams, say) can reach it after the pick. The
  // I/O passes such datagrams on for the assembler to count as not this sensor's packets.
  auto ours = [&](const Packet& p) {
    ouster::LidarPacketView v;
    return ouster::parseLidarPacket(format, p, v) == ouster::PacketStatus::Ok &&
           (v.frameId() == 100 || v.frameId() == 101);
  };
  std::vector<Packet> got;
  ASSERT_TRUE(waitFor([&] {
    std::vector<Packet> batch;
    packets_.drain(batch);
    for (Packet& p : batch)
      if (ours(p)) got.push_back(std::move(p));
    return got.size() >= sent.size();
  })) << got.size()
      << " of " << sent.size() << " packets arrived";
  const TimeNs after = monotonicNs() - epoch;
  ASSERT_EQ(got.size(), sent.size());

  // Same packets (valid CRC after the rewrite), column times on the scheduler clock:
  // monotonic, the sensor's column spacing kept exactly, within the time they were sent in.
  ouster::ScanAssembler assembler(meta);
  TimeNs prev = std::numeric_limits<TimeNs>::min();
  TimeNs frame_first[2] = {0, 0};
  for (std::size_t i = 0; i < got.size(); ++i) {
    ouster::LidarPacketView v, sv;
    ASSERT_EQ(ouster::parseLidarPacket(format, got[i], v), ouster::PacketStatus::Ok) << i;
    ASSERT_EQ(ouster::parseLidarPacket(format, sent[i], sv), ouster::PacketStatus::Ok);
    const int f = static_cast<int>(i) / packets_per_frame;
    EXPECT_EQ(v.frameId(), sv.frameId());
    for (int c = 0; c < per_packet; ++c) {
      ASSERT_EQ(v.measurementId(c), sv.measurementId(c));
      EXPECT_EQ(v.rangeMm(c, 17), sv.rangeMm(c, 17));
      const auto t = static_cast<TimeNs>(v.columnTimestampNs(c));
      EXPECT_GT(t, prev) << "packet " << i << " column " << c;
      prev = t;
      EXPECT_GE(t, before - 50 * kNsPerMs);
      EXPECT_LE(t, after);
      const int mid = v.measurementId(c);
      if (i % packets_per_frame == 0 && c == 0) frame_first[f] = t;
      EXPECT_EQ(t - frame_first[f], sensorTime(f, mid) - sensorTime(f, 0)) << "column " << mid;
    }
    EXPECT_EQ(assembler.addPacket(got[i]), ouster::PacketStatus::Ok);
  }
  // The mission's assembler makes complete scans of them, stamped in scheduler time.
  int scans = 0;
  while (auto scan = assembler.popScan()) {
    ++scans;
    EXPECT_TRUE(scan->complete);
    EXPECT_GE(scan->column_time_ns.front(), before - 50 * kNsPerMs);
    EXPECT_LE(scan->column_time_ns.back(), after);
  }
  EXPECT_EQ(scans, 2);
  io->stop();
  io->stop();  // idempotent
}

TEST_F(RealtimeIoTest, OdometryAndImagesArriveOverDdsOnTheSchedulerClock) {
  const VantageConfig cfg = config(202);
  auto io = makeRealtimeIo(cfg, events_);
  const TimeNs epoch = monotonicNs();
  io->start(channels(), epoch);
  dds::Node pub(peer(cfg));  // ROS time on the wire: CLOCK_REALTIME ns

  Odometry o;
  o.T_W_B = poseFromXyzRpy(3.25, -1.5, 0.2, 0.01, -0.02, 1.1);
  o.B_v = Vec3(0.7, 0.0, 0.0);
  o.B_w = Vec3(0.0, 0.0, -0.4);
  TimeNs published_at = 0;  // scheduler time of the last publish
  ASSERT_TRUE(waitFor([&] {
    o.stamp = realtimeNs();
    published_at = monotonicNs() - epoch;
    pub.publishOdometry(o);
    return odometry_.size() > 0;
  }));
  std::vector<Odometry> got;
  odometry_.drain(got);
  const Odometry& r = got.back();
  EXPECT_TRUE(r.T_W_B.isApprox(o.T_W_B, 1e-12));
  EXPECT_DOUBLE_EQ(r.B_v.x(), 0.7);
  EXPECT_DOUBLE_EQ(r.B_w.z(), -0.4);
  // A wall-clock stamp maps onto the scheduler clock: within a few ms of when it was sent.
  EXPECT_NEAR(static_cast<double>(r.stamp), static_cast<double>(published_at), 50e6);

  CameraFrame img;
  img.bgr = cv::Mat(96, 192, CV_8UC3, cv::Scalar(20, 120, 220));
  ASSERT_TRUE(waitFor([&] {
    img.stamp = realtimeNs();
    pub.publishImage(img);
    return frames_.size() > 0;
  }));
  std::vector<std::shared_ptr<const FrameIn>> frames;
  frames_.drain(frames);
  const FrameIn& f = *frames.back();
  EXPECT_EQ(f.frame.bgr.cols, cfg.sim.camera.model.width);  // the configured model's size
  EXPECT_EQ(f.frame.bgr.rows, cfg.sim.camera.model.height);
  EXPECT_TRUE(f.frame.T_B_C.isApprox(cfg.robot.camera.pose()));
  EXPECT_TRUE(f.detections.detections.empty());  // no detector: an empty set, never invented
  EXPECT_EQ(f.detections.stamp, f.frame.stamp);
  EXPECT_GT(f.frame.stamp, 0);
  EXPECT_LE(f.frame.stamp, monotonicNs() - epoch);
}

// A frame goes on with the detections made on it (same stamp), scaled from the detector's image
// size to the camera model; a frame whose detections never come goes on without any.
TEST_F(RealtimeIoTest, FramesCarryTheirDetectionsScaledToTheCameraModel) {
  const VantageConfig cfg = config(209);
  auto io = makeRealtimeIo(cfg, events_);
  const TimeNs epoch = monotonicNs();
  io->start(channels(), epoch);
  dds::Node pub(peer(cfg));
  const int W = cfg.sim.camera.model.width, H = cfg.sim.camera.model.height;
  CameraFrame img;
  img.bgr = cv::Mat(H / 2, W / 2, CV_8UC3, cv::Scalar(20, 120, 220));  // half the model's size
  DetectionFrame dets;
  Detection d;
  d.track_id = 7;
  d.label = "chair";
  d.score = 0.9f;
  d.box = cv::Rect(W / 8, H / 8, 40, 30);
  d.mask = cv::Mat(30, 40, CV_8U, cv::Scalar(255));
  dets.detections.push_back(d);
  std::vector<std::shared_ptr<const FrameIn>> frames;
  ASSERT_TRUE(waitFor([&] {
    img.stamp = realtimeNs();
    dets.stamp = img.stamp;
    pub.publishDetections(dets, img.bgr.cols, img.bgr.rows);
    pub.publishImage(img);
    frames_.drain(frames);
    return std::any_of(frames.begin(), frames.end(),
                       [](const auto& f) { return !f->detections.detections.empty(); });
  }));
  const auto it = std::find_if(frames.begin(), frames.end(),
                               [](const auto& f) { return !f->detections.detections.empty(); });
  const FrameIn& f = **it;
  EXPECT_EQ(f.detections.stamp, f.frame.stamp);
  ASSERT_EQ(f.detections.detections.size(), 1u);
  const Detection& e = f.detections.detections[0];
  EXPECT_EQ(e.track_id, 7);
  EXPECT_EQ(e.label, "chair");
  EXPECT_EQ(e.box, cv::Rect(2 * d.box.x, 2 * d.box.y, 80, 60));
  EXPECT_EQ(e.mask.size(), cv::Size(80, 60));
  EXPECT_EQ(cv::countNonZero(e.mask), 80 * 60);
}

TEST_F(RealtimeIoTest, CommandsLeaveAsCmdVel) {
  const VantageConfig cfg = config(203);
  auto io = makeRealtimeIo(cfg, events_);
  io->start(channels(), monotonicNs());
  dds::Node base(peer(cfg));
  std::mutex m;
  std::vector<VelocityCommand> cmds;
  base.onCmdVel([&](const VelocityCommand& c) {
    std::lock_guard<std::mutex> lk(m);
    cmds.push_back(c);
  });
  ASSERT_TRUE(waitFor([&] {
    io->sendCommand({0, 0.45, -0.2});
    std::lock_guard<std::mutex> lk(m);
    return !cmds.empty();
  }));
  std::lock_guard<std::mutex> lk(m);
  EXPECT_DOUBLE_EQ(cmds.front().v_mps, 0.45);
  EXPECT_DOUBLE_EQ(cmds.front().w_radps, -0.2);
}

TEST_F(RealtimeIoTest, OperatorAbortIsTakenAndStatusIsPublished) {
  const VantageConfig cfg = config(204);
  auto io = makeRealtimeIo(cfg, events_);
  io->start(channels(), monotonicNs());
  dds::Node op(peer(cfg));
  std::mutex m;
  std::vector<dds::StatusMessage> statuses;
  op.onStatus([&](const dds::StatusMessage& s) {
    std::lock_guard<std::mutex> lk(m);
    statuses.push_back(s);
  });
  std::vector<std::string> commands;
  ASSERT_TRUE(waitFor([&] {
    op.publishCommand("abort", 0);
    for (auto& c : io->takeCommands()) commands.push_back(c);
    return !commands.empty();
  }));
  EXPECT_EQ(commands.front(), "abort");

  Progress p;
  p.t = 2 * kNsPerSec;
  p.mission_state = "exploring";
  p.saesm_state = "executing";
  p.map_completeness = 0.25;
  p.recoveries = 2;
  ASSERT_TRUE(waitFor([&] {
    io->publish(p, nullptr);
    std::lock_guard<std::mutex> lk(m);
    return !statuses.empty();
  }));
  std::lock_guard<std::mutex> lk(m);
  EXPECT_EQ(statuses.front().mission_state, "exploring");
  EXPECT_EQ(statuses.front().saesm_state, "executing");
  EXPECT_DOUBLE_EQ(statuses.front().map_completeness, 0.25);
  EXPECT_EQ(statuses.front().recoveries, 2u);
}

// The occupied cell centres of `map`, sorted (the order on the wire is unspecified).
std::vector<std::array<float, 3>> occupiedCentres(const mapping::OccupancyMap& map) {
  std::vector<std::array<float, 3>> out;
  map.forEachKnown([&](const mapping::CellKey& k, mapping::Occupancy s) {
    if (s != mapping::Occupancy::Occupied) return;
    const Vec3f c = map.centerOf(k).cast<float>();
    out.push_back({c.x(), c.y(), c.z()});
  });
  std::sort(out.begin(), out.end());
  return out;
}

// rt/vantage/map carries the occupied cells of the newest snapshot offered, rate-limited; a
// later snapshot's message follows its changes (a wall that appeared, a cell cleared).
TEST_F(RealtimeIoTest, TheMapLeavesAsTheOccupiedCellCentres) {
  VantageConfig cfg = config(208);
  cfg.dds.map_rate_hz = 10.0;
  auto io = makeRealtimeIo(cfg, events_);
  io->start(channels(), monotonicNs());
  dds::Node viewer(peer(cfg));
  std::mutex m;
  std::vector<std::array<float, 3>> received;
  std::size_t messages = 0;
  viewer.onCloud(
      [&](const dds::StampedCloud& c) {
        std::vector<std::array<float, 3>> pts;
        for (const Vec3f& p : c.points) pts.push_back({p.x(), p.y(), p.z()});
        std::sort(pts.begin(), pts.end());
        std::lock_guard<std::mutex> lk(m);
        received = std::move(pts);
        ++messages;
      },
      dds::topics::kMap);
  mapping::OccupancyConfig oc;
  oc.max_range_m = 8.0;
  mapping::OccupancyMap map(oc);
  std::vector<Vec3f> origins, points;
  for (int i = 0; i < 20; ++i) {  // a wall 2 m ahead, 2 m wide
    origins.emplace_back(0.05f, 0.05f, 0.55f);
    points.emplace_back(2.05f, -0.95f + 0.1f * static_cast<float>(i), 0.55f);
  }
  for (int k = 0; k < 3; ++k) map.insertScan(origins, points);
  const auto first = occupiedCentres(map);
  ASSERT_EQ(first.size(), 20u);
  ASSERT_TRUE(waitFor([&] {
    io->offerMap(map.snapshot(), 1 * kNsPerSec);
    std::lock_guard<std::mutex> lk(m);
    return received == first;
  }));
  // A second wall appears; rays through the first one's middle clear part of it.
  origins.clear();
  points.clear();
  for (int i = 0; i < 20; ++i) {
    origins.emplace_back(0.05f, 0.05f, 0.55f);
    points.emplace_back(-2.95f, -0.95f + 0.1f * static_cast<float>(i), 0.55f);
  }
  for (int i = 8; i < 12; ++i) {
    origins.emplace_back(0.05f, 0.05f, 0.55f);
    points.emplace_back(4.05f, 2.0f * (-0.95f + 0.1f * static_cast<float>(i)), 0.55f);
  }
  for (int k = 0; k < 10; ++k) map.insertScan(origins, points);
  const auto second = occupiedCentres(map);
  ASSERT_FALSE(std::includes(second.begin(), second.end(), first.begin(), first.end()));
  ASSERT_GT(second.size(), first.size());
  ASSERT_TRUE(waitFor([&] {
    io->offerMap(map.snapshot(), 2 * kNsPerSec);
    std::lock_guard<std::mutex> lk(m);
    return received == second;
  }));
  io->stop();
}

TEST_F(RealtimeIoTest, MissingMetadataFileIsNamed) {
  VantageConfig cfg = config(205);
  cfg.hardware.ouster_metadata = (dir_ / "no_such_sensor.json").string();
  try {
    makeRealtimeIo(cfg, events_);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(cfg.hardware.ouster_metadata), std::string::npos)
        << e.what();
  }
}

TEST_F(RealtimeIoTest, InvalidMetadataFileIsNamed) {
  VantageConfig cfg = config(206);
  std::ofstream(metadata_file_) << "{\"beam_intrinsics\": {}}";
  try {
    makeRealtimeIo(cfg, events_);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(metadata_file_.string()), std::string::npos) << e.what();
  }
}

TEST_F(RealtimeIoTest, PortInUseIsAnError) {
  VantageConfig cfg = config(207);
  const std::string port = std::to_string(cfg.hardware.ouster_lidar_port);
  {
    // Another process's plain socket.
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(static_cast<std::uint16_t>(cfg.hardware.ouster_lidar_port));
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    try {
      makeRealtimeIo(cfg, events_);
      ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(port), std::string::npos) << e.what();
    }
    ::close(fd);
  }
  {
    // Another vantage's receiver (SO_REUSEADDR, which alone would let a second bind succeed).
    ouster::UdpSourceConfig uc;
    uc.bind_address = "127.0.0.1";
    uc.lidar_port = cfg.hardware.ouster_lidar_port;
    uc.imu_port = -1;
    ouster::UdpSource other(uc, 1024);
    try {
      makeRealtimeIo(cfg, events_);
      ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(port), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("in use"), std::string::npos) << e.what();
    }
  }
}

TEST_F(RealtimeIoTest, UnopenableCameraSourceIsNamed) {
  VantageConfig cfg = config(208);
  cfg.hardware.camera_source = (dir_ / "no_such_video.mp4").string();
  try {
    makeRealtimeIo(cfg, events_);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_video.mp4"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vantage
