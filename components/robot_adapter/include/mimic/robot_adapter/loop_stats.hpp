#pragma once
// Control-loop timing: an absolute-deadline 100 Hz ticker and period / jitter statistics.
#include <time.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "mimic/core/clock.hpp"

namespace mimic::robot_adapter {

// Sleeps until absolute monotonic deadlines spaced by period_ns; after an overrun of more than one
// period it restarts the schedule from now (no burst of catch-up cycles).
class Ticker {
 public:
  explicit Ticker(int64_t period_ns) : period_ns_(period_ns) {}
  void start() { next_ns_ = mono_now_ns() + period_ns_; }
  // Waits at most max_wait_ns; true when the deadline was reached (run a cycle).
  bool wait(int64_t max_wait_ns = 100'000'000) {
    const int64_t now = mono_now_ns();
    const int64_t target = std::min(next_ns_, now + max_wait_ns);
    if (target > now) {
      timespec ts{static_cast<time_t>(target / 1'000'000'000),
                  static_cast<long>(target % 1'000'000'000)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
      }
    }
    if (mono_now_ns() < next_ns_) return false;
    next_ns_ += period_ns_;
    const int64_t after = mono_now_ns();
    if (after > next_ns_) {  // more than a whole period late
      ++overruns_;
      next_ns_ = after + period_ns_;
    }
    return true;
  }
  int64_t period_ns() const { return period_ns_; }
  uint64_t overruns() const { return overruns_; }

 private:
  int64_t period_ns_;
  int64_t next_ns_ = 0;
  uint64_t overruns_ = 0;
};

// Keeps the last `window` samples (e.g. loop periods in ns) and gives percentiles.
class Samples {
 public:
  explicit Samples(size_t window = 1000) : window_(window) { v_.reserve(window); }
  void add(int64_t x) {
    if (v_.size() < window_) {
      v_.push_back(x);
    } else {
      v_[pos_] = x;
      pos_ = (pos_ + 1) % window_;
    }
    ++count_;
  }
  size_t size() const { return v_.size(); }
  uint64_t count() const { return count_; }
  // q in [0, 1]; 0 when empty.
  int64_t percentile(double q) const {
    if (v_.empty()) return 0;
    std::vector<int64_t> s = v_;
    const size_t k =
        std::min(s.size() - 1, static_cast<size_t>(q * static_cast<double>(s.size() - 1) + 0.5));
    std::nth_element(s.begin(), s.begin() + static_cast<long>(k), s.end());
    return s[k];
  }
  int64_t max() const { return v_.empty() ? 0 : *std::max_element(v_.begin(), v_.end()); }
  void clear() {
    v_.clear();
    pos_ = 0;
  }

 private:
  size_t window_;
  std::vector<int64_t> v_;
  size_t pos_ = 0;
  uint64_t count_ = 0;
};

}  // namespace mimic::robot_adapter
