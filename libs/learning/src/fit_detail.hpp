#pragma once
// Internals shared by the trainers: RNG, initialisation, per-trainer entry points.
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "mimic/learning/trainer.hpp"

namespace mimic::learning::detail {

// xoshiro256** seeded through splitmix64: small, fast, and the same sequence on every platform
// and standard library (std::uniform_real_distribution is not).
class Rng {
 public:
  explicit Rng(uint64_t seed) {
    for (auto& s : s_) s = splitmix(seed);
  }
  uint64_t next() {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  size_t below(size_t n) { return static_cast<size_t>(uniform() * static_cast<double>(n)); }

  static uint64_t splitmix(uint64_t& x) {
    uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

// Nguyen-Widrow initialisation (MATLAB initnw's idea): hidden units' weight vectors of norm
// 0.7 H^(1/D) in random directions, biases spread over the same range, small output weights.
std::vector<double> nguyen_widrow(size_t d, size_t hidden, Rng& rng);

Expected<FitResult> fit_pso(const Problem& problem, const FitOptions& options);
Expected<FitResult> fit_lm(const Problem& problem, const FitOptions& options);
Expected<FitResult> fit_adam(const Problem& problem, const FitOptions& options);

}  // namespace mimic::learning::detail
