#include "tools/sim/lidar.h"

#include <algorithm>
#include <cmath>

#include "tools/sim/random.h"

namespace vantage::sim {
namespace {

// Plausible OS-1 calibrated reflectivity (0–255, 100 ≈ a white Lambertian target) by label.
std::uint8_t reflectivityOf(const std::string& label) {
  if (label == "traffic_cone") return 220;  // retro-reflective collar
  if (label == "forklift" || label == "robot_arm") return 90;
  if (label == "wall" || label == "ceiling" || label == "drywall") return 80;
  if (label == "floor") return 35;
  if (label == "chair" || label == "sofa") return 25;
  if (label == "window_frame" || label == "work_platform") return 70;
  if (label == "plant") return 50;
  return 55;
}

ouster::Profile profileOf(const std::string& name) {
  const auto p = ouster::profileFromName(name);
  if (!p) throw ouster::MetadataError("udp_profile_lidar", "unknown profile '" + name + "'");
  return *p;
}

}  // namespace

std::string LidarSimConfig::validate() const {
  if (columns != 512 && columns != 1024 && columns != 2048) {
    return "columns = " + std::to_string(columns) + ": use 512, 1024 or 2048";
  }
  if (rate_hz != 10 && rate_hz != 20)
    return "rate_hz = " + std::to_string(rate_hz) + ": use 10 or 20";
  if (columns == 2048 && rate_hz != 10) return "columns = 2048 runs at rate_hz = 10 only";
  if (min_range_m >= max_range_m) return "min_range_m must be below max_range_m";
  return "";
}

LidarSim::LidarSim(const World& world, const LidarSimConfig& config, const Pose3& T_B_S,
                   std::uint64_t seed)
    : world_(world),
      config_(config),
      T_B_S_(T_B_S),
      seed_(seed),
      metadata_(ouster::makeOs1_128(config.columns, config.rate_hz, profileOf(config.profile))),
      metadata_json_(ouster::toJson(metadata_)),
      format_(metadata_),
      lut_(metadata_),
      frame_period_ns_(kNsPerSec / config.rate_hz) {
  const std::string err = config.validate();
  if (!err.empty()) throw ouster::MetadataError("lidar", err);
  label_reflectivity_.reserve(world.instances().size());
  for (const Instance& inst : world.instances())
    label_reflectivity_.push_back(reflectivityOf(inst.label));
}

TimeNs LidarSim::columnTime(std::int64_t frame, int measurement_id) const {
  return frame * frame_period_ns_ + (frame_period_ns_ * measurement_id) / lut_.columns();
}

void LidarSim::simulateColumn(std::int64_t frame, int measurement_id, const Pose3& T_W_S,
                              std::vector<SimReturn>& out) const {
  const int rows = lut_.rows();
  out.assign(rows, SimReturn{});
  const Eigen::Matrix3f R = T_W_S.linear().cast<float>();
  const Vec3f t = T_W_S.translation().cast<float>();
  const float near = static_cast<float>(config_.min_range_m);
  const float far = static_cast<float>(config_.max_range_m + 4.0 * config_.noise_sigma_m);
  Vec3f o[16], d[16], n[16];
  float hit_t[16];
  int inst[16];
  for (int r0 = 0; r0 < rows; r0 += 16) {
    const int cnt = std::min(16, rows - r0);
    for (int i = 0; i < cnt; ++i) {
      o[i] = R * lut_.offset(r0 + i, measurement_id) + t;
      d[i] = R * lut_.direction(r0 + i, measurement_id);
      hit_t[i] = 0.0f;
    }
    world_.intersect16(o, d, 0.0f, far, cnt, hit_t, inst, n, true);
    // Range noise: one Box–Muller pair per two rows (r0 is even), drawn when either row hit.
    int pair_row = -1;
    double pair_noise[2] = {0.0, 0.0};
    for (int i = 0; i < cnt; ++i) {
      if (hit_t[i] < 0) continue;
      const int row = r0 + i;
      if (config_.noise_sigma_m > 0 && row / 2 != pair_row) {
        pair_row = row / 2;
        gaussianPair(seed_, static_cast<std::uint64_t>(frame),
                     static_cast<std::uint64_t>(measurement_id),
                     static_cast<std::uint64_t>(pair_row), pair_noise[0], pair_noise[1]);
      }
      const double noise =
          config_.noise_sigma_m > 0 ? config_.noise_sigma_m * pair_noise[row & 1] : 0.0;
      const double range = hit_t[i] + noise;
      if (range < near || range > config_.max_range_m) continue;
      SimReturn& ret = out[row];
      ret.range_m = static_cast<float>(range);
      ret.instance = inst[i];
      ret.reflectivity = label_reflectivity_[inst[i] - 1];
      const double cos_inc = std::abs(static_cast<double>(n[i].dot(d[i])));
      const double sig =
          2.0e4 * ret.reflectivity / 100.0 * (0.2 + 0.8 * cos_inc) / std::max(1.0, range * range);
      ret.signal = static_cast<std::uint16_t>(std::clamp(sig + 3.0, 0.0, 65535.0));
      ret.nir =
          static_cast<std::uint16_t>(std::clamp(150.0 + 4.0 * ret.reflectivity, 0.0, 65535.0));
    }
  }
}

void LidarSim::packets(TimeNs t0, TimeNs t1, const std::function<Pose3(TimeNs)>& T_W_B_at,
                       std::vector<std::vector<std::uint8_t>>& out,
                       std::vector<SimReturn>* returns) const {
  if (t1 <= t0) return;
  const int W = lut_.columns();
  const int per_packet = format_.columnsPerPacket();
  const int packets_per_frame = W / per_packet;
  const DurationNs T = frame_period_ns_;
  // Packets are emitted when their last column fires; scan the frames that can hold one.
  const std::int64_t f0 = std::max<std::int64_t>(0, t0 / T - 1);
  const std::int64_t f1 = t1 / T + 1;
  ouster::LidarPacketColumns cols;
  cols.resize(format_);
  std::vector<SimReturn> col_returns;
  for (std::int64_t f = f0; f <= f1; ++f) {
    for (int p = 0; p < packets_per_frame; ++p) {
      const int last = p * per_packet + per_packet - 1;
      const TimeNs emit = columnTime(f, last);
      if (emit <= t0 || emit > t1 || emit < 0) continue;
      cols.frame_id = static_cast<std::uint32_t>(f & 0xFFFF);
      for (int k = 0; k < per_packet; ++k) {
        const int mid = p * per_packet + k;
        const TimeNs tc = columnTime(f, mid);
        const Pose3 T_W_S = T_W_B_at(tc) * T_B_S_;
        simulateColumn(f, mid, T_W_S, col_returns);
        ouster::ColumnData& c = cols.columns[k];
        c.timestamp_ns = static_cast<std::uint64_t>(tc);
        c.measurement_id = static_cast<std::uint16_t>(mid);
        c.valid = true;
        for (int r = 0; r < lut_.rows(); ++r) {
          const SimReturn& s = col_returns[r];
          ouster::PixelData& px = c.pixels[r];
          px = ouster::PixelData{};
          if (s.range_m > 0) {
            px.range_mm = static_cast<std::uint32_t>(std::lround(s.range_m * 1000.0f));
            px.reflectivity = s.reflectivity;
            px.signal = s.signal;
          }
          px.nir = s.nir;
        }
        if (returns) returns->insert(returns->end(), col_returns.begin(), col_returns.end());
      }
      out.emplace_back();
      ouster::encodeLidarPacket(format_, cols, out.back());
    }
  }
}

void LidarSim::simulateFrame(std::int64_t frame, const Pose3& T_W_B,
                             std::vector<SimReturn>& returns) const {
  const int W = lut_.columns(), H = lut_.rows();
  returns.assign(static_cast<std::size_t>(W) * H, SimReturn{});
  const Pose3 T_W_S = T_W_B * T_B_S_;
  std::vector<SimReturn> col;
  for (int m = 0; m < W; ++m) {
    simulateColumn(frame, m, T_W_S, col);
    for (int r = 0; r < H; ++r) returns[static_cast<std::size_t>(r) * W + m] = col[r];
  }
}

}  // namespace vantage::sim
