// Robot state estimate in: pose + twist with covariance from the simulator or DDS
// nav_msgs/Odometry (e.g. FAST-LIO2), optionally SLAM's registered cloud instead of raw scans.
// Every message passes the validator before anything downstream sees it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/time.h"
#include "core/geometry/types.h"
#include "core/sensors/odometry.h"

namespace vantage::odom {

enum class SourceStatus { Message, NotReady, End };

class OdometrySource {
 public:
  virtual ~OdometrySource() = default;
  virtual SourceStatus read(Odometry& out) = 0;
  virtual std::string describe() const = 0;
};

// sensor_msgs/PointCloud2 from SLAM, already registered in the odometry world frame.
struct RegisteredCloud {
  TimeNs stamp = 0;
  std::vector<Vec3f> W_points;
};

class RegisteredCloudSource {
 public:
  virtual ~RegisteredCloudSource() = default;
  virtual SourceStatus read(RegisteredCloud& out) = 0;
  virtual std::string describe() const = 0;
};

enum class OdometryCheck {
  Ok,
  NotFinite,       // NaN/Inf in the pose, twist or covariance
  BadRotation,     // rotation not orthonormal (|RᵀR − I| > 1e-3 or det ≤ 0)
  TimeBackwards,   // older than the last accepted message
  DuplicateStamp,  // same stamp as the last accepted message
};
const char* odometryCheckName(OdometryCheck c);

struct OdometryCounters {
  std::uint64_t accepted = 0;
  std::uint64_t not_finite = 0;
  std::uint64_t bad_rotation = 0;
  std::uint64_t time_backwards = 0;
  std::uint64_t duplicate_stamp = 0;
  std::uint64_t rejected() const {
    return not_finite + bad_rotation + time_backwards + duplicate_stamp;
  }
};

// Stateful: remembers the last accepted stamp. A rejected message changes nothing but a counter.
class OdometryValidator {
 public:
  OdometryCheck check(const Odometry& o);
  OdometryCheck check(const RegisteredCloud& c);  // finite points, time moving forward
  void reset() { have_last_ = have_last_cloud_ = false; }
  const OdometryCounters& counters() const { return counters_; }
  const OdometryCounters& cloudCounters() const { return cloud_counters_; }

 private:
  bool have_last_ = false, have_last_cloud_ = false;
  TimeNs last_ = 0, last_cloud_ = 0;
  OdometryCounters counters_, cloud_counters_;
};

// A source whose output has been validated: rejected messages are counted and skipped.
class ValidatedOdometrySource final : public OdometrySource {
 public:
  explicit ValidatedOdometrySource(OdometrySource& inner) : inner_(inner) {}
  SourceStatus read(Odometry& out) override;
  std::string describe() const override { return "validated:" + inner_.describe(); }
  const OdometryValidator& validator() const { return validator_; }

 private:
  OdometrySource& inner_;
  OdometryValidator validator_;
};

}  // namespace vantage::odom
