// The status task's stuck watch: a robot that stays within the radius of where it last arrived
// for the timeout is stuck; moving farther starts the count again; a zero timeout never fires.
#include "firmware/mission/stuck_watch.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vantage {
namespace {

TEST(StuckWatch, ARobotThatStaysWithinTheRadiusForTheTimeoutIsStuck) {
  StuckWatch w(300.0, 0.5);
  EXPECT_FALSE(w.update(fromSec(10.0), Vec2(29.3, 34.05)));
  // Jitter of an escape that gets nowhere.
  for (double t = 10.0; t < 309.9; t += 0.1) {
    EXPECT_FALSE(w.update(fromSec(t), Vec2(29.3 + 0.1 * std::sin(t), 34.05 + 0.1 * std::cos(t))))
        << "at " << t << " s";
  }
  EXPECT_TRUE(w.update(fromSec(310.0), Vec2(29.35, 34.0)));
  EXPECT_EQ(w.anchor(), Vec2(29.3, 34.05));
}

TEST(StuckWatch, MovingFartherThanTheRadiusStartsTheCountAgain) {
  StuckWatch w(300.0, 0.5);
  w.update(fromSec(0.0), Vec2(0.0, 0.0));
  EXPECT_FALSE(w.update(fromSec(299.0), Vec2(0.4, 0.0)));
  EXPECT_FALSE(w.update(fromSec(299.5), Vec2(0.6, 0.0)));  // arrived somewhere else
  EXPECT_EQ(w.anchor(), Vec2(0.6, 0.0));
  EXPECT_FALSE(w.update(fromSec(599.0), Vec2(0.6, 0.4)));
  EXPECT_TRUE(w.update(fromSec(599.5), Vec2(0.6, 0.4)));
}

TEST(StuckWatch, ARobotDrivingSlowlyIsNeverStuck) {
  StuckWatch w(30.0, 0.5);
  for (double t = 0.0; t < 1000.0; t += 0.1) {
    ASSERT_FALSE(w.update(fromSec(t), Vec2(0.02 * t, 0.0))) << "at " << t << " s";
  }
}

TEST(StuckWatch, AZeroTimeoutIsNeverStuck) {
  StuckWatch w(0.0, 0.5);
  for (double t = 0.0; t < 5000.0; t += 10.0) ASSERT_FALSE(w.update(fromSec(t), Vec2(1.0, 2.0)));
}

}  // namespace
}  // namespace vantage
