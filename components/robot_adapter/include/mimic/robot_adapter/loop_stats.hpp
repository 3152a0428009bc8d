#pragma once
// Control-loop statistics: period / jitter percentiles (the loop itself is paced by
// mimic::Ticker, mimic/core/ticker.hpp).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace mimic::robot_adapter {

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
    const size_t k = std::min(
        s.size() - 1, static_cast<size_t>(std::lround(q * static_cast<double>(s.size() - 1))));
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
