#pragma once
// What `mimic monitor` and `mimic latency` count the same way: the first sample of each source
// stamp (holding / periodic samples repeat the newest source stamp, only the first is latency) and
// nearest-rank percentiles (both in mimic/latency/counting.hpp); and the bounded latency histogram
// `mimic monitor` keeps per stage.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "mimic/latency/counting.hpp"

namespace mimic::cli {

// the first sample of each source stamp and the nearest-rank percentile, shared with
// `mimic latency` (mimic_latency)
using latency::FirstPerSource;
using latency::percentile;

// Log-linear (HDR-style) histogram of non-negative values with a fixed size, for runs of any
// length. A value v is quantised to q = floor(v / resolution) units. Below 2^sub_bits units the
// buckets are one unit wide; above, every octave [2^e, 2^(e+1)) is split into 2^sub_bits equal
// buckets, so a bucket is at most 1/2^sub_bits of its lower edge wide. A percentile reports the
// midpoint of the bucket holding the nearest-rank sample, clamped to [min, max], hence
//   |reported - exact| <= exact / 2^(sub_bits+1) + resolution
// (sub_bits 7: 0.39 % + one resolution step). count, min and max are exact; p 0 and p 100 return
// the exact min and max. Values above `highest` are counted (count, max exact) in an overflow
// bucket that reports as `highest` (clamped to [min, max]). NaN, +-inf and negative values are
// rejected: add() returns false, rejected() counts them, nothing else changes (-0 counts as 0).
// percentile(p): p above 100 is 100; NaN or negative p gives NaN.
// Memory: bucket_count() * 8 bytes, fixed at construction (defaults: 4 330 buckets, 35 KB).
class LogHistogram {
 public:
  // Defaults for latencies in microseconds: 1 ns resolution, up to 1000 s.
  explicit LogHistogram(double resolution = 1e-3, double highest = 1e9, int sub_bits = 7)
      : res_(resolution), inv_res_(1.0 / resolution), highest_(highest), sub_bits_(sub_bits) {
    const auto top = static_cast<uint64_t>(std::ceil(highest / resolution));
    counts_.assign(index(top) + 2, 0);  // + overflow bucket
  }

  bool add(double v) {
    if (!(v >= 0) || !std::isfinite(v)) {
      ++rejected_;
      return false;
    }
    if (v == 0) v = 0;  // -0 counts as 0
    const size_t i = v > highest_
                         ? counts_.size() - 1
                         : std::min(counts_.size() - 2, index(static_cast<uint64_t>(v * inv_res_)));
    ++counts_[i];
    ++count_;
    min_ = std::min(min_, v);
    max_ = std::max(max_, v);
    return true;
  }

  uint64_t count() const { return count_; }
  uint64_t rejected() const { return rejected_; }
  uint64_t overflow() const { return counts_.back(); }
  bool empty() const { return count_ == 0; }
  double min() const { return count_ ? min_ : NAN; }
  double max() const { return count_ ? max_ : NAN; }
  double resolution() const { return res_; }
  double highest() const { return highest_; }
  double relative_error() const { return std::ldexp(1.0, -(sub_bits_ + 1)); }
  size_t bucket_count() const { return counts_.size(); }

  // Nearest-rank percentile (p in 0..100), the same rank as percentile() above; NaN when empty.
  double percentile(double p) const {
    if (count_ == 0 || !(p >= 0)) return NAN;
    const auto rank = std::min(
        count_ - 1,
        static_cast<uint64_t>(std::min(p, 100.0) / 100.0 * static_cast<double>(count_ - 1) + 0.5));
    if (rank == 0) return min_;
    if (rank == count_ - 1) return max_;
    uint64_t seen = 0;
    for (size_t i = 0; i < counts_.size(); ++i) {
      seen += counts_[i];
      if (seen > rank) return std::clamp(midpoint(i), min_, max_);
    }
    return max_;
  }

 private:
  size_t index(uint64_t q) const {
    const uint64_t sub = uint64_t{1} << sub_bits_;
    if (q < sub) return static_cast<size_t>(q);
    const int shift = static_cast<int>(std::bit_width(q)) - 1 - sub_bits_;  // >= 0
    return static_cast<size_t>(sub + static_cast<uint64_t>(shift) * sub + ((q >> shift) - sub));
  }
  // Midpoint of bucket i in value units (the overflow bucket reports `highest`).
  double midpoint(size_t i) const {
    if (i == counts_.size() - 1) return highest_;
    const uint64_t sub = uint64_t{1} << sub_bits_;
    if (i < sub) return (static_cast<double>(i) + 0.5) * res_;
    const uint64_t shift = (i - sub) / sub, lo = (sub + (i - sub) % sub) << shift;
    return (static_cast<double>(lo) + 0.5 * static_cast<double>(uint64_t{1} << shift)) * res_;
  }

  double res_, inv_res_, highest_;
  int sub_bits_;
  std::vector<uint64_t> counts_;
  uint64_t count_ = 0, rejected_ = 0;
  double min_ = std::numeric_limits<double>::infinity(),
         max_ = -std::numeric_limits<double>::infinity();
};

}  // namespace mimic::cli
