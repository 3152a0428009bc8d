#pragma once
// What `mimic monitor` and `mimic latency` count the same way: the first sample of each source
// stamp (holding / periodic samples repeat the newest source stamp, only the first is latency) and
// nearest-rank percentiles. Header-only, no DDS.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace mimic::latency {

// Accepts a sample only when its source stamp is newer than every one seen before.
class FirstPerSource {
 public:
  bool accept(int64_t source_stamp_ns) {
    if (source_stamp_ns <= last_) return false;
    last_ = source_stamp_ns;
    return true;
  }
  int64_t last() const { return last_; }

 private:
  int64_t last_ = 0;
};

// Nearest-rank percentile (p in 0..100) of v; NaN when v is empty.
inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(
      v.size() - 1, static_cast<size_t>(p / 100.0 * static_cast<double>(v.size() - 1) + 0.5));
  return v[i];
}

}  // namespace mimic::latency
