#include "mimic/safety_filter/moving_average.hpp"

#include <algorithm>
#include <cmath>

namespace mimic::safety_filter {

double moving_average_window_exact(double cutoff_hz, double sample_rate_hz) {
  const double r = cutoff_hz / sample_rate_hz;
  return std::sqrt(0.44294 * 0.44294 + r * r) / r;
}

int moving_average_window(double cutoff_hz, double sample_rate_hz) {
  const double n = moving_average_window_exact(cutoff_hz, sample_rate_hz);
  if (!std::isfinite(n)) return 1;
  return std::max(1, static_cast<int>(std::lround(n)));
}

MovingAverage::MovingAverage(size_t channels, int window)
    : window_(std::max(1, window)),
      buffer_(channels * static_cast<size_t>(std::max(1, window)), 0.0),
      sum_(channels, 0.0),
      head_(channels, 0),
      primed_(channels, 0),
      since_resum_(channels, 0) {}

double MovingAverage::push(size_t c, double value) {
  const size_t w = static_cast<size_t>(window_);
  double* b = &buffer_[c * w];
  if (!primed_[c]) {
    std::fill(b, b + w, value);
    sum_[c] = value * static_cast<double>(w);
    head_[c] = 0;
    primed_[c] = 1;
    since_resum_[c] = 0;
    return value;
  }
  const size_t h = static_cast<size_t>(head_[c]);
  sum_[c] += value - b[h];
  b[h] = value;
  head_[c] = static_cast<int>((h + 1) % w);
  // A running sum drifts by rounding; recompute it exactly once per window.
  if (++since_resum_[c] >= window_) {
    since_resum_[c] = 0;
    double s = 0;
    for (size_t i = 0; i < w; ++i) s += b[i];
    sum_[c] = s;
  }
  return sum_[c] / static_cast<double>(w);
}

void MovingAverage::reset(size_t c) { primed_[c] = 0; }

void MovingAverage::reset_all() { std::fill(primed_.begin(), primed_.end(), 0); }

}  // namespace mimic::safety_filter
