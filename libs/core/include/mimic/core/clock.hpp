#pragma once
// Clocks. Message stamps are CLOCK_REALTIME ns (comparable across hosts once their offset is
// known); durations and deadlines use the monotonic clock.
#include <chrono>
#include <cstdint>
#include <ctime>

namespace mimic {

inline int64_t wall_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

inline int64_t mono_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

}  // namespace mimic
