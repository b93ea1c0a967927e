// Packet encoder/parser: every profile round trips, every reject has its own result.
#include <gtest/gtest.h>

#include <random>

#include "drivers/ouster/packet.h"

namespace vantage::ouster {
namespace {

// Values a profile can represent exactly, so encode→decode must reproduce them.
LidarPacketColumns randomColumns(const PacketFormat& f, std::mt19937& rng, std::uint32_t frame_id,
                                 int first_mid) {
  LidarPacketColumns in;
  in.resize(f);
  in.frame_id = frame_id;
  const bool lb = f.maxRangeMm() == (0x7FFFu << 3);
  std::uniform_int_distribution<std::uint32_t> range(0, f.maxRangeMm());
  std::uniform_int_distribution<int> byte(0, 255), word(0, 65535);
  for (int c = 0; c < f.columnsPerPacket(); ++c) {
    ColumnData& col = in.columns[c];
    col.timestamp_ns = 1'000'000'000ull + 97'656ull * (first_mid + c);
    col.measurement_id = static_cast<std::uint16_t>(first_mid + c);
    col.valid = (c % 5) != 3;
    for (auto& px : col.pixels) {
      px.range_mm = lb ? range(rng) & ~7u : range(rng);
      px.reflectivity = static_cast<std::uint8_t>(byte(rng));
      px.nir = static_cast<std::uint16_t>(lb ? byte(rng) << 4 : word(rng));
      if (f.hasSignal()) px.signal = static_cast<std::uint16_t>(word(rng));
      if (f.dualReturn()) {
        px.range2_mm = lb ? range(rng) & ~7u : range(rng);
        px.reflectivity2 = static_cast<std::uint8_t>(byte(rng));
        if (f.hasSignal()) px.signal2 = static_cast<std::uint16_t>(word(rng));
      }
    }
  }
  return in;
}

Metadata meta(Profile p) { return makeOs1_128(1024, 10, p); }

class EveryProfile : public ::testing::TestWithParam<Profile> {};

TEST_P(EveryProfile, DecodesTheValuesEncoded) {
  const PacketFormat f(meta(GetParam()));
  std::mt19937 rng(42);
  const LidarPacketColumns in = randomColumns(f, rng, 0x1234, 512);
  std::vector<std::uint8_t> bytes;
  encodeLidarPacket(f, in, bytes);
  ASSERT_EQ(bytes.size(), f.packetSize());
  LidarPacketView view;
  ASSERT_EQ(parseLidarPacket(f, bytes, view), PacketStatus::Ok);
  LidarPacketColumns out;
  decodeLidarPacket(view, out);
  EXPECT_EQ(out.frame_id, 0x1234u);
  if (!f.legacy()) {
    EXPECT_EQ(out.init_id, f.initId());
  }
  for (int c = 0; c < f.columnsPerPacket(); ++c) {
    EXPECT_EQ(out.columns[c].timestamp_ns, in.columns[c].timestamp_ns);
    EXPECT_EQ(out.columns[c].measurement_id, in.columns[c].measurement_id);
    EXPECT_EQ(out.columns[c].valid, in.columns[c].valid);
    for (int p = 0; p < f.pixelsPerColumn(); ++p) {
      const PixelData& a = in.columns[c].pixels[p];
      const PixelData& b = out.columns[c].pixels[p];
      ASSERT_EQ(b.range_mm, a.range_mm) << "col " << c << " px " << p;
      ASSERT_EQ(b.reflectivity, a.reflectivity);
      ASSERT_EQ(b.nir, a.nir);
      ASSERT_EQ(b.signal, a.signal);
      ASSERT_EQ(b.range2_mm, a.range2_mm);
      ASSERT_EQ(b.reflectivity2, a.reflectivity2);
      ASSERT_EQ(b.signal2, a.signal2);
    }
  }
}

TEST_P(EveryProfile, DropsTruncatedAndOversizedPackets) {
  const PacketFormat f(meta(GetParam()));
  std::mt19937 rng(1);
  std::vector<std::uint8_t> bytes;
  encodeLidarPacket(f, randomColumns(f, rng, 7, 0), bytes);
  LidarPacketView view;
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, bytes.size() / 2, bytes.size() - 1}) {
    EXPECT_EQ(parseLidarPacket(f, std::span(bytes.data(), n), view), PacketStatus::WrongSize) << n;
  }
  bytes.push_back(0);
  EXPECT_EQ(parseLidarPacket(f, bytes, view), PacketStatus::WrongSize);
}

