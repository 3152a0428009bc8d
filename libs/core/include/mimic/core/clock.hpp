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

// Both clocks at one instant: a step's computation time (monotonic) and its publish stamp (wall).
// Read back to back they can still be split by a preemption (milliseconds on a loaded machine),
// which puts the stamp off the time the values were computed for and shows as a jerk in finite
// differences over stamps: a pair whose monotonic reads around the wall read are more than
// kClockPairSpreadNs apart is read again (a few times at most).
struct ClockPair {
  int64_t mono_ns = 0;
  int64_t wall_ns = 0;
};
inline constexpr int64_t kClockPairSpreadNs = 20'000;
inline ClockPair clock_pair_now() {
  ClockPair p;
  for (int attempt = 0; attempt < 4; ++attempt) {
    const int64_t before = mono_now_ns();
    p.wall_ns = wall_now_ns();
    const int64_t after = mono_now_ns();
    p.mono_ns = before + (after - before) / 2;
    if (after - before <= kClockPairSpreadNs) break;
  }
  return p;
}

// Durations: seconds (config keys, doubles) <-> nanoseconds (stamps, deadlines). seconds_to_ns
// rounds to the nearest nanosecond (0.1 s is 100'000'000 ns, not 99'999'999).
inline int64_t seconds_to_ns(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }
constexpr double ns_to_seconds(int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace mimic
