// Scan assembly: frames by id, loss marked incomplete and never glued, counters for every reject.
#include <gtest/gtest.h>

#include "drivers/ouster/destagger.h"
#include "drivers/ouster/scan_assembler.h"
#include "ouster_test_util.h"

namespace vantage::ouster {
namespace {

using testing::framePackets;

std::uint32_t rangeOf(int row, int mid) { return 1000 + 8 * (row * 3 + mid % 97); }

Metadata small(Profile p = Profile::Rng19Rfl8Sig16Nir16) {
  Metadata m = makeOs1_128(512, 10, p);
  return m;
}

TEST(OusterScan, AssemblesCompleteFrameInMeasurementIdOrder) {
  const Metadata m = small();
  ScanAssembler a(m);
  const auto packets = framePackets(m, 42, rangeOf);
  for (std::size_t i = 0; i < packets.size(); ++i) {
    ASSERT_EQ(a.addPacket(packets[i]), PacketStatus::Ok);
    EXPECT_EQ(a.hasScan(), i + 1 == packets.size());  // delivered when the window is full
  }
  const auto scan = a.popScan();
  ASSERT_TRUE(scan);
  EXPECT_TRUE(scan->complete);
  EXPECT_EQ(scan->frame_id, 42u);
  EXPECT_EQ(scan->rows, 128);
  EXPECT_EQ(scan->columns, 512);
  EXPECT_EQ(scan->validColumns(), 512);
  EXPECT_FLOAT_EQ(scan->range_m[scan->index(5, 300)], rangeOf(5, 300) * 1e-3f);
  EXPECT_EQ(scan->signal[scan->index(7, 301)], 301);
  EXPECT_EQ(scan->reflectivity[scan->index(7, 301)], 7);
  EXPECT_EQ(scan->column_time_ns[256] - scan->column_time_ns[0], 50'000'000);
  EXPECT_EQ(a.counters().complete_frames, 1u);
  EXPECT_EQ(a.counters().ok, packets.size());
  EXPECT_EQ(a.counters().dropped_columns, 0u);
}

TEST(OusterScan, PointsComeFromTheXyzTable) {
  const Metadata m = small();
  ScanAssembler a(m);
  for (const auto& p : framePackets(m, 1, rangeOf)) a.addPacket(p);
  const auto scan = a.popScan();
  ASSERT_TRUE(scan);
  const XyzLut lut(m);
  for (int r : {0, 64, 127}) {
    for (int c : {0, 17, 511}) {
      const Vec3f want = lut.pointAt(r, c, rangeOf(r, c) * 1e-3f);
      EXPECT_LT((scan->S_points[scan->index(r, c)] - want).norm(), 1e-6f);
    }
  }
}

TEST(OusterScan, FrameWithLostPacketIsDeliveredIncompleteAndNotGlued) {
  const Metadata m = small();
  ScanAssembler a(m);
  auto f1 = framePackets(m, 10, rangeOf);
  const auto f2 = framePackets(
      m, 11, [](int, int) { return 5000u; }, 2'000'000'000);
  f1.erase(f1.begin() + 3);  // columns 48..63 lost
  for (const auto& p : f1) a.addPacket(p);
  EXPECT_FALSE(a.hasScan());
  for (const auto& p : f2) a.addPacket(p);
  const auto s1 = a.popScan();
  const auto s2 = a.popScan();
  ASSERT_TRUE(s1 && s2);
  EXPECT_FALSE(s1->complete);
  EXPECT_EQ(s1->frame_id, 10u);
  EXPECT_EQ(s1->validColumns(), 512 - 16);
  EXPECT_EQ(s1->column_valid[48], 0);
  EXPECT_EQ(s1->range_m[s1->index(0, 50)], 0.0f);
  // The lost columns get the time they would have fired at.
  EXPECT_EQ(s1->column_time_ns[50], 1'000'000'000 + 50 * 195'312 + 25);
  EXPECT_TRUE(s2->complete);
  EXPECT_FLOAT_EQ(s2->range_m[s2->index(0, 50)], 5.0f);
  EXPECT_EQ(a.counters().dropped_columns, 16u);
  EXPECT_EQ(a.counters().incomplete_frames, 1u);
  EXPECT_EQ(a.counters().complete_frames, 1u);
}

TEST(OusterScan, LatePacketOfAnOlderFrameIsCountedNotGlued) {
  const Metadata m = small();
  ScanAssembler a(m);
  auto f1 = framePackets(m, 10, rangeOf);
  const auto f2 = framePackets(m, 11, rangeOf);
  const auto late = f1.back();
  f1.pop_back();
  for (const auto& p : f1) a.addPacket(p);
  a.addPacket(f2[0]);  // frame 11 begins: frame 10 delivered incomplete
  a.addPacket(late);   // frame 10's last packet arrives late
  for (std::size_t i = 1; i < f2.size(); ++i) a.addPacket(f2[i]);
  EXPECT_EQ(a.counters().out_of_order, 1u);
  auto s1 = a.popScan();
  auto s2 = a.popScan();
  ASSERT_TRUE(s1 && s2);
  EXPECT_FALSE(s1->complete);
  EXPECT_TRUE(s2->complete);
  EXPECT_EQ(s2->validColumns(), 512);
}

TEST(OusterScan, DuplicateAndReorderedPacketsAreCounted) {
  const Metadata m = small();
  ScanAssembler a(m);
  auto f = framePackets(m, 3, rangeOf);
  std::swap(f[4], f[5]);
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < f.size(); ++i) order.push_back(i);
  order.insert(order.begin() + 2, 1);  // packet 1 twice
  for (std::size_t i : order) a.addPacket(f[i]);
  const auto s = a.popScan();
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->complete);                        // reordering within a frame loses nothing
  EXPECT_EQ(a.counters().out_of_order, 16u + 1u);  // 16 duplicate columns + one reordered packet
}

TEST(OusterScan, CountsEveryRejectKindAndNeverCrashes) {
  const Metadata m = small();
  ScanAssembler a(m);
  const auto f = framePackets(m, 3, rangeOf);
  std::vector<std::uint8_t> p = f[0];
  a.addPacket(std::span(p.data(), p.size() - 1));
  p.push_back(0);
  p.push_back(0);
  a.addPacket(p);
  p = f[0];
  p[100] ^= 0x10;
  a.addPacket(p);
  std::vector<std::uint8_t> other;
  const PacketFormat legacy(small(Profile::Legacy));
  LidarPacketColumns c;
  c.resize(legacy);
  encodeLidarPacket(legacy, c, other);
  a.addPacket(other);
  a.addPacket(std::span<const std::uint8_t>());
  const auto& k = a.counters();
  EXPECT_EQ(k.bad_size, 3u);
  EXPECT_EQ(k.bad_crc, 1u);
  EXPECT_EQ(k.wrong_profile, 1u);
  EXPECT_EQ(k.rejectedPackets(), 5u);
  EXPECT_EQ(k.ok, 0u);
  EXPECT_FALSE(a.hasScan());
}

TEST(OusterScan, InvalidColumnsMakeTheFrameIncomplete) {
  const Metadata m = small(Profile::Rng15Rfl8Nir8);
  const PacketFormat fmt(m);
  ScanAssembler a(m);
  auto f = framePackets(m, 3, rangeOf);
  // Clear the valid bit of column 0 of packet 2 and re-seal the CRC.
  std::vector<std::uint8_t>& p = f[2];
  p[fmt.columnOffset(0) + 10] = 0;
  const std::uint64_t crc = crc64(p.data(), p.size() - 8);
  std::memcpy(p.data() + p.size() - 8, &crc, 8);
  for (const auto& q : f) a.addPacket(q);
  const auto s = a.popScan();
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->complete);
  EXPECT_EQ(s->column_valid[32], 0);
  EXPECT_EQ(a.counters().invalid_columns, 1u);
  EXPECT_EQ(a.counters().dropped_columns, 0u);
}

