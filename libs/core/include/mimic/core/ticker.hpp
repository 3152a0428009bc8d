#pragma once
// The two ways a loop waits on a deadline (docs/architecture.md, "Loops"): sleep_until_mono_ns
// sleeps to an absolute monotonic time (replay and play: "send this sample at its time"), and
// Ticker paces a fixed-rate loop on absolute deadlines spaced by its period (gateways, the robot
// adapter, the simulated operator). A loop that also waits for data uses Wakeup::wait_until
// (wakeup.hpp) with the ticker's next deadline.
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>

#include "mimic/core/clock.hpp"

namespace mimic {

// Sleeps until the monotonic time deadline_ns (returns at once if it has passed).
inline void sleep_until_mono_ns(int64_t deadline_ns) {
  const timespec ts{static_cast<time_t>(deadline_ns / 1'000'000'000),
                    static_cast<long>(deadline_ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// Absolute deadlines spaced by period_ns. After an overrun of more than a whole period the
// schedule restarts from now (no burst of catch-up cycles) and overruns() counts it: a node
// reports it in its health (counter "loop_overruns").
class Ticker {
 public:
  Ticker() = default;
  explicit Ticker(int64_t period_ns) : period_ns_(period_ns) {}
  // The first cycle is due at first_ns (default: now).
  void start(int64_t first_ns = mono_now_ns()) { next_ns_ = first_ns; }
  // Waits for the next deadline, at most max_wait_ns (so that a stop request is seen); true when
  // the deadline was reached: run a cycle.
  bool wait(int64_t max_wait_ns = 100'000'000) {
    const int64_t now = mono_now_ns();
    if (next_ns_ > now) sleep_until_mono_ns(std::min(next_ns_, now + max_wait_ns));
    const int64_t woke = mono_now_ns();
    if (woke < next_ns_) return false;
    next_ns_ += period_ns_;
    if (woke > next_ns_) {  // more than a whole period late
      ++overruns_;
      next_ns_ = woke + period_ns_;
    }
    return true;
  }
  // The deadline of the next cycle (monotonic ns).
  int64_t next_ns() const { return next_ns_; }
  int64_t period_ns() const { return period_ns_; }
  uint64_t overruns() const { return overruns_; }

 private:
  int64_t period_ns_ = 10'000'000;
  int64_t next_ns_ = 0;
  uint64_t overruns_ = 0;
};

}  // namespace mimic
