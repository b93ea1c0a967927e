// The simulated Ouster OS-1-128: ray directions and offsets come from the drivers' XyzLut of a
// real-style metadata document (makeOs1_128), each column is cast from the sensor pose at its own
// firing time (motion distortion, as on the real sensor), ranges get Gaussian noise, and the
// result is written with the drivers' packet encoder — so the robot's decoder decodes the
// simulated sensor by construction.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/common/config_fields.h"
#include "core/common/time.h"
#include "core/geometry/types.h"
#include "drivers/ouster/metadata.h"
#include "drivers/ouster/packet.h"
#include "drivers/ouster/xyz_lut.h"
#include "tools/sim/world.h"

namespace vantage::sim {

struct LidarSimConfig {
  int columns = 1024;  // columns per frame: 512 | 1024 | 2048
  int rate_hz = 10;    // 10 | 20 (2048 only at 10)
  std::string profile = "RNG19_RFL8_SIG16_NIR16";
  double min_range_m = 0.3;
  double max_range_m = 100.0;
  double noise_sigma_m = 0.015;  // OS-1 range repeatability

  template <class V>
  void visit(V& v) {
    v.field("columns", columns, "columns per frame (512 | 1024 | 2048)", cfg::Range{512, 2048}, "");
    v.field("rate_hz", rate_hz, "frame rate (10 | 20)", cfg::Range{10, 20}, "Hz");
    v.field("profile", profile, "udp_profile_lidar",
            cfg::Choices{"RNG19_RFL8_SIG16_NIR16", "LEGACY", "RNG15_RFL8_NIR8",
                         "RNG19_RFL8_SIG16_NIR16_DUAL", "RNG15_RFL8_NIR8_DUAL", "FIVE_WORD_PIXEL"});
    v.field("min_range_m", min_range_m, "closer returns are dropped", cfg::Range{0, 10}, "m");
    v.field("max_range_m", max_range_m, "farther returns are dropped", cfg::Range{1, 500}, "m");
    v.field("noise_sigma_m", noise_sigma_m, "Gaussian range noise", cfg::Range{0, 1}, "m");
  }
  std::string validate() const;
};

// One simulated return before encoding.
struct SimReturn {
  float range_m = 0.0f;  // 0 = no return
  int instance = kNoInstance;
  std::uint8_t reflectivity = 0;
  std::uint16_t signal = 0;
  std::uint16_t nir = 0;
};

class LidarSim {
 public:
  // T_B_S: the sensor on the body (robot profile lidar mount). Throws ouster::MetadataError for
  // an impossible mode.
  LidarSim(const World& world, const LidarSimConfig& config, const Pose3& T_B_S,
           std::uint64_t seed);

  const ouster::Metadata& metadata() const { return metadata_; }
  const std::string& metadataJson() const { return metadata_json_; }
  const ouster::PacketFormat& format() const { return format_; }
  const ouster::XyzLut& lut() const { return lut_; }
  const Pose3& T_B_S() const { return T_B_S_; }
  int rows() const { return lut_.rows(); }
  int columns() const { return lut_.columns(); }
  DurationNs framePeriodNs() const { return frame_period_ns_; }

  // Firing time of column `measurement_id` of frame `frame` (frame 0 starts at t = 0).
  TimeNs columnTime(std::int64_t frame, int measurement_id) const;

  // The returns of one column fired from sensor pose T_W_S; `out` gets rows() entries.
  void simulateColumn(std::int64_t frame, int measurement_id, const Pose3& T_W_S,
                      std::vector<SimReturn>& out) const;

  // Encodes the packets whose last column fires in (t0, t1]; each column is cast from
  // T_W_B_at(its firing time) · T_B_S. Appends UDP payloads to `out`; if `returns` is given,
  // appends the simulated returns of every encoded column too (rows() per column, column order).
  void packets(TimeNs t0, TimeNs t1, const std::function<Pose3(TimeNs)>& T_W_B_at,
               std::vector<std::vector<std::uint8_t>>& out,
               std::vector<SimReturn>* returns = nullptr) const;

  // A whole frame from a fixed body pose (benchmarks, tests): returns[row * columns + mid].
  void simulateFrame(std::int64_t frame, const Pose3& T_W_B, std::vector<SimReturn>& returns) const;

 private:
  const World& world_;
  LidarSimConfig config_;
  Pose3 T_B_S_;
  std::uint64_t seed_;
  ouster::Metadata metadata_;
  std::string metadata_json_;
  ouster::PacketFormat format_;
  ouster::XyzLut lut_;
  DurationNs frame_period_ns_;
  std::vector<std::uint8_t> label_reflectivity_;  // per instance
};

}  // namespace vantage::sim