TEST(OusterScan, ColumnWindowFrameCompletesAtTheWindowEnd) {
  Metadata m = small();
  m.column_window[0] = 0;
  m.column_window[1] = 255;
  ScanAssembler a(m);
  const auto f = framePackets(m, 9, rangeOf);
  for (std::size_t i = 0; i < 16; ++i) a.addPacket(f[i]);
  ASSERT_TRUE(a.hasScan());
  // The sensor keeps sending the out-of-window columns, marked invalid: not an error.
  for (std::size_t i = 16; i < f.size(); ++i) a.addPacket(f[i]);
  const auto s = a.popScan();
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->complete);
  EXPECT_EQ(s->validColumns(), 256);
  EXPECT_EQ(a.counters().out_of_order, 0u);
  EXPECT_EQ(a.counters().invalid_columns, 0u);
  EXPECT_FALSE(a.hasScan());
}

TEST(OusterScan, FrameIdWrapsAround) {
  const Metadata m = small();
  ScanAssembler a(m);
  for (const auto& p : framePackets(m, 65535, rangeOf)) a.addPacket(p);
  for (const auto& p : framePackets(m, 0, rangeOf)) a.addPacket(p);
  EXPECT_EQ(a.counters().complete_frames, 2u);
  EXPECT_EQ(a.counters().out_of_order, 0u);
}

