// Odometry validation and velocity limiting at the driver boundary.
#include <gtest/gtest.h>

#include <deque>

#include "drivers/base/base.h"
#include "drivers/odom/odometry_source.h"

namespace vantage {
namespace {

Odometry odom(TimeNs t, double x = 0) {
  Odometry o;
  o.stamp = t;
  o.T_W_B = toPose3(Pose2{x, 0, 0.3});
  return o;
}

TEST(OdometryValidator, AcceptsFiniteForwardMovingMessages) {
  odom::OdometryValidator v;
  EXPECT_EQ(v.check(odom(10)), odom::OdometryCheck::Ok);
  EXPECT_EQ(v.check(odom(20)), odom::OdometryCheck::Ok);
  EXPECT_EQ(v.counters().accepted, 2u);
}

TEST(OdometryValidator, RejectsNanAndInfWithACount) {
  odom::OdometryValidator v;
  Odometry o = odom(10);
  o.T_W_B.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(v.check(o), odom::OdometryCheck::NotFinite);
  o = odom(11);
  o.B_w.z() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(v.check(o), odom::OdometryCheck::NotFinite);
  o = odom(12);
  o.pose_covariance(3, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(v.check(o), odom::OdometryCheck::NotFinite);
  EXPECT_EQ(v.counters().not_finite, 3u);
  EXPECT_EQ(v.counters().accepted, 0u);
  // Rejected messages do not advance time.
  EXPECT_EQ(v.check(odom(5)), odom::OdometryCheck::Ok);
}

TEST(OdometryValidator, RejectsTimeGoingBackwardsAndDuplicates) {
  odom::OdometryValidator v;
  ASSERT_EQ(v.check(odom(100)), odom::OdometryCheck::Ok);
  EXPECT_EQ(v.check(odom(99)), odom::OdometryCheck::TimeBackwards);
  EXPECT_EQ(v.check(odom(100)), odom::OdometryCheck::DuplicateStamp);
  EXPECT_EQ(v.check(odom(101)), odom::OdometryCheck::Ok);
  EXPECT_EQ(v.counters().time_backwards, 1u);
  EXPECT_EQ(v.counters().duplicate_stamp, 1u);
  EXPECT_EQ(v.counters().rejected(), 2u);
}

TEST(OdometryValidator, RejectsNonRotations) {
  odom::OdometryValidator v;
  Odometry o = odom(1);
  o.T_W_B.linear() *= 1.1;
  EXPECT_EQ(v.check(o), odom::OdometryCheck::BadRotation);
  o = odom(2);
  o.T_W_B.linear().col(2) *= -1.0;  // a reflection
  EXPECT_EQ(v.check(o), odom::OdometryCheck::BadRotation);
}

TEST(OdometryValidator, ChecksRegisteredClouds) {
  odom::OdometryValidator v;
  odom::RegisteredCloud c;
  c.stamp = 5;
  c.W_points = {Vec3f(1, 2, 3)};
  EXPECT_EQ(v.check(c), odom::OdometryCheck::Ok);
  c.stamp = 6;
  c.W_points.push_back(Vec3f(0, std::numeric_limits<float>::infinity(), 0));
  EXPECT_EQ(v.check(c), odom::OdometryCheck::NotFinite);
  c.W_points.pop_back();
  c.stamp = 4;
  EXPECT_EQ(v.check(c), odom::OdometryCheck::TimeBackwards);
  EXPECT_EQ(v.cloudCounters().rejected(), 2u);
}

class ScriptedOdometry final : public odom::OdometrySource {
 public:
  std::deque<Odometry> q;
  odom::SourceStatus read(Odometry& out) override {
    if (q.empty()) return odom::SourceStatus::End;
    out = q.front();
    q.pop_front();
    return odom::SourceStatus::Message;
  }
  std::string describe() const override { return "scripted"; }
};

TEST(OdometryValidator, ValidatedSourceSkipsRejectedMessages) {
  ScriptedOdometry inner;
  inner.q = {odom(1, 0.0), odom(3, 1.0), odom(2, 9.0), odom(4, 2.0)};
  inner.q[1].B_v.x() = std::numeric_limits<double>::quiet_NaN();
  odom::ValidatedOdometrySource s(inner);
  Odometry o;
  std::vector<double> xs;
  while (s.read(o) == odom::SourceStatus::Message) xs.push_back(o.T_W_B.translation().x());
  EXPECT_EQ(xs, (std::vector<double>{0.0, 9.0, 2.0}));
  EXPECT_EQ(s.validator().counters().not_finite, 1u);
}

class RecordingBase final : public base::BaseInterface {
 public:
  std::vector<VelocityCommand> sent;
  bool accept = true;
  bool send(const VelocityCommand& c) override {
    if (accept) sent.push_back(c);
    return accept;
  }
  std::string describe() const override { return "recording"; }
};

base::VelocityLimits limits() {
  base::VelocityLimits l;
  l.max_forward_mps = 1.0;
  l.max_backward_mps = 0.3;
  l.max_yaw_rate_radps = 0.6;
  l.max_accel_mps2 = 1.0;
  l.max_yaw_accel_radps2 = 2.0;
  return l;
}

VelocityCommand cmd(TimeNs t, double v, double w) {
  VelocityCommand c;
  c.stamp = t;
  c.v_mps = v;
  c.w_radps = w;
  return c;
}

TEST(LimitedBase, ClampsSpeedAndAccelerationBeforeSending) {
  RecordingBase inner;
  base::LimitedBase b(inner, limits());
  ASSERT_TRUE(b.send(cmd(0, 5.0, 3.0)));  // first: one 0.1 s step from standstill
  EXPECT_DOUBLE_EQ(inner.sent.back().v_mps, 0.1);
  EXPECT_DOUBLE_EQ(inner.sent.back().w_radps, 0.2);
  for (int i = 1; i <= 20; ++i) b.send(cmd(i * 100'000'000, 5.0, 3.0));
  EXPECT_DOUBLE_EQ(inner.sent.back().v_mps, 1.0);  // ramped up to the speed limit
  EXPECT_DOUBLE_EQ(inner.sent.back().w_radps, 0.6);
  EXPECT_DOUBLE_EQ(inner.sent[5].v_mps, 0.6);  // 1 m/s² × 0.5 s after 0.1
  b.send(cmd(2'100'000'000, -5.0, 0.0));
  EXPECT_NEAR(inner.sent.back().v_mps, 0.9, 1e-12);  // decelerating, not reversing at once
  EXPECT_EQ(b.counters().speed_limited, 22u);
  EXPECT_GT(b.counters().accel_limited, 5u);
  for (const auto& c : inner.sent) {
    EXPECT_LE(c.v_mps, 1.0);
    EXPECT_GE(c.v_mps, -0.3);
    EXPECT_LE(std::abs(c.w_radps), 0.6);
  }
}

// Sideways speed (a legged base) only within max_lateral_mps and its acceleration limit; a
// base without it (the default, 0) is never sent any.
TEST(LimitedBase, ClampsSidewaysSpeedAndNeverSendsItToABaseWithoutIt) {
  RecordingBase inner;
  base::LimitedBase wheeled(inner, limits());
  VelocityCommand c = cmd(0, 0.0, 0.0);
  c.vy_mps = 0.4;
  wheeled.send(c);
  EXPECT_DOUBLE_EQ(inner.sent.back().vy_mps, 0.0);
  EXPECT_EQ(wheeled.counters().speed_limited, 1u);
  base::VelocityLimits l = limits();
  l.max_lateral_mps = 0.5;
  l.max_lateral_accel_mps2 = 0.5;
  base::LimitedBase legged(inner, l);
  for (int i = 0; i <= 20; ++i) {
    c.stamp = i * 100'000'000;
    c.vy_mps = -2.0;
    legged.send(c);
    if (i == 0) {
      EXPECT_DOUBLE_EQ(inner.sent.back().vy_mps, -0.05);  // 0.5 m/s² × 0.1 s
    }
  }
  EXPECT_DOUBLE_EQ(inner.sent.back().vy_mps, -0.5);
  c.stamp = 2'100'000'000;
  c.vy_mps = std::numeric_limits<double>::quiet_NaN();
  legged.send(c);
  EXPECT_DOUBLE_EQ(inner.sent.back().vy_mps, -0.45);  // a stop, decelerating
  EXPECT_EQ(legged.counters().not_finite, 1u);
}

TEST(LimitedBase, NanCommandBecomesAStop) {
  RecordingBase inner;
  base::LimitedBase b(inner, limits());
  b.send(cmd(0, 0.1, 0));
  b.send(cmd(100'000'000, std::numeric_limits<double>::quiet_NaN(), 0.1));
  EXPECT_DOUBLE_EQ(inner.sent.back().v_mps, 0.0);
  EXPECT_DOUBLE_EQ(inner.sent.back().w_radps, 0.0);
  EXPECT_EQ(b.counters().not_finite, 1u);
}

TEST(LimitedBase, EmergencyStopIsImmediate) {
  RecordingBase inner;
  base::LimitedBase b(inner, limits());
  for (int i = 0; i <= 20; ++i) b.send(cmd(i * 100'000'000, 1.0, 0));
  ASSERT_DOUBLE_EQ(inner.sent.back().v_mps, 1.0);
  b.emergencyStop(2'050'000'000);
  EXPECT_DOUBLE_EQ(inner.sent.back().v_mps, 0.0);
  // After the stop, ramping restarts from zero.
  b.send(cmd(2'150'000'000, 1.0, 0));
  EXPECT_NEAR(inner.sent.back().v_mps, 0.1, 1e-12);
}

TEST(LimitedBase, StaleLastCommandMeansTheBaseHasStopped) {
  RecordingBase inner;
  base::LimitedBase b(inner, limits());
  for (int i = 0; i <= 20; ++i) b.send(cmd(i * 100'000'000, 1.0, 0));
  // 3 s of silence (> stale_after_s): the next command ramps from standstill.
  b.send(cmd(5'000'000'000, 1.0, 0));
  EXPECT_NEAR(inner.sent.back().v_mps, 0.5, 1e-12);  // 1 m/s² × 0.5 s hold time
}

TEST(LimitedBase, TimeGoingBackwardsIsCountedAndHasNoAcceleration) {
  RecordingBase inner;
  base::LimitedBase b(inner, limits());
  b.send(cmd(1'000'000'000, 0.1, 0));
  b.send(cmd(900'000'000, 1.0, 0));
  EXPECT_DOUBLE_EQ(inner.sent.back().v_mps, 0.1);
  EXPECT_EQ(inner.sent.back().stamp, 1'000'000'000);
  EXPECT_EQ(b.counters().time_backwards, 1u);
}

TEST(LimitedBase, FailedSendIsCountedAndDoesNotMoveTheReference) {
  RecordingBase inner;
  base::LimitedBase b(inner, limits());
  inner.accept = false;
  EXPECT_FALSE(b.send(cmd(0, 1.0, 0)));
  EXPECT_EQ(b.counters().send_failed, 1u);
  inner.accept = true;
  b.send(cmd(100'000'000, 1.0, 0));
  EXPECT_DOUBLE_EQ(inner.sent.back().v_mps, 0.1);  // still the first command
}

TEST(LimitedBase, RejectsInvalidLimits) {
  RecordingBase inner;
  base::VelocityLimits l = limits();
  l.max_accel_mps2 = 0;
  EXPECT_THROW(base::LimitedBase(inner, l), std::invalid_argument);
  l = limits();
  l.max_forward_mps = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(l.validate(), "");
}

}  // namespace
}  // namespace vantage
