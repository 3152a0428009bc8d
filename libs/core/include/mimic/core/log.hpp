#pragma once
// Logging: spdlog behind one header. Components log through mimic::log(); never std::cout.
#include <spdlog/spdlog.h>

#include <atomic>
#include <cstdint>

#include "mimic/core/clock.hpp"

namespace mimic {

inline spdlog::logger& log() { return *spdlog::default_logger_raw(); }

// Sets the level by name ("trace", "debug", "info", "warn", "error", "off"); false if unknown.
bool set_log_level(const std::string& level);

// Rate limiter for logging inside loops: `static RateLimit rl(1.0); if (rl.ready()) log()...`
class RateLimit {
 public:
  explicit RateLimit(double period_s) : period_ns_(seconds_to_ns(period_s)) {}
  bool ready() {
    const int64_t now = mono_now_ns();
    int64_t last = last_.load(std::memory_order_relaxed);
    if (now - last < period_ns_ && last != 0) return false;
    return last_.compare_exchange_strong(last, now);
  }

 private:
  int64_t period_ns_;
  std::atomic<int64_t> last_{0};
};

}  // namespace mimic
