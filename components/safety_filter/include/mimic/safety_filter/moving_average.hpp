#pragma once
// Moving-average pre-filter of seed 004. The window N comes from eq. 1:
//   N = sqrt(0.44294^2 + (f_co/f_s)^2) / (f_co/f_s)        (N = 3 at f_s = 30 Hz, f_co = 5 Hz)
// One ring buffer per channel (joint); a channel's first sample fills its window, so the output
// starts at the first value instead of rising from zero.
#include <cstddef>
#include <vector>

namespace mimic::safety_filter {

// Eq. 1 before rounding.
double moving_average_window_exact(double cutoff_hz, double sample_rate_hz);
// Eq. 1 rounded to the nearest integer, at least 1.
int moving_average_window(double cutoff_hz, double sample_rate_hz);

class MovingAverage {
 public:
  MovingAverage() = default;
  MovingAverage(size_t channels, int window);

  // Adds a sample to a channel and returns the channel's mean over the last N samples.
  double push(size_t channel, double value);
  // Forgets a channel's history (its next sample fills the window again).
  void reset(size_t channel);
  void reset_all();
  int window() const { return window_; }
  size_t channels() const { return primed_.size(); }

 private:
  int window_ = 1;
  std::vector<double> buffer_;  // channels x window
  std::vector<double> sum_;
  std::vector<int> head_;
  std::vector<char> primed_;
  std::vector<int> since_resum_;
};

}  // namespace mimic::safety_filter
