#include "tools/sim/lidar.h"

#include <gtest/gtest.h>

#include <cmath>

#include "drivers/ouster/metadata.h"
#include "drivers/ouster/scan_assembler.h"
#include "tests/unit/sim/sim_test_util.h"

namespace vantage::sim {
namespace {

constexpr double kX = 10.0, kY = 8.0, kCeiling = 3.0, kHalfWall = 0.075;

// Distance along o + t d to the inside of the box room (walls' inner faces, floor, ceiling).
double analyticRange(const Vec3& o, const Vec3& d) {
  double best = 1e300;
  const double lo[3] = {kHalfWall, kHalfWall, 0.0},
               hi[3] = {kX - kHalfWall, kY - kHalfWall, kCeiling};
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 1e-12) best = std::min(best, (hi[a] - o[a]) / d[a]);
    if (d[a] < -1e-12) best = std::min(best, (lo[a] - o[a]) / d[a]);
  }
  return best;
}

struct Decoded {
  LidarScan scan;
  std::vector<SimReturn> returns;  // [col * rows + row], in emission order
};

Decoded simulateAndDecode(const World& world, const LidarSimConfig& cfg, const Pose3& T_W_B,
                          std::uint64_t seed = 7) {
  LidarSim sim(world, cfg, Pose3::Identity(), seed);
  std::vector<std::vector<std::uint8_t>> packets;
  Decoded d;
  // Frame 1 entirely, from a fixed body pose.
  sim.packets(
      sim.framePeriodNs(), 2 * sim.framePeriodNs(), [&](TimeNs) { return T_W_B; }, packets,
      &d.returns);
  ouster::ScanAssembler assembler(ouster::parseMetadata(sim.metadataJson()));
  for (const auto& p : packets) EXPECT_EQ(assembler.addPacket(p), ouster::PacketStatus::Ok);
  assembler.flush();
  auto scan = assembler.popScan();
  EXPECT_TRUE(scan.has_value());
  if (scan) d.scan = std::move(*scan);
  return d;
}

void expectRoundTrip(const std::string& profile, double resolution_m) {
  const World world = test::finalized(test::boxRoom(kX, kY, kCeiling));
  LidarSimConfig cfg;
  cfg.profile = profile;
  const Decoded d = simulateAndDecode(world, cfg, poseFromXyzRpy(4.0, 3.0, 0.8, 0, 0, 0.4));
  const int rows = d.scan.rows, cols = d.scan.columns;
  ASSERT_EQ(rows, 128);
  ASSERT_EQ(cols, 1024);
  ASSERT_EQ(d.returns.size(), static_cast<std::size_t>(rows) * cols);
  EXPECT_TRUE(d.scan.complete);
  int returns = 0;
  for (int c = 0; c < cols; ++c) {
    for (int r = 0; r < rows; ++r) {
      const float sim_m = d.returns[static_cast<std::size_t>(c) * rows + r].range_m;
      const float dec_m = d.scan.range_m[d.scan.index(r, c)];
      ASSERT_NEAR(dec_m, sim_m, resolution_m + 1e-6) << profile << " row " << r << " col " << c;
      returns += sim_m > 0 ? 1 : 0;
    }
  }
  EXPECT_EQ(returns, rows * cols);  // a closed room returns every beam
}

TEST(SimLidar, PacketsRoundTripThroughTheOusterDecoderRng19) {
  expectRoundTrip("RNG19_RFL8_SIG16_NIR16", 0.0005);  // mm, rounded
}

TEST(SimLidar, PacketsRoundTripThroughTheOusterDecoderLegacy) { expectRoundTrip("LEGACY", 0.0005); }

TEST(SimLidar, PacketsRoundTripThroughTheOusterDecoderLowBandwidth) {
  expectRoundTrip("RNG15_RFL8_NIR8", 0.008);  // 8 mm units, truncated
}

