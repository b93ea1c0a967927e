#include "scheduler/perf.h"

#include <algorithm>
#include <bit>
#include <cstdio>

namespace vantage::sched {

int DurationHistogram::bucketOf(DurationNs d) {
  if (d < kSub) return static_cast<int>(std::max<DurationNs>(d, 0));
  const auto u = static_cast<std::uint64_t>(d);
  const int msb = 63 - std::countl_zero(u);  // ≥ 4
  const int shift = msb - 4;                 // keep 4 bits below the leading one
  const int sub = static_cast<int>((u >> shift) & (kSub - 1));
  const int b = (shift + 1) * kSub + sub;
  return std::min(b, kSub * kOctaves - 1);
}

DurationNs DurationHistogram::upperEdge(int bucket) {
  if (bucket < kSub) return bucket;
  const int shift = bucket / kSub - 1;
  const int sub = bucket % kSub;
  const std::uint64_t lo = (static_cast<std::uint64_t>(kSub + sub)) << shift;
  return static_cast<DurationNs>(lo + (1ull << shift) - 1);
}

void DurationHistogram::add(DurationNs d) {
  d = std::max<DurationNs>(d, 0);
  ++buckets_[bucketOf(d)];
  ++count_;
  sum_ += d;
  max_ = std::max(max_, d);
}

DurationNs DurationHistogram::quantile(double q) const {
  if (count_ == 0) return 0;
  const auto target = static_cast<std::uint64_t>(std::max(1.0, q * static_cast<double>(count_)));
  std::uint64_t acc = 0;
  for (int b = 0; b < kSub * kOctaves; ++b) {
    acc += buckets_[b];
    if (acc >= target) return std::min(upperEdge(b), max_);
  }
  return max_;
}

nlohmann::json TaskPerf::toJson() const {
  auto ms = [](DurationNs d) { return static_cast<double>(d) * 1e-6; };
  return {{"thread", thread},
          {"rate_hz", rate_hz},
          {"budget_ms", ms(budget_ns)},
          {"runs", runs},
          {"overruns", overruns},
          {"slips", slips},
          {"skipped", skipped},
          {"p50_ms", ms(exec.quantile(0.50))},
          {"p99_ms", ms(exec.quantile(0.99))},
          {"max_ms", ms(exec.max())},
          {"mean_ms", exec.meanNs() * 1e-6}};
}

nlohmann::json perfToJson(const std::vector<TaskPerf>& perf) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& p : perf) j[p.name] = p.toJson();
  return j;
}

std::string formatPerfTable(const std::vector<TaskPerf>& perf) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-12s %-10s %8s %8s %8s %6s %9s %9s %9s %9s\n", "task",
                "thread", "rate_hz", "runs", "overruns", "slips", "budget_ms", "p50_ms", "p99_ms",
                "max_ms");
  out += line;
  for (const auto& p : perf) {
    std::snprintf(line, sizeof line,
                  "%-12s %-10s %8.1f %8llu %8llu %6llu %9.3f %9.3f %9.3f %9.3f\n", p.name.c_str(),
                  p.thread.c_str(), p.rate_hz, static_cast<unsigned long long>(p.runs),
                  static_cast<unsigned long long>(p.overruns),
                  static_cast<unsigned long long>(p.slips), p.budget_ns * 1e-6,
                  p.exec.quantile(0.5) * 1e-6, p.exec.quantile(0.99) * 1e-6, p.exec.max() * 1e-6);
    out += line;
  }
  return out;
}

}  // namespace vantage::sched
