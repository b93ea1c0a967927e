#include "scheduler/perf.h"

#include <gtest/gtest.h>

namespace vantage::sched {
namespace {

TEST(DurationHistogram, QuantilesAreWithinBucketResolution) {
  DurationHistogram h;
  for (int i = 1; i <= 1000; ++i) h.add(i * kMicrosecond);
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_EQ(h.max(), 1000 * kMicrosecond);
  EXPECT_NEAR(static_cast<double>(h.quantile(0.5)), 500e3, 500e3 * 0.07);
  EXPECT_NEAR(static_cast<double>(h.quantile(0.99)), 990e3, 990e3 * 0.07);
  EXPECT_EQ(h.quantile(1.0), 1000 * kMicrosecond);
  EXPECT_NEAR(h.meanNs(), 500.5e3, 1.0);
}

TEST(DurationHistogram, SmallValuesAreExact) {
  DurationHistogram h;
  h.add(3);
  h.add(7);
  EXPECT_EQ(h.quantile(0.5), 3);
  EXPECT_EQ(h.quantile(1.0), 7);
}

TEST(DurationHistogram, EmptyReportsZero) {
  DurationHistogram h;
  EXPECT_EQ(h.quantile(0.99), 0);
  EXPECT_EQ(h.meanNs(), 0.0);
}

TEST(TaskPerf, ExportsCountersAsJson) {
  TaskPerf p;
  p.name = "mapping";
  p.thread = "mapping";
  p.rate_hz = 10;
  p.budget_ns = 60 * kMillisecond;
  p.runs = 3;
  p.overruns = 1;
  p.slips = 2;
  p.exec.add(10 * kMillisecond);
  const auto j = perfToJson({p});
  ASSERT_TRUE(j.contains("mapping"));
  EXPECT_EQ(j["mapping"]["runs"], 3);
  EXPECT_EQ(j["mapping"]["overruns"], 1);
  EXPECT_EQ(j["mapping"]["slips"], 2);
  EXPECT_NEAR(j["mapping"]["max_ms"].get<double>(), 10.0, 1e-9);
  EXPECT_NEAR(j["mapping"]["budget_ms"].get<double>(), 60.0, 1e-9);
  const std::string table = formatPerfTable({p});
  EXPECT_NE(table.find("mapping"), std::string::npos);
  EXPECT_NE(table.find("p99_ms"), std::string::npos);
}

}  // namespace
}  // namespace vantage::sched
