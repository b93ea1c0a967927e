// Per-task performance counters: runs, overruns (ran past budget), slips (started at least one
// period late) and the distribution of execution times, kept in a bounded log-linear histogram.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scheduler/time.h"

namespace vantage::sched {

// Log-linear histogram of durations in ns: 16 sub-buckets per power of two (≤ 4.4 % error).
class DurationHistogram {
 public:
  void add(DurationNs d);
  std::uint64_t count() const { return count_; }
  DurationNs max() const { return max_; }
  double meanNs() const { return count_ ? static_cast<double>(sum_) / count_ : 0.0; }
  // Value below which a fraction q of the samples lie (upper edge of the bucket; exact max).
  DurationNs quantile(double q) const;

 private:
  static constexpr int kSub = 16;
  static constexpr int kOctaves = 48;
  static int bucketOf(DurationNs d);
  static DurationNs upperEdge(int bucket);
  std::array<std::uint64_t, kSub * kOctaves> buckets_{};
  std::uint64_t count_ = 0;
  DurationNs max_ = 0;
  __int128 sum_ = 0;
};

struct TaskPerf {
  std::string name;
  std::string thread;
  double rate_hz = 0;  // 0 for on-data tasks
  DurationNs budget_ns = 0;
  std::uint64_t runs = 0;
  std::uint64_t overruns = 0;  // execution time (measured or charged) above budget
  std::uint64_t slips = 0;     // started ≥ one period after it was due
  std::uint64_t skipped = 0;   // due times passed over entirely while late
  DurationHistogram exec;      // measured execution time (thread CPU time in lockstep)

  nlohmann::json toJson() const;
};

// A table of every task's counters, e.g. for the status line or summary.json.
std::string formatPerfTable(const std::vector<TaskPerf>& perf);
nlohmann::json perfToJson(const std::vector<TaskPerf>& perf);

}  // namespace vantage::sched
