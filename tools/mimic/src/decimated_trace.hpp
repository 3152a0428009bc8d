#pragma once
// A plot trace of fixed size for runs of any length (`mimic monitor`'s PNG): min/max decimation
// that keeps the shape of the whole run.
//
// Samples go, in arrival order, into bins of `stride` samples; a bin keeps its smallest and its
// largest finite sample and its first non-finite one (plotted as a break in the line). When
// max_bins bins are full, neighbouring pairs merge (min of the mins, max of the maxes) and the
// stride doubles, so every bin always covers the same number of samples. points() returns the
// first sample, each bin's kept samples in arrival order, and the last sample:
//   - at most max_points points, whatever the number of samples;
//   - the first and the last sample, and the global smallest and largest finite value, are kept;
//   - a non-finite sample within a bin shows as one NaN point (Plot breaks the line there).
// Memory: max_bins (= (max_points - 2) / 3, even) bins of 88 bytes, reserved on the first sample.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace mimic::cli {

class DecimatedTrace {
 public:
  explicit DecimatedTrace(size_t max_points = 4096)
      : max_bins_(std::max<size_t>(2, ((std::max<size_t>(max_points, 8) - 2) / 3) & ~size_t{1})) {}

  void add(double t, double v) {
    const Pt p{t, v, n_++};
    if (p.seq == 0) {
      first_ = p;
      bins_.reserve(max_bins_);
    }
    last_ = p;
    absorb(pending_, p);
    if (pending_.n < stride_) return;
    bins_.push_back(pending_);
    pending_ = Bin{};
    if (bins_.size() < max_bins_) return;
    for (size_t i = 0; i < bins_.size() / 2; ++i) bins_[i] = merge(bins_[2 * i], bins_[2 * i + 1]);
    bins_.resize(bins_.size() / 2);
    stride_ *= 2;
  }

  // times, values of the kept points in arrival order.
  std::pair<std::vector<double>, std::vector<double>> points() const {
    std::pair<std::vector<double>, std::vector<double>> out;
    if (n_ == 0) return out;
    uint64_t last_seq = 0;
    auto put = [&](const Pt& p) {
      if (!out.first.empty() && p.seq == last_seq) return;
      out.first.push_back(p.t);
      out.second.push_back(p.v);
      last_seq = p.seq;
    };
    auto put_bin = [&](const Bin& b) {
      Pt kept[3];
      int k = 0;
      if (b.finite) {
        kept[k++] = b.lo;
        if (b.hi.seq != b.lo.seq) kept[k++] = b.hi;
      }
      if (b.has_bad) kept[k++] = Pt{b.bad.t, NAN, b.bad.seq};
      std::sort(kept, kept + k, [](const Pt& a, const Pt& c) { return a.seq < c.seq; });
      for (int i = 0; i < k; ++i) put(kept[i]);
    };
    put(first_);
    for (const auto& b : bins_) put_bin(b);
    if (pending_.n > 0) put_bin(pending_);
    put(last_);
    return out;
  }

  uint64_t samples() const { return n_; }
  uint64_t stride() const { return stride_; }
  size_t max_bins() const { return max_bins_; }

 private:
  struct Pt {
    double t = 0, v = 0;
    uint64_t seq = 0;
  };
  struct Bin {
    Pt lo, hi, bad;  // smallest and largest finite sample, first non-finite one
    bool finite = false, has_bad = false;
    uint64_t n = 0;
  };
  static void absorb(Bin& b, const Pt& p) {
    ++b.n;
    if (!std::isfinite(p.v)) {
      if (!b.has_bad) b.bad = p;
      b.has_bad = true;
      return;
    }
    if (!b.finite || p.v < b.lo.v) b.lo = p;
    if (!b.finite || p.v > b.hi.v) b.hi = p;
    b.finite = true;
  }
  static Bin merge(const Bin& a, const Bin& b) {
    Bin m;
    m.n = a.n + b.n;
    m.finite = a.finite || b.finite;
    m.lo = !b.finite || (a.finite && a.lo.v <= b.lo.v) ? a.lo : b.lo;
    m.hi = !b.finite || (a.finite && a.hi.v >= b.hi.v) ? a.hi : b.hi;
    m.has_bad = a.has_bad || b.has_bad;
    m.bad = a.has_bad ? a.bad : b.bad;
    return m;
  }

  size_t max_bins_;
  std::vector<Bin> bins_;
  Bin pending_;
  uint64_t stride_ = 1, n_ = 0;
  Pt first_, last_;
};

}  // namespace mimic::cli
