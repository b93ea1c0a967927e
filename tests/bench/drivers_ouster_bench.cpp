// Ouster decode + XYZ throughput for a 1024×10 OS-1-128 stream, one core, as a multiple of real
// time (640 packets/s). Reference in the same run: parsing alone (size, header, CRC checks).
#include <benchmark/benchmark.h>

#include "drivers/ouster/packet.h"
#include "drivers/ouster/scan_assembler.h"

namespace vantage::ouster {
namespace {

constexpr double kRealTimePacketsPerSec = 640.0;  // 1024 columns / 16 per packet × 10 Hz

// Two frames of packets with a plausible range image (every pixel returns).
std::vector<std::vector<std::uint8_t>> stream(const Metadata& m) {
  const PacketFormat f(m);
  std::vector<std::vector<std::uint8_t>> out;
  LidarPacketColumns in;
  in.resize(f);
  for (std::uint32_t frame = 0; frame < 2; ++frame) {
    in.frame_id = frame;
    for (int first = 0; first < m.columns_per_frame; first += 16) {
      for (int c = 0; c < 16; ++c) {
        ColumnData& col = in.columns[c];
        col.measurement_id = static_cast<std::uint16_t>(first + c);
        col.timestamp_ns = 1'000'000'000ull * (frame + 1) + 97'656ull * (first + c);
        for (int r = 0; r < 128; ++r) {
          col.pixels[r].range_mm = 800 + 8 * ((r * 37 + first + c) % 4000);
          col.pixels[r].signal = static_cast<std::uint16_t>(r * 7);
          col.pixels[r].reflectivity = static_cast<std::uint8_t>(r);
        }
      }
      out.emplace_back();
      encodeLidarPacket(f, in, out.back());
    }
  }
  return out;
}

void report(benchmark::State& state, std::size_t packets) {
  state.SetItemsProcessed(static_cast<std::int64_t>(packets));
  state.counters["x_realtime"] = benchmark::Counter(
      static_cast<double>(packets) / kRealTimePacketsPerSec, benchmark::Counter::kIsRate);
}

void BM_OusterParseOnly(benchmark::State& state, Profile p) {
  const Metadata m = makeOs1_128(1024, 10, p);
  const PacketFormat f(m);
  const auto packets = stream(m);
  std::size_t n = 0;
  for (auto _ : state) {
    for (const auto& pkt : packets) {
      LidarPacketView v;
      benchmark::DoNotOptimize(parseLidarPacket(f, pkt, v));
    }
    n += packets.size();
  }
  report(state, n);
}

void BM_OusterDecodeXyz(benchmark::State& state, Profile p) {
  const Metadata m = makeOs1_128(1024, 10, p);
  ScanAssembler a(m);
  const auto packets = stream(m);
  std::size_t n = 0;
  for (auto _ : state) {
    a.reset();  // the same two frames again are a new stream, not late duplicates
    for (const auto& pkt : packets) a.addPacket(pkt, 0);
    while (auto s = a.popScan()) {
      benchmark::DoNotOptimize(s->S_points.data());
      a.recycle(std::move(*s));  // steady state: the consumer hands buffers back
    }
    n += packets.size();
  }
  if (a.counters().complete_frames != 2) state.SkipWithError("frames not decoded");
  report(state, n);
}

// Same, with a consumer that keeps (or drops) every scan instead of recycling it: each frame
// then allocates and page-faults its 2.5 MB afresh.
void BM_OusterDecodeXyzFreshBuffers(benchmark::State& state, Profile p) {
  const Metadata m = makeOs1_128(1024, 10, p);
  ScanAssembler a(m);
  const auto packets = stream(m);
  std::size_t n = 0;
  for (auto _ : state) {
    a.reset();
    for (const auto& pkt : packets) a.addPacket(pkt, 0);
    while (auto s = a.popScan()) benchmark::DoNotOptimize(s->S_points.data());
    n += packets.size();
  }
  report(state, n);
}

BENCHMARK_CAPTURE(BM_OusterParseOnly, Legacy, Profile::Legacy)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OusterDecodeXyz, Legacy, Profile::Legacy)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OusterParseOnly, Rng19Single, Profile::Rng19Rfl8Sig16Nir16)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OusterDecodeXyz, Rng19Single, Profile::Rng19Rfl8Sig16Nir16)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OusterDecodeXyzFreshBuffers, Rng19Single, Profile::Rng19Rfl8Sig16Nir16)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OusterDecodeXyz, Rng19Dual, Profile::Rng19Rfl8Sig16Nir16Dual)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OusterDecodeXyz, Rng15LowBandwidth, Profile::Rng15Rfl8Nir8)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vantage::ouster
