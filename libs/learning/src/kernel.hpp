#pragma once
// The PSO fitness kernel: the loss of one weight vector over the whole training set, SIMD over
// samples (16 / 8 / 4 floats), with a rational tanh (|error| < 6e-7, see kernel.cpp).
#include <cstddef>
#include <string_view>
#include <vector>

#include "mimic/learning/trainer.hpp"

namespace mimic::learning::detail {

inline constexpr size_t kLanes = 16;  // samples are padded to a multiple of this

struct PackedProblem {
  size_t n = 0;             // real samples
  size_t npad = 0;          // n rounded up to kLanes
  size_t d = 0;             // net inputs
  std::vector<float> x;     // d x npad: input i of sample s at x[i * npad + s]
  std::vector<float> y;     // npad
  std::vector<float> mask;  // npad: 1 for a real sample, 0 for padding
};

PackedProblem pack(const Problem& problem);

// Sum over the real samples of (net(x_s) - y_s)^2. w: float weights in JointModel layout.
double sse(const PackedProblem& p, const float* w, size_t hidden) noexcept;

std::string_view isa() noexcept;

}  // namespace mimic::learning::detail
