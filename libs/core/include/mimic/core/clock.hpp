#pragma once
// Clocks. Message stamps are CLOCK_REALTIME ns (comparable across hosts once their offset is
// known); durations and deadlines use the monotonic clock.
#include <chrono>
#include <cmath>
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

// Durations: seconds (config keys, doubles) <-> nanoseconds (stamps, deadlines). seconds_to_ns
// rounds to the nearest nanosecond (0.1 s is 100'000'000 ns, not 99'999'999).
inline int64_t seconds_to_ns(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }
constexpr double ns_to_seconds(int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace mimic
