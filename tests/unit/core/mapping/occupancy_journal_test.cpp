// Tests of the occupancy map's change journal and its chunked storage.
#include "core/mapping/occupancy_journal.h"

#include <gtest/gtest.h>

#include <vector>

namespace vantage::mapping {
namespace {

std::vector<std::pair<std::uint64_t, std::uint16_t>> since(const OccupancyJournal& j,
                                                           std::uint64_t v, bool* ok = nullptr) {
  std::vector<std::pair<std::uint64_t, std::uint16_t>> out;
  const bool r =
      j.forEachSince(v, [&](std::uint64_t b, std::uint16_t e) { out.emplace_back(b, e); });
  if (ok) *ok = r;
  return out;
}

TEST(ChunkedLog, AppendsAcrossChunksAndDropsWholeChunks) {
  ChunkedLog<int> log(4);
  for (int i = 0; i < 10; ++i) log.push(i);
  EXPECT_EQ(log.end(), 10u);
  EXPECT_EQ(log[9], 9);
  log.dropBefore(9);  // chunks [0, 4) and [4, 8) lie wholly below 9
  EXPECT_EQ(log.begin(), 8u);
  EXPECT_EQ(log[8], 8);
  log.push(10);
  EXPECT_EQ(log[10], 10);
}

TEST(ChunkedLog, SharedCopySeesItsElementsWhileTheOwnerAppendsAndRecycles) {
  ChunkedLog<int> log(4);
  for (int i = 0; i < 6; ++i) log.push(i);
  const ChunkedLog<int> snap = log.shared();
  for (int i = 6; i < 40; ++i) {
    log.push(i);
    log.dropBefore(log.end() - 4);  // recycles unshared chunks, never the snapshot's
  }
  ASSERT_EQ(snap.end(), 6u);
  for (std::uint64_t i = 0; i < 6; ++i) EXPECT_EQ(snap[i], static_cast<int>(i));
  EXPECT_EQ(log[39], 39);
}

TEST(ChunkedLog, DetachedCopyDoesNotWriteIntoTheOriginal) {
  ChunkedLog<int> log(4);
  for (int i = 0; i < 6; ++i) log.push(i);
  ChunkedLog<int> copy = log;
  copy.detachTail();
  copy.push(100);
  log.push(6);
  EXPECT_EQ(copy[6], 100);
  EXPECT_EQ(log[6], 6);
  EXPECT_EQ(copy[5], 5);
}

TEST(OccupancyJournal, EncodesLocalIndexAndStates) {
  int local;
  unsigned before, after;
  OccupancyJournal::decode(OccupancyJournal::encode(511, 2, 1), local, before, after);
  EXPECT_EQ(local, 511);
  EXPECT_EQ(before, 2u);
  EXPECT_EQ(after, 1u);
}

TEST(OccupancyJournal, ReturnsTheChangesNewerThanAVersionInOrder) {
  OccupancyJournal j;
  j.beginGroup(7, 1);
  j.add(1);
  j.add(2);
  j.beginGroup(8, 1);
  j.add(3);
  j.beginGroup(7, 3);
  j.add(4);
  EXPECT_EQ(since(j, 0).size(), 4u);
  const auto after1 = since(j, 1);
  ASSERT_EQ(after1.size(), 1u);
  EXPECT_EQ(after1[0], (std::pair<std::uint64_t, std::uint16_t>{7, 4}));
  EXPECT_EQ(since(j, 2), after1);
  EXPECT_TRUE(since(j, 3).empty());
  EXPECT_EQ(j.entriesSince(0), 4u);
}

TEST(OccupancyJournal, TrimsOldChangesAndRaisesItsFloor) {
  OccupancyJournal j(1024);
  for (std::uint64_t v = 1; v <= 40; ++v) {
    j.beginGroup(v, v);
    for (int i = 0; i < 100; ++i) j.add(static_cast<std::uint16_t>(i));
    j.trim();
  }
  EXPECT_GT(j.floorVersion(), 10u);
  bool ok = true;
  since(j, 0, &ok);
  EXPECT_FALSE(ok);
  const auto kept = since(j, j.floorVersion(), &ok);
  EXPECT_TRUE(ok);
  EXPECT_EQ(kept.size(), 100u * (40 - j.floorVersion()));
  EXPECT_GE(kept.size() + 100, 1024u);  // at least about `capacity` changes stay
  EXPECT_EQ(kept.front().first, j.floorVersion() + 1);
}

}  // namespace
}  // namespace vantage::mapping
