// The scheduler's time unit: integer nanoseconds on its clock (the same int64 representation as
// core's vantage::TimeNs, declared here so that the scheduler depends on nothing of ours).
#pragma once

#include <cstdint>

namespace vantage::sched {

using TimeNs = std::int64_t;
using DurationNs = std::int64_t;
constexpr TimeNs kSecond = 1'000'000'000;
constexpr TimeNs kMillisecond = 1'000'000;
constexpr TimeNs kMicrosecond = 1'000;

}  // namespace vantage::sched
