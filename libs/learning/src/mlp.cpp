#include "mimic/learning/mlp.hpp"

#include <algorithm>
#include <cmath>

#include "activation.hpp"

namespace mimic::learning {

Expected<Mlp> Mlp::create(const JointModel& m) {
  if (auto r = validate(m); !r) return tl::unexpected(r.error());
  Mlp p;
  p.n_inputs_ = m.inputs.size();
  p.d_ = m.input_size();
  p.h_ = m.hidden;
  const auto& w = m.weights;
  p.w1t_.resize(p.h_ * p.d_);  // transposed: input-major
  for (size_t h = 0; h < p.h_; ++h)
    for (size_t k = 0; k < p.d_; ++k) p.w1t_[k * p.h_ + h] = w[h * p.d_ + k];
  const auto b1 = w.begin() + static_cast<std::ptrdiff_t>(p.h_ * p.d_);
  p.b1_.assign(b1, b1 + static_cast<std::ptrdiff_t>(p.h_));
  p.w2_.assign(b1 + static_cast<std::ptrdiff_t>(p.h_), b1 + static_cast<std::ptrdiff_t>(2 * p.h_));
  p.b2_ = w.back();
  p.mean_.resize(p.d_);
  p.inv_scale_.resize(p.d_);
  for (size_t k = 0; k < p.d_; ++k) {
    p.mean_[k] = m.normalisation.input_mean[k % p.n_inputs_];
    p.inv_scale_[k] = 1.0 / m.normalisation.input_scale[k % p.n_inputs_];
  }
  p.lower_ = m.normalisation.output_lower;
  p.upper_ = m.normalisation.output_upper;
  return p;
}

namespace {

// The forward pass with x86 ISA clones (AVX2 / baseline, chosen at load time by the dynamic
// linker): the loops auto-vectorise 4 doubles wide on AVX2. Input-major accumulation: for each
// input, add its column of W1 into all hidden sums; the inner loops run over hidden units with
// no reduction, so they vectorise.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
double
forward(const double* x, size_t d, size_t hidden, const double* w1t, const double* b1,
        const double* w2, double b2, const double* mean, const double* inv_scale,
        double* z) noexcept {
  std::copy_n(b1, hidden, z);
  const double* col = w1t;
  for (size_t k = 0; k < d; ++k, col += hidden) {
    const double xn = (x[k] - mean[k]) * inv_scale[k];
    for (size_t h = 0; h < hidden; ++h) z[h] += col[h] * xn;
  }
  double y = b2;
  for (size_t h = 0; h < hidden; ++h) y += w2[h] * detail::tanh_activation(z[h]);
  return y;
}

}  // namespace

double Mlp::predict_normalised(std::span<const double> x) const noexcept {
  constexpr size_t kStack = 512;
  if (h_ <= kStack) {
    double z[kStack];
    return forward(x.data(), d_, h_, w1t_.data(), b1_.data(), w2_.data(), b2_, mean_.data(),
                   inv_scale_.data(), z);
  }
  double y = b2_;  // very wide nets: no scratch, one hidden unit at a time
  for (size_t h = 0; h < h_; ++h) {
    double z = b1_[h];
    for (size_t k = 0; k < d_; ++k) z += w1t_[k * h_ + h] * ((x[k] - mean_[k]) * inv_scale_[k]);
    y += w2_[h] * detail::tanh_activation(z);
  }
  return y;
}

double Mlp::predict(std::span<const double> x) const noexcept {
  return std::clamp(to_radians(predict_normalised(x)), lower_, upper_);
}

double Mlp::to_radians(double y_n) const noexcept {
  return lower_ + (y_n + 1.0) * 0.5 * (upper_ - lower_);
}

double Mlp::to_normalised(double rad) const noexcept {
  return 2.0 * (rad - lower_) / (upper_ - lower_) - 1.0;
}

}  // namespace mimic::learning
