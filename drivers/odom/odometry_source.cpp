// Odometry validation: what a SLAM process sends is checked at the boundary, never trusted.
#include "drivers/odom/odometry_source.h"

namespace vantage::odom {

const char* odometryCheckName(OdometryCheck c) {
  switch (c) {
    case OdometryCheck::Ok:
      return "ok";
    case OdometryCheck::NotFinite:
      return "not_finite";
    case OdometryCheck::BadRotation:
      return "bad_rotation";
    case OdometryCheck::TimeBackwards:
      return "time_backwards";
    case OdometryCheck::DuplicateStamp:
      return "duplicate_stamp";
  }
  return "unknown";
}

namespace {
OdometryCheck count(OdometryCheck c, OdometryCounters& k) {
  switch (c) {
    case OdometryCheck::Ok:
      ++k.accepted;
      break;
    case OdometryCheck::NotFinite:
      ++k.not_finite;
      break;
    case OdometryCheck::BadRotation:
      ++k.bad_rotation;
      break;
    case OdometryCheck::TimeBackwards:
      ++k.time_backwards;
      break;
    case OdometryCheck::DuplicateStamp:
      ++k.duplicate_stamp;
      break;
  }
  return c;
}

OdometryCheck timeCheck(bool have_last, TimeNs last, TimeNs stamp) {
  if (!have_last) return OdometryCheck::Ok;
  if (stamp < last) return OdometryCheck::TimeBackwards;
  if (stamp == last) return OdometryCheck::DuplicateStamp;
  return OdometryCheck::Ok;
}
}  // namespace

OdometryCheck OdometryValidator::check(const Odometry& o) {
  if (!o.T_W_B.matrix().allFinite() || !o.B_v.allFinite() || !o.B_w.allFinite() ||
      !o.pose_covariance.allFinite() || !o.twist_covariance.allFinite())
    return count(OdometryCheck::NotFinite, counters_);
  const Mat3 R = o.T_W_B.linear();
  if ((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() <= 0)
    return count(OdometryCheck::BadRotation, counters_);
  const OdometryCheck t = timeCheck(have_last_, last_, o.stamp);
  if (t != OdometryCheck::Ok) return count(t, counters_);
  have_last_ = true;
  last_ = o.stamp;
  return count(OdometryCheck::Ok, counters_);
}

OdometryCheck OdometryValidator::check(const RegisteredCloud& c) {
  for (const Vec3f& p : c.W_points)
    if (!p.allFinite()) return count(OdometryCheck::NotFinite, cloud_counters_);
  const OdometryCheck t = timeCheck(have_last_cloud_, last_cloud_, c.stamp);
  if (t != OdometryCheck::Ok) return count(t, cloud_counters_);
  have_last_cloud_ = true;
  last_cloud_ = c.stamp;
  return count(OdometryCheck::Ok, cloud_counters_);
}

SourceStatus ValidatedOdometrySource::read(Odometry& out) {
  for (;;) {
    Odometry o;
    const SourceStatus s = inner_.read(o);
    if (s != SourceStatus::Message) return s;
    if (validator_.check(o) == OdometryCheck::Ok) {
      out = o;
      return SourceStatus::Message;
    }
  }
}

}  // namespace vantage::odom
