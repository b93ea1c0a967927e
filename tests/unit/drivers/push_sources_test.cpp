// Push-fed sources (DDS callbacks, the simulator) behave like the pull sources they stand for.
#include <gtest/gtest.h>

#include <thread>

#include "drivers/common/push_sources.h"
#include "drivers/ouster/ouster_driver.h"
#include "drivers/ouster/udp_source.h"
#include "ouster_test_util.h"

namespace vantage::drivers {
namespace {

TEST(PushQueue, DropsOldestWhenFullAndCounts) {
  PushQueue<int> q(2);
  q.push(1);
  q.push(2);
  q.push(3);
  EXPECT_EQ(q.dropped(), 1u);
  EXPECT_EQ(*q.pop(), 2);
  EXPECT_EQ(*q.pop(), 3);
  EXPECT_FALSE(q.pop().has_value());
  q.close();
  EXPECT_TRUE(q.closedAndEmpty());
  q.push(4);  // after close: ignored
  EXPECT_FALSE(q.pop().has_value());
}

TEST(PushQueue, PopWaitsForAWriterThread) {
  PushQueue<int> q(4);
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    q.push(7);
  });
  const auto v = q.pop(2000);
  t.join();
  ASSERT_TRUE(v);
  EXPECT_EQ(*v, 7);
}

TEST(PushPacketSource, FeedsTheOusterDriverLikeASocket) {
  const ouster::Metadata m = ouster::makeOs1_128(512, 10, ouster::Profile::Rng15Rfl8Nir8);
  auto src = std::make_unique<PushPacketSource>();
  PushPacketSource* raw = src.get();
  ouster::OusterDriver d(m, std::move(src));
  for (auto& bytes : ouster::testing::framePackets(m, 4, [](int, int) { return 4000u; })) {
    ouster::RawPacket p;
    p.kind = ouster::PacketKind::Lidar;
    p.bytes = std::move(bytes);
    raw->push(std::move(p));
  }
  raw->close();
  while (d.poll(16, 0) != ouster::ReadResult::End) {
  }
  const auto s = d.popScan();
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->complete);
  EXPECT_FLOAT_EQ(s->range_m[s->index(10, 10)], 4.0f);
}

TEST(PushFrameSource, NormalisesImagesLikeOpenCvSources) {
  camera::CameraConfig cfg;
  cfg.model.width = 32;
  cfg.model.height = 16;
  PushFrameSource s(cfg, true, 2);
  CameraFrame f;
  EXPECT_EQ(s.read(f), camera::FrameStatus::NotReady);
  s.push(cv::Mat(64, 32, CV_8UC1, cv::Scalar(3)), 77);
  ASSERT_EQ(s.read(f), camera::FrameStatus::Frame);
  EXPECT_EQ(f.stamp, 77);
  EXPECT_EQ(f.bgr.size(), cv::Size(32, 16));
  EXPECT_EQ(f.bgr.type(), CV_8UC3);
  s.close();
  EXPECT_EQ(s.read(f), camera::FrameStatus::End);
}

TEST(PushDetectionSource, DecodesWireMessagesAndCountsRejects) {
  PushDetectionSource s;
  DetectionFrame f;
  f.stamp = 9;
  Detection d;
  d.label = "chair";
  d.score = 0.5f;
  d.box = cv::Rect(1, 1, 4, 3);
  d.mask = cv::Mat(3, 4, CV_8U, cv::Scalar(255));
  f.detections.push_back(d);
  const auto bytes = detections::encodeDetections(f, 64, 32);
  EXPECT_EQ(s.pushEncoded(bytes), detections::DecodeError::None);
  EXPECT_EQ(s.pushEncoded(std::span(bytes.data(), 10)), detections::DecodeError::Truncated);
  DetectionFrame out;
  ASSERT_EQ(s.read(out), detections::DetectionStatus::Frame);
  EXPECT_EQ(out.stamp, 9);
  ASSERT_EQ(out.detections.size(), 1u);
  EXPECT_EQ(out.detections[0].area(), 12);
  EXPECT_EQ(s.counters().rejected, 1u);
  EXPECT_EQ(s.counters().detections, 1u);
}

TEST(PushOdometrySource, ComposesWithTheValidator) {
  PushOdometrySource inner;
  odom::ValidatedOdometrySource v(inner);
  Odometry a;
  a.stamp = 2;
  inner.push(a);
  a.stamp = 1;  // backwards
  inner.push(a);
  a.stamp = 3;
  inner.push(a);
  Odometry o;
  std::vector<TimeNs> got;
  while (v.read(o) == odom::SourceStatus::Message) got.push_back(o.stamp);
  EXPECT_EQ(got, (std::vector<TimeNs>{2, 3}));
  EXPECT_EQ(v.validator().counters().time_backwards, 1u);
}

TEST(UdpSource, StampsDatagramsOnTheMonotonicClockAndSeparatesPorts) {
  ouster::UdpSourceConfig cfg;
  cfg.bind_address = "127.0.0.1";
  cfg.lidar_port = 0;
  cfg.imu_port = 0;
  ouster::UdpSource src(cfg, 100);
  EXPECT_GT(src.receiveBufferBytes(), 0);
  ouster::UdpSender tx("127.0.0.1", src.lidarPort());
  const std::vector<std::uint8_t> a(100, 1), b(48, 2);
  const auto before = std::chrono::steady_clock::now().time_since_epoch();
  ASSERT_TRUE(tx.send(a.data(), a.size()));
  ASSERT_TRUE(tx.send(b.data(), b.size(), src.imuPort()));
  std::vector<ouster::RawPacket> got;
  for (int i = 0; i < 50 && got.size() < 2; ++i) {
    ouster::RawPacket p;
    if (src.read(p, 100) == ouster::ReadResult::Packet) got.push_back(std::move(p));
  }
  const auto after = std::chrono::steady_clock::now().time_since_epoch();
  ASSERT_EQ(got.size(), 2u);
  for (const auto& p : got) {
    if (p.kind == ouster::PacketKind::Lidar) {
      EXPECT_EQ(p.bytes, a);
    } else {
      EXPECT_EQ(p.kind, ouster::PacketKind::Imu);
      EXPECT_EQ(p.bytes, b);
    }
    // Kernel stamps moved onto CLOCK_MONOTONIC land between the send and the read.
    EXPECT_GE(p.receive_time_ns,
              std::chrono::duration_cast<std::chrono::nanoseconds>(before).count() - 2'000'000);
    EXPECT_LE(p.receive_time_ns,
              std::chrono::duration_cast<std::chrono::nanoseconds>(after).count() + 2'000'000);
  }
  EXPECT_EQ(src.counters().datagrams, 2u);
  ouster::RawPacket p;
  EXPECT_EQ(src.read(p, 10), ouster::ReadResult::Timeout);
}

TEST(UdpSource, BindFailureNamesTheAddress) {
  ouster::UdpSourceConfig cfg;
  cfg.bind_address = "10.255.255.254";  // not a local address
  cfg.lidar_port = 0;
  cfg.imu_port = -1;
  try {
    ouster::UdpSource src(cfg, 100);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("10.255.255.254"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vantage::drivers