TEST_P(EveryProfile, DropsPacketsOfAnotherProfile) {
  const PacketFormat f(meta(GetParam()));
  for (Profile other : allProfiles()) {
    const PacketFormat g(meta(other));
    if (g.packetSize() == f.packetSize()) continue;  // same size: caught by the header instead
    std::vector<std::uint8_t> bytes;
    LidarPacketColumns in;
    in.resize(g);
    encodeLidarPacket(g, in, bytes);
    LidarPacketView view;
    EXPECT_EQ(parseLidarPacket(f, bytes, view), PacketStatus::WrongProfile)
        << profileName(other) << " parsed as " << profileName(GetParam());
  }
}

TEST_P(EveryProfile, DropsColumnOutOfRange) {
  const PacketFormat f(meta(GetParam()));
  std::mt19937 rng(3);
  std::vector<std::uint8_t> bytes;
  encodeLidarPacket(f, randomColumns(f, rng, 7, 1008), bytes);
  const std::uint16_t bad = 1024;
  std::memcpy(bytes.data() + f.columnOffset(15) + 8, &bad, 2);
  if (f.hasCrc()) {
    const std::uint64_t crc = crc64(bytes.data(), bytes.size() - 8);
    std::memcpy(bytes.data() + bytes.size() - 8, &crc, 8);
  }
  LidarPacketView view;
  EXPECT_EQ(parseLidarPacket(f, bytes, view), PacketStatus::ColumnOutOfRange);
}

INSTANTIATE_TEST_SUITE_P(Ouster, EveryProfile, ::testing::ValuesIn(allProfiles()),
                         [](const auto& info) {
                           std::string s = profileName(info.param);
                           s.erase(std::remove(s.begin(), s.end(), '_'), s.end());
                           return s;
                         });

TEST(OusterPacket, Crc64MatchesTheStandardCheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(crc64(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()),
            0x995DC9BBDF1939FAull);
}

TEST(OusterPacket, Crc64MatchesABitwiseReferenceAtEveryLength) {
  std::mt19937 rng(11);
  std::vector<std::uint8_t> buf(100);
  for (auto& b : buf) b = static_cast<std::uint8_t>(rng());
  for (std::size_t n = 0; n <= buf.size(); ++n) {
    std::uint64_t crc = ~0ull;  // one bit at a time, straight from the definition
    for (std::size_t i = 0; i < n; ++i) {
      crc ^= buf[i];
      for (int b = 0; b < 8; ++b) crc = (crc & 1) ? (crc >> 1) ^ 0xC96C5795D7870F42ull : crc >> 1;
    }
    ASSERT_EQ(crc64(buf.data(), n), ~crc) << n;
  }
}

