#include "scheduler/channel.h"

#include <gtest/gtest.h>

namespace vantage::sched {
namespace {

TEST(Latest, StartsEmptyAtVersionZero) {
  Latest<int> c("c");
  EXPECT_EQ(c.read(), nullptr);
  EXPECT_EQ(c.version(), 0u);
}

TEST(Latest, KeepsNewestValueAndCountsVersions) {
  Latest<int> c("c");
  c.write(1);
  c.write(2);
  ASSERT_NE(c.read(), nullptr);
  EXPECT_EQ(*c.read(), 2);
  EXPECT_EQ(c.version(), 2u);
  auto [v, ver] = c.readVersioned();
  EXPECT_EQ(*v, 2);
  EXPECT_EQ(ver, 2u);
}

TEST(Latest, ReaderKeepsItsValueWhileWriterReplacesIt) {
  Latest<std::vector<int>> c("c");
  c.write({1, 2, 3});
  auto held = c.read();
  c.write({4});
  EXPECT_EQ(held->size(), 3u);
  EXPECT_EQ(c.read()->size(), 1u);
}

TEST(Latest, LockstepWritesAreStagedUntilCommitInTaskOrder) {
  Latest<int> c("c");
  WriterContext& w = currentWriter();
  w.lockstep = true;
  w.task_index = 5;
  c.write(50);
  w.task_index = 2;
  c.write(20);
  w.lockstep = false;
  w.task_index = -1;
  EXPECT_EQ(c.read(), nullptr);  // invisible before the commit
  EXPECT_EQ(c.version(), 0u);
  EXPECT_TRUE(c.commit());
  // Task 5 comes after task 2 in the table, so its write is the newest.
  EXPECT_EQ(*c.read(), 50);
  EXPECT_EQ(c.version(), 2u);
  EXPECT_FALSE(c.commit());
}

TEST(BoundedQueue, DropsOldestWhenFullAndCountsDrops) {
  BoundedQueue<int> q("q", 3);
  for (int i = 0; i < 5; ++i) q.push(i);
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(q.drops(), 2u);
  EXPECT_EQ(q.version(), 5u);
  EXPECT_EQ(q.pop(), 2);
  EXPECT_EQ(q.pop(), 3);
  EXPECT_EQ(q.pop(), 4);
  EXPECT_EQ(q.pop(), std::nullopt);
}

TEST(BoundedQueue, DrainMovesEverythingOut) {
  BoundedQueue<int> q("q", 10);
  q.push(1);
  q.push(2);
  std::vector<int> out{0};
  EXPECT_EQ(q.drain(out), 2u);
  EXPECT_EQ(out, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(q.size(), 0u);
}

TEST(BoundedQueue, LockstepCommitOrdersWritesByTaskThenSequence) {
  BoundedQueue<int> q("q", 10);
  WriterContext& w = currentWriter();
  w.lockstep = true;
  w.task_index = 3;
  w.sequence = 0;
  q.push(30);
  q.push(31);
  w.task_index = 1;
  w.sequence = 0;
  q.push(10);
  w.lockstep = false;
  w.task_index = -1;
  EXPECT_EQ(q.size(), 0u);
  q.commit();
  std::vector<int> out;
  q.drain(out);
  EXPECT_EQ(out, (std::vector<int>{10, 30, 31}));
}

TEST(BoundedQueue, CapacityIsAtLeastOne) {
  BoundedQueue<int> q("q", 0);
  q.push(1);
  q.push(2);
  EXPECT_EQ(q.capacity(), 1u);
  EXPECT_EQ(q.pop(), 2);
  EXPECT_EQ(q.drops(), 1u);
}

}  // namespace
}  // namespace vantage::sched