TEST(OusterScan, FlushDeliversThePartialFrame) {
  const Metadata m = small();
  ScanAssembler a(m);
  const auto f = framePackets(m, 1, rangeOf);
  for (std::size_t i = 0; i < 10; ++i) a.addPacket(f[i]);
  a.flush();
  const auto s = a.popScan();
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->complete);
  EXPECT_EQ(s->validColumns(), 160);
}

TEST(OusterScan, StampsWithTheLeastDelayedReceiveTime) {
  const Metadata m = small();
  ScanAssemblerConfig cfg;
  cfg.stamp_with_receive_time = true;
  ScanAssembler a(m, cfg);
  const auto f = framePackets(m, 1, rangeOf);
  const double dt = 1e8 / 512;
  for (std::size_t i = 0; i < f.size(); ++i) {
    // Host clock 5 s ahead of the sensor; every packet 2 ms late except packet 7 (0.5 ms).
    const TimeNs last_col = 1'000'000'000 + static_cast<TimeNs>((16 * i + 15) * dt);
    a.addPacket(f[i], last_col + 5'000'000'000 + (i == 7 ? 500'000 : 2'000'000));
  }
  const auto s = a.popScan();
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->column_time_ns[0], 6'000'500'000, 2);
}

TEST(OusterScan, ResetForgetsFrameHistoryAndCounters) {
  const Metadata m = small();
  ScanAssembler a(m);
  const auto f = framePackets(m, 100, rangeOf);
  for (const auto& p : f) a.addPacket(p);
  a.reset();
  EXPECT_FALSE(a.hasScan());
  EXPECT_EQ(a.counters().frames, 0u);
  // Frame 100 again after a reset is a new stream, not a late duplicate.
  for (const auto& p : f) a.addPacket(p);
  EXPECT_TRUE(a.hasScan());
  EXPECT_EQ(a.counters().out_of_order, 0u);
}

TEST(OusterScan, GarbageTimestampsGiveGarbageTimesNotUndefinedBehaviour) {
  // Found by the fuzzer: a column timestamp above 2^63 ns once overflowed the offset arithmetic.
  const Metadata m = small();
  ScanAssemblerConfig cfg;
  cfg.stamp_with_receive_time = true;
  ScanAssembler a(m, cfg);
  auto f = framePackets(m, 1, rangeOf, 0xFFFFFFFFFFFF0000ull);
  for (const auto& p : f) a.addPacket(p, -9'000'000'000'000'000'000);
  const auto s = a.popScan();
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->complete);
}

TEST(OusterScan, RecycledBuffersCarryNothingOver) {
  const Metadata m = small();
  ScanAssembler a(m);
  for (const auto& p : framePackets(m, 1, rangeOf)) a.addPacket(p);
  auto first = a.popScan();
  ASSERT_TRUE(first && first->complete);
  a.recycle(std::move(*first));
  // Next frame: packet 0 lost, and pixel (0, 20) without a return.
  auto f2 = framePackets(m, 2, [](int r, int c) { return r == 0 && c == 20 ? 0u : 3000u; });
  f2.erase(f2.begin());
  for (const auto& p : f2) a.addPacket(p);
  a.flush();
  const auto s = a.popScan();
  ASSERT_TRUE(s);
  EXPECT_FALSE(s->complete);
  EXPECT_EQ(s->range_m[s->index(3, 5)], 0.0f);  // lost column: not frame 1's value
  EXPECT_EQ(s->S_points[s->index(3, 5)], Vec3f::Zero());
  EXPECT_EQ(s->signal[s->index(3, 5)], 0);
  EXPECT_EQ(s->range_m[s->index(0, 20)], 0.0f);
  EXPECT_EQ(s->S_points[s->index(0, 20)], Vec3f::Zero());
  EXPECT_FLOAT_EQ(s->range_m[s->index(1, 20)], 3.0f);
}

TEST(OusterDestagger, ShiftsRowsByPixelShiftAndInverts) {
  const int rows = 2, cols = 8;
  std::vector<int> in(rows * cols);
  for (int i = 0; i < rows * cols; ++i) in[i] = i;
  const std::vector<int> shift = {2, -1};
  const auto img = destagger(in, rows, cols, shift);
  EXPECT_EQ(img[2], 0);            // row 0, m = 0 → image column 2
  EXPECT_EQ(img[cols + 7], cols);  // row 1, m = 0 → image column 7 (−1 wraps)
  EXPECT_EQ(destagger(img, rows, cols, shift, true), in);
}

}  // namespace
}  // namespace vantage::ouster
