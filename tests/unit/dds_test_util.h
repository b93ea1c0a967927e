// Shared by the tests that talk over DDS on loopback (firmware's node and realtime I/O, the
// simulator's HIL bridge): polling until something arrives, and the clock ROS stamps use.
#pragma once

#include <time.h>

#include <chrono>
#include <thread>

#include "core/common/time.h"

namespace vantage::test {

// Polls pred() every 5 ms until it holds (true) or 10 s pass (false); discovery on loopback
// takes milliseconds.
template <class F>
bool waitFor(F pred) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// CLOCK_REALTIME in ns: ROS time, as stamps travel on the wire.
inline TimeNs realtimeNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSec + ts.tv_nsec;
}

}  // namespace vantage::test