TEST(SimLidar, DecodedPointsLieOnTheBoxRoomWalls) {
  const World world = test::finalized(test::boxRoom(kX, kY, kCeiling));
  LidarSimConfig cfg;
  cfg.noise_sigma_m = 0.0;
  const Pose3 T_W_S = poseFromXyzRpy(5.5, 3.5, 1.0, 0, 0, 0);
  const Decoded d = simulateAndDecode(world, cfg, T_W_S);
  // Every decoded point, taken to the world, lies on one of the six inner faces.
  for (std::size_t i = 0; i < d.scan.S_points.size(); i += 97) {
    if (d.scan.range_m[i] <= 0) continue;
    const Vec3 p = T_W_S * d.scan.S_points[i].cast<double>();
    const double face = std::min({std::abs(p.x() - kHalfWall), std::abs(p.x() - (kX - kHalfWall)),
                                  std::abs(p.y() - kHalfWall), std::abs(p.y() - (kY - kHalfWall)),
                                  std::abs(p.z()), std::abs(p.z() - kCeiling)});
    ASSERT_LT(face, 0.002) << "point " << p.transpose();
  }
}

// Scans from known poses hit the walls at the analytic distances within 4σ.
TEST(SimLidar, BoxRoomRangesMatchAnalyticDistancesWithin4Sigma) {
  const World world = test::finalized(test::boxRoom(kX, kY, kCeiling));
  LidarSimConfig cfg;  // σ = 0.015 m
  for (const Pose3& T_W_S :
       {poseFromXyzRpy(5.0, 4.0, 0.8, 0, 0, 0), poseFromXyzRpy(2.0, 6.5, 1.5, 0, 0, 2.1)}) {
    LidarSim sim(world, cfg, Pose3::Identity(), 3);
    std::vector<SimReturn> ret;
    sim.simulateFrame(2, T_W_S, ret);
    const int W = sim.columns();
    double sum = 0, sum2 = 0;
    int n = 0, outside = 0;
    std::vector<double> err(ret.size());
    for (int r = 0; r < sim.rows(); ++r) {
      for (int m = 0; m < W; ++m) {
        const SimReturn& s = ret[static_cast<std::size_t>(r) * W + m];
        ASSERT_GT(s.range_m, 0.0f);
        const Vec3 o = T_W_S * sim.lut().offset(r, m).cast<double>();
        const Vec3 dir = T_W_S.linear() * sim.lut().direction(r, m).cast<double>();
        const double e = s.range_m - analyticRange(o, dir.normalized());
        err[static_cast<std::size_t>(r) * W + m] = e;
        sum += e;
        sum2 += e * e;
        ++n;
        if (std::abs(e) > 4 * cfg.noise_sigma_m) ++outside;
      }
    }
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    EXPECT_LT(std::abs(mean), 0.0005);
    EXPECT_NEAR(sd, cfg.noise_sigma_m, 0.0005);
    EXPECT_LE(outside, n / 2000);  // P(|z| > 4) = 6e-5
    // Neighbouring rows (one Box–Muller pair for two rows) and columns are uncorrelated.
    for (const auto& [dr, dm] : {std::pair{1, 0}, std::pair{0, 1}}) {
      double cov = 0;
      int pairs = 0;
      for (int r = 0; r + dr < sim.rows(); r += 1 + dr) {
        for (int m = 0; m + dm < W; m += 1 + dm) {
          cov += (err[static_cast<std::size_t>(r) * W + m] - mean) *
                 (err[static_cast<std::size_t>(r + dr) * W + m + dm] - mean);
          ++pairs;
        }
      }
      EXPECT_LT(std::abs(cov / pairs / (sd * sd)), 0.02) << "rows +" << dr << ", columns +" << dm;
    }
  }
}

