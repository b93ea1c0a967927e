#include "core/planning/first_lock.h"

#include <gtest/gtest.h>

#include <vector>

namespace vantage::planning {
namespace {

TimeNs sec(double s) { return fromSec(s); }

// Two viewpoints A and B: the tour starts with A, then B, then A again — the lock keeps B.
TEST(FirstLock, KeepsTheCurrentFirstWhenTheOneItReplacedComesBack) {
  FirstLock lock(30.0);
  const std::vector<std::int64_t> keys = {10, 20};  // A, B
  bool locked = false;
  EXPECT_EQ(lock.choose(sec(0), keys, 0, &locked), 0);
  EXPECT_FALSE(locked);
  EXPECT_EQ(lock.choose(sec(5), keys, 1, &locked), 1);  // A -> B: a change, no turns yet
  EXPECT_FALSE(locked);
  EXPECT_EQ(lock.choose(sec(10), keys, 0, &locked), 1);  // back to A: B stays first
  EXPECT_TRUE(locked);
  EXPECT_EQ(lock.choose(sec(20), keys, 0, &locked), 1);  // still locked
  EXPECT_FALSE(locked);
  // The lock ends after 30 s: A may be first again (and that change is a first one).
  EXPECT_EQ(lock.choose(sec(41), keys, 0, &locked), 0);
}

TEST(FirstLock, LetsAThirdViewpointAndAGoneLockedOneThrough) {
  FirstLock lock(30.0);
  EXPECT_EQ(lock.choose(sec(0), std::vector<std::int64_t>{10, 20}, 0), 0);
  EXPECT_EQ(lock.choose(sec(1), std::vector<std::int64_t>{10, 20}, 1), 1);
  // A third viewpoint replacing B is no turn-taking.
  EXPECT_EQ(lock.choose(sec(2), std::vector<std::int64_t>{10, 20, 30}, 2), 2);
  // A, then C: A did not come back right after C.
  bool locked = false;
  EXPECT_EQ(lock.choose(sec(3), std::vector<std::int64_t>{10, 30}, 0, &locked), 0);
  EXPECT_FALSE(locked);
  EXPECT_EQ(lock.choose(sec(4), std::vector<std::int64_t>{10, 30}, 1, &locked), 0);
  EXPECT_TRUE(locked);  // C after A after C: A is kept
  // A reached (no longer a candidate): the lock lets go.
  EXPECT_EQ(lock.choose(sec(5), std::vector<std::int64_t>{30}, 0, &locked), 0);
  // Turns taken long ago (beyond 2 × lock_s) start no lock.
  FirstLock slow(30.0);
  EXPECT_EQ(slow.choose(sec(0), std::vector<std::int64_t>{10, 20}, 0), 0);
  EXPECT_EQ(slow.choose(sec(100), std::vector<std::int64_t>{10, 20}, 1), 1);
  EXPECT_EQ(slow.choose(sec(200), std::vector<std::int64_t>{10, 20}, 0), 0);
  // lock_s 0: off.
  FirstLock off(0.0);
  EXPECT_EQ(off.choose(sec(0), std::vector<std::int64_t>{10, 20}, 0), 0);
  EXPECT_EQ(off.choose(sec(1), std::vector<std::int64_t>{10, 20}, 1), 1);
  EXPECT_EQ(off.choose(sec(2), std::vector<std::int64_t>{10, 20}, 0), 0);
}

}  // namespace
}  // namespace vantage::planning
