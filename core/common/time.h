// Time in vantage: integer nanoseconds on the scheduler's clock (simulated in lockstep,
// CLOCK_MONOTONIC in realtime). No core code reads a clock; times arrive as values.
#pragma once

#include <cstdint>

namespace vantage {

using TimeNs = std::int64_t;  // ns on the scheduler clock
using DurationNs = std::int64_t;

constexpr TimeNs kNsPerSec = 1'000'000'000;
constexpr TimeNs kNsPerMs = 1'000'000;
constexpr TimeNs kNsPerUs = 1'000;

constexpr double toSec(TimeNs t) { return static_cast<double>(t) * 1e-9; }
constexpr TimeNs fromSec(double s) { return static_cast<TimeNs>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)); }

}  // namespace vantage
