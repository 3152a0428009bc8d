#pragma once
// Inference of one joint network: inputs -> H tanh units -> 1 linear output (normalised joint
// units, [-1, 1] = the joint range) -> radians, clipped to the joint range.
// No allocation and no exception after create().
#include <cstddef>
#include <span>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/learning/model.hpp"

namespace mimic::learning {

class Mlp {
 public:
  // Validates the model (sizes, finite weights, activation) and copies what inference needs.
  static Expected<Mlp> create(const JointModel& model);

  size_t input_size() const { return d_; }  // inputs * window
  size_t hidden() const { return h_; }
  double lower() const { return lower_; }
  double upper() const { return upper_; }

  // x: raw (unnormalised) net inputs, lag-major: x[k * inputs + i] = input i at lag k.
  // Precondition: x.size() == input_size() and all finite (WindowedPredictor checks both).
  // Returns the joint position in rad, clipped to [lower, upper].
  double predict(std::span<const double> x) const noexcept;
  // The same without clipping, in normalised output units (y_n, [-1, 1] = the joint range).
  double predict_normalised(std::span<const double> x) const noexcept;

  double to_radians(double y_n) const noexcept;  // unclipped
  double to_normalised(double rad) const noexcept;

 private:
  Mlp() = default;
  size_t d_ = 0, h_ = 0, n_inputs_ = 0;
  std::vector<double> w1t_;      // W1 transposed: d_ x h_ (input-major)
  std::vector<double> b1_, w2_;  // h_
  double b2_ = 0.0;
  std::vector<double> mean_, inv_scale_;  // d_ (expanded over lags)
  double lower_ = 0.0, upper_ = 0.0;
};

}  // namespace mimic::learning