// Each column is cast from the pose at its own firing time: a sensor moving towards a wall sees
// the wall closer in later columns of the same frame.
TEST(SimLidar, ColumnsFireFromThePoseAtTheirOwnTime) {
  const World world = test::finalized(test::boxRoom(kX, kY, kCeiling));
  LidarSimConfig cfg;
  cfg.noise_sigma_m = 0.0;
  LidarSim sim(world, cfg, Pose3::Identity(), 1);
  const double v = 2.0;  // m/s along +x
  auto pose = [&](TimeNs t) { return poseFromXyzRpy(2.0 + v * toSec(t), 4.0, 1.0, 0, 0, 0); };
  std::vector<std::vector<std::uint8_t>> packets;
  std::vector<SimReturn> ret;
  sim.packets(0, sim.framePeriodNs(), pose, packets, &ret);
  ASSERT_EQ(packets.size(), 64u);
  const int rows = sim.rows();
  int off_from_frame_start = 0;
  for (int col = 0; col < sim.columns(); col += 64) {
    const TimeNs t = sim.columnTime(0, col);
    const int r = rows / 2;  // a beam near the horizon
    auto predicted = [&](const Pose3& T) {
      const Vec3 o = T * sim.lut().offset(r, col).cast<double>();
      const Vec3 d = (T.linear() * sim.lut().direction(r, col).cast<double>()).normalized();
      return analyticRange(o, d);
    };
    const double measured = ret[static_cast<std::size_t>(col) * rows + r].range_m;
    EXPECT_NEAR(measured, predicted(pose(t)), 1e-3) << "column " << col;
    if (std::abs(measured - predicted(pose(0))) > 0.05) ++off_from_frame_start;
  }
  // Late columns are off by up to 0.2 m from what the frame-start pose would give.
  EXPECT_GE(off_from_frame_start, 4);
}

TEST(SimLidar, NoiseIsDeterministicForASeedAndDiffersAcrossSeeds) {
  const World world = test::finalized(test::boxRoom(kX, kY, kCeiling));
  LidarSimConfig cfg;
  std::vector<SimReturn> a, b, c;
  LidarSim(world, cfg, Pose3::Identity(), 5).simulateFrame(0, poseFromXyzRpy(3, 3, 1, 0, 0, 0), a);
  LidarSim(world, cfg, Pose3::Identity(), 5).simulateFrame(0, poseFromXyzRpy(3, 3, 1, 0, 0, 0), b);
  LidarSim(world, cfg, Pose3::Identity(), 6).simulateFrame(0, poseFromXyzRpy(3, 3, 1, 0, 0, 0), c);
  int same_ab = 0, same_ac = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    same_ab += a[i].range_m == b[i].range_m;
    same_ac += a[i].range_m == c[i].range_m;
  }
  EXPECT_EQ(same_ab, static_cast<int>(a.size()));
  EXPECT_LT(same_ac, static_cast<int>(a.size()) / 100);
}

TEST(SimLidar, RejectsAModeTheSensorDoesNotHave) {
  const World world = test::finalized(test::boxRoom(kX, kY, kCeiling));
  LidarSimConfig cfg;
  cfg.columns = 2048;
  cfg.rate_hz = 20;
  EXPECT_NE(cfg.validate(), "");
  EXPECT_THROW(LidarSim(world, cfg, Pose3::Identity(), 1), ouster::MetadataError);
}

TEST(SimLidar, EmitsSixtyFourPacketsPerFrameAt1024x10AndNoneTwice) {
  const World world = test::finalized(test::boxRoom(kX, kY, kCeiling));
  LidarSim sim(world, LidarSimConfig{}, Pose3::Identity(), 1);
  std::vector<std::vector<std::uint8_t>> a, b;
  auto still = [](TimeNs) { return poseFromXyzRpy(5, 4, 1, 0, 0, 0); };
  sim.packets(0, 50 * kNsPerMs, still, a);
  sim.packets(50 * kNsPerMs, 100 * kNsPerMs, still, b);
  EXPECT_EQ(a.size() + b.size(), 64u);
  EXPECT_EQ(a.front().size(), sim.format().packetSize());
}

}  // namespace
}  // namespace vantage::sim