TEST(OusterPacket, DropsEveryBitFlipWithBadCrc) {
  const PacketFormat f(meta(Profile::Rng19Rfl8Sig16Nir16));
  ASSERT_TRUE(f.hasCrc());
  std::mt19937 rng(5);
  std::vector<std::uint8_t> good;
  encodeLidarPacket(f, randomColumns(f, rng, 9, 16), good);
  std::uniform_int_distribution<std::size_t> pos(0, good.size() * 8 - 1);
  LidarPacketView view;
  for (int i = 0; i < 200; ++i) {
    std::vector<std::uint8_t> bad = good;
    const std::size_t bit = pos(rng);
    bad[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    const PacketStatus s = parseLidarPacket(f, bad, view);
    // A flip in the packet_type field is caught before the CRC is computed.
    if (bit / 8 < 2) {
      EXPECT_EQ(s, PacketStatus::BadPacketType);
    } else {
      EXPECT_EQ(s, PacketStatus::BadCrc) << "bit " << bit;
    }
  }
}

TEST(OusterPacket, DropsWrongInitIdAndSerial) {
  const Metadata m = meta(Profile::Rng15Rfl8Nir8);
  const PacketFormat f(m);
  LidarPacketColumns in;
  in.resize(f);
  std::vector<std::uint8_t> bytes;
  LidarPacketView view;
  in.init_id = m.init_id + 1;
  encodeLidarPacket(f, in, bytes);
  EXPECT_EQ(parseLidarPacket(f, bytes, view), PacketStatus::WrongInitId);
  in.init_id = 0;
  in.serial = m.serialNumber() + 1;
  encodeLidarPacket(f, in, bytes);
  EXPECT_EQ(parseLidarPacket(f, bytes, view), PacketStatus::WrongSerial);
  // Metadata without an init id accepts any.
  Metadata any = m;
  any.init_id = 0;
  in.serial = 0;
  in.init_id = 77;
  const PacketFormat g(any);
  encodeLidarPacket(g, in, bytes);
  ASSERT_EQ(parseLidarPacket(g, bytes, view), PacketStatus::Ok);
  EXPECT_EQ(view.initId(), 77u);
}

TEST(OusterPacket, DropsNonLidarPacketType) {
  const PacketFormat f(meta(Profile::FusaRng15Rfl8Nir8Dual));
  ASSERT_FALSE(f.hasCrc());
  LidarPacketColumns in;
  in.resize(f);
  std::vector<std::uint8_t> bytes;
  encodeLidarPacket(f, in, bytes);
  bytes[0] = 0x02;
  LidarPacketView view;
  EXPECT_EQ(parseLidarPacket(f, bytes, view), PacketStatus::BadPacketType);
}

TEST(OusterPacket, FusaHeaderCarries32BitFrameId) {
  const PacketFormat f(meta(Profile::FusaRng15Rfl8Nir8Dual));
  LidarPacketColumns in;
  in.resize(f);
  in.frame_id = 0x12345678;
  std::vector<std::uint8_t> bytes;
  encodeLidarPacket(f, in, bytes);
  LidarPacketView view;
  ASSERT_EQ(parseLidarPacket(f, bytes, view), PacketStatus::Ok);
  EXPECT_EQ(view.frameId(), 0x12345678u);
  EXPECT_EQ(view.serial(), f.serial());
}

TEST(OusterPacket, LegacyLayoutMatchesOusterDocumentation) {
  Metadata m = meta(Profile::Legacy);
  const PacketFormat f(m);
  EXPECT_EQ(f.packetSize(), 24896u);  // 16 × (16 + 128 × 12 + 4)
  LidarPacketColumns in;
  in.resize(f);
  in.frame_id = 189;
  for (int c = 0; c < 16; ++c) in.columns[c].measurement_id = static_cast<std::uint16_t>(16 + c);
  in.columns[0].pixels[0].range_mm = 0xABCDE;
  std::vector<std::uint8_t> bytes;
  encodeLidarPacket(f, in, bytes);
  LidarPacketView view;
  ASSERT_EQ(parseLidarPacket(f, bytes, view), PacketStatus::Ok);
  EXPECT_EQ(view.encoderCount(1), 17u * 88u);  // 90112 ticks / 1024 columns
  EXPECT_EQ(view.columnStatus(0), 0xFFFFFFFFu);
  EXPECT_EQ(view.columnFrameId(5), 189u);
  std::uint32_t raw;
  std::memcpy(&raw, bytes.data() + 16, 4);
  EXPECT_EQ(raw, 0xABCDEu);
}

TEST(OusterPacket, EncoderWritesUnrepresentableRangeAsNoReturn) {
  const PacketFormat f(meta(Profile::Rng15Rfl8Nir8));
  LidarPacketColumns in;
  in.resize(f);
  in.columns[0].pixels[0].range_mm = f.maxRangeMm() + 8;
  in.columns[0].pixels[1].range_mm = 1007;  // 8 mm units, truncated
  std::vector<std::uint8_t> bytes;
  encodeLidarPacket(f, in, bytes);
  LidarPacketView view;
  ASSERT_EQ(parseLidarPacket(f, bytes, view), PacketStatus::Ok);
  EXPECT_EQ(view.rangeMm(0, 0), 0u);
  EXPECT_EQ(view.rangeMm(0, 1), 1000u);
}

TEST(OusterPacket, EncoderRejectsMalformedInput) {
  const PacketFormat f(meta(Profile::Rng19Rfl8Sig16Nir16));
  LidarPacketColumns in;
  std::vector<std::uint8_t> bytes;
  EXPECT_THROW(encodeLidarPacket(f, in, bytes), std::invalid_argument);
  in.resize(f);
  in.columns[2].measurement_id = 1024;
  EXPECT_THROW(encodeLidarPacket(f, in, bytes), std::invalid_argument);
}

TEST(OusterImu, RoundTripsAndConvertsUnits) {
  ImuSample s;
  s.sys_timestamp_ns = 10;
  s.accel_timestamp_ns = 11;
  s.gyro_timestamp_ns = 12;
  s.accel_mps2 = {0.0f, 0.0f, 9.80665f};
  s.gyro_radps = {0.1f, -0.2f, 0.3f};
  std::vector<std::uint8_t> bytes;
  encodeImuPacket(s, bytes);
  ASSERT_EQ(bytes.size(), 48u);
  float az_g;
  std::memcpy(&az_g, bytes.data() + 32, 4);
  EXPECT_FLOAT_EQ(az_g, 1.0f);
  ImuSample r;
  ASSERT_EQ(parseImuPacket(bytes, r), ImuStatus::Ok);
  EXPECT_EQ(r.gyro_timestamp_ns, 12u);
  EXPECT_NEAR(r.accel_mps2.z(), 9.80665f, 1e-5);
  EXPECT_NEAR(r.gyro_radps.y(), -0.2f, 1e-6);
  EXPECT_EQ(parseImuPacket(std::span(bytes.data(), 47), r), ImuStatus::WrongSize);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(bytes.data() + 40, &nan, 4);
  EXPECT_EQ(parseImuPacket(bytes, r), ImuStatus::NotFinite);
}

}  // namespace
}  // namespace vantage::ouster
