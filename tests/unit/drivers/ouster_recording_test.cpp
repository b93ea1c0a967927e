// The real OS-1-64 recording, pcap reading (fragments included), and UDP replay into the UDP
// source giving the same points as reading the pcap directly.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <thread>

#include "drivers/ouster/ouster_driver.h"
#include "drivers/ouster/pcap_source.h"
#include "drivers/ouster/udp_source.h"
#include "ouster_test_util.h"

namespace vantage::ouster {
namespace {

const std::string kDir = std::string(VANTAGE_SHARED_DIR) + "/data/ouster/";
const std::string kPcap = kDir + "OS-1-64_1024x10_fw20.pcap";
const std::string kMeta = kDir + "OS-1-64_sensor_config_reduced.json";

bool haveRecording() { return std::filesystem::exists(kPcap) && std::filesystem::exists(kMeta); }

std::vector<LidarScan> decodePcap(const std::string& pcap, const Metadata& m,
                                  OusterCounters* counters = nullptr) {
  OusterDriver d(m, std::make_unique<PcapSource>(pcap, m.udp_port_lidar, m.udp_port_imu,
                                                 PacketFormat(m).packetSize()));
  std::vector<LidarScan> scans;
  while (d.poll(64, 0) != ReadResult::End) {
    while (auto s = d.popScan()) scans.push_back(std::move(*s));
  }
  while (auto s = d.popScan()) scans.push_back(std::move(*s));
  if (counters) *counters = d.counters();
  return scans;
}

TEST(OusterRecording, DecodesTheRealOs1_64IntoACompleteFrame) {
  if (!haveRecording()) GTEST_SKIP() << "shared Ouster recording absent under " << kDir;
  const Metadata m = loadMetadataFile(kMeta);
  OusterCounters k;
  const auto scans = decodePcap(kPcap, m, &k);
  ASSERT_EQ(scans.size(), 1u);
  const LidarScan& s = scans[0];
  EXPECT_TRUE(s.complete);
  EXPECT_EQ(s.frame_id, 189u);
  EXPECT_EQ(s.columns, 1024);
  EXPECT_EQ(s.rows, 64);
  EXPECT_EQ(k.lidar_packets, 64u);
  EXPECT_EQ(k.ok, 64u);
  EXPECT_EQ(k.imu_packets, 11u);
  EXPECT_EQ(k.imu_ok, 11u);
  EXPECT_EQ(k.rejectedPackets(), 0u);
  // 1024 columns at 10 Hz: ~97.7 µs apart.
  EXPECT_NEAR(static_cast<double>(s.column_time_ns[1023] - s.column_time_ns[0]) / 1023, 97656, 500);

  std::vector<float> ranges;
  Eigen::AlignedBox3f box;
  for (std::size_t i = 0; i < s.range_m.size(); ++i) {
    if (s.range_m[i] > 0) {
      ranges.push_back(s.range_m[i]);
      box.extend(s.S_points[i]);
    }
  }
  const double share = static_cast<double>(ranges.size()) / s.range_m.size();
  std::nth_element(ranges.begin(), ranges.begin() + ranges.size() / 2, ranges.end());
  const float median = ranges[ranges.size() / 2];
  std::printf(
      "OS-1-64 frame 189: valid-pixel share %.3f, median range %.2f m, bbox min (%.2f %.2f "
      "%.2f) max (%.2f %.2f %.2f) m\n",
      share, median, box.min().x(), box.min().y(), box.min().z(), box.max().x(), box.max().y(),
      box.max().z());
  // A plausible scene. The recording returns in ~26 % of pixels (whole sectors see nothing within
  // range, checked independently on the raw bytes), ranges are those of a room-sized scene.
  EXPECT_GT(share, 0.2);
  EXPECT_GT(median, 1.0f);
  EXPECT_LT(median, 60.0f);
  EXPECT_LT(box.max().z() - box.min().z(), 60.0f);
  EXPECT_GT(box.max().x() - box.min().x(), 5.0f);
}

TEST(OusterRecording, ReplayOverUdpGivesTheSamePointsAsThePcap) {
  if (!haveRecording()) GTEST_SKIP() << "shared Ouster recording absent under " << kDir;
  const Metadata m = loadMetadataFile(kMeta);
  const auto direct = decodePcap(kPcap, m);
  ASSERT_EQ(direct.size(), 1u);

  UdpSourceConfig cfg;
  cfg.bind_address = "127.0.0.1";
  cfg.lidar_port = 0;
  cfg.imu_port = 0;
  auto udp = std::make_unique<UdpSource>(cfg, PacketFormat(m).packetSize());
  ReplayOptions opt;
  opt.rate = 10.0;  // 10× recorded speed keeps the loopback buffer far from full
  opt.lidar_port = udp->lidarPort();
  opt.imu_port = udp->imuPort();
  OusterDriver d(m, std::move(udp));
  ReplayStats stats;
  std::thread sender([&] { stats = replayPcap(kPcap, m, "127.0.0.1", opt); });
  std::optional<LidarScan> got;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!got && std::chrono::steady_clock::now() < deadline) {
    d.poll(64, 50);
    got = d.popScan();
  }
  sender.join();
  ASSERT_TRUE(got) << "no scan over UDP";
  EXPECT_EQ(stats.lidar_sent, 64u);
  EXPECT_EQ(stats.imu_sent, 11u);
  EXPECT_TRUE(got->complete);
  EXPECT_EQ(got->frame_id, direct[0].frame_id);
  EXPECT_EQ(got->range_m, direct[0].range_m);
  ASSERT_EQ(got->S_points.size(), direct[0].S_points.size());
  for (std::size_t i = 0; i < got->S_points.size(); ++i)
    ASSERT_EQ(got->S_points[i], direct[0].S_points[i]) << i;
  EXPECT_EQ(got->column_time_ns, direct[0].column_time_ns);
  while (d.poll(64, 20) == ReadResult::Packet) {
  }
  EXPECT_EQ(d.counters().imu_ok, 11u);
  EXPECT_GT(d.counters().imu_ok, 0u);
}

TEST(OusterPcap, ReassemblesFragmentedDatagrams) {
  const Metadata m = makeOs1_128(512, 10, Profile::Rng19Rfl8Sig16Nir16Dual);
  const auto packets = testing::framePackets(m, 5, [](int r, int c) { return 2000u + r + c; });
  const std::string path =
      (std::filesystem::temp_directory_path() / "vantage_ouster_frag_test.pcap").string();
  {
    PcapWriter w(path, 1500);
    ImuSample imu;
    std::vector<std::uint8_t> imu_bytes;
    encodeImuPacket(imu, imu_bytes);
    for (std::size_t i = 0; i < packets.size(); ++i) {
      w.write(packets[i], 7502, 1'000'000'000 + static_cast<TimeNs>(i) * 1'562'500);
      if (i % 8 == 0) w.write(imu_bytes, 7503, 1'000'000'000 + static_cast<TimeNs>(i) * 1'562'500);
    }
  }
  PcapSource src(path, 7502, 7503, PacketFormat(m).packetSize());
  RawPacket p;
  std::size_t lidar = 0, imu = 0;
  while (src.read(p) == ReadResult::Packet) {
    if (p.kind == PacketKind::Lidar) {
      ASSERT_LT(lidar, packets.size());
      EXPECT_EQ(p.bytes, packets[lidar]);
      EXPECT_EQ(p.receive_time_ns, 1'000'000'000 + static_cast<TimeNs>(lidar) * 1'562'500);
      ++lidar;
    } else if (p.kind == PacketKind::Imu) {
      ++imu;
    }
  }
  EXPECT_EQ(lidar, packets.size());
  EXPECT_EQ(imu, 4u);
  EXPECT_GT(src.counters().fragments, packets.size() * 20);  // 33 kB over a 1500-byte MTU
  EXPECT_EQ(src.counters().reassembly_dropped, 0u);
  std::filesystem::remove(path);
}

TEST(OusterPcap, MissingFileIsAClearError) {
  try {
    PcapSource src("/nonexistent/x.pcap", 7502, 7503, 100);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.pcap"), std::string::npos);
  }
}

TEST(OusterPcap, ClassifiesByPortThenBySize) {
  EXPECT_EQ(classifyPacket(7502, 48, 7502, 7503, 100), PacketKind::Lidar);
  EXPECT_EQ(classifyPacket(7503, 100, 7502, 7503, 100), PacketKind::Imu);
  EXPECT_EQ(classifyPacket(9000, 48, 7502, 7503, 100), PacketKind::Imu);
  EXPECT_EQ(classifyPacket(9000, 100, 7502, 7503, 100), PacketKind::Lidar);
  EXPECT_EQ(classifyPacket(9000, 77, 7502, 7503, 100), PacketKind::Unknown);
}

}  // namespace
}  // namespace vantage::ouster
