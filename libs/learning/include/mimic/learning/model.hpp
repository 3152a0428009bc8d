#pragma once
// A learned mapping: one small MLP per robot joint (seed 000: 20 hidden neurons; seed 004: the
// same over a window of past samples). Plain structs; the protobuf file format is in io.hpp and
// the weight layout in proto/mimic_learning.proto (JointModel.weights).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::learning {

inline constexpr uint32_t kModelVersion = 1;

struct Normalisation {
  std::vector<double> input_mean;   // per input name (shared by all window lags)
  std::vector<double> input_scale;  // per input name, > 0
  double output_lower = 0.0;        // rad: the joint range the output maps to and is clipped to
  double output_upper = 0.0;
};

struct TrainReport {
  double train_error_pct = 0.0;  // mean |error| / range * 100, training motions
  std::optional<double> heldout_error_pct;
  double seconds = 0.0;
  uint64_t evaluations = 0;
};

struct JointModel {
  std::string joint;
  std::vector<std::string> inputs;  // feature names
  uint32_t window = 1;              // samples per input (1 = current only)
  uint32_t stride = 1;              // samples between window taps
  Normalisation normalisation;
  uint32_t hidden = 20;
  std::string activation = "tanh";
  std::vector<double> weights;  // layout: see weight_count() and the .proto
  std::string trainer;          // "pso", "lm", "adam"
  TrainReport report;
  uint64_t seed = 0;

  size_t input_size() const { return inputs.size() * window; }
  // Samples of history the window spans: (window - 1) * stride + 1.
  size_t history() const { return (static_cast<size_t>(window) - 1) * stride + 1; }
};

// H * (D + 2) + 1 with D = net inputs (inputs * window), H = hidden units.
constexpr size_t weight_count(size_t net_inputs, size_t hidden) {
  return hidden * (net_inputs + 2) + 1;
}

struct Model {
  uint32_t version = kModelVersion;
  std::string robot;
  std::vector<JointModel> joints;

  const JointModel* find(std::string_view joint) const;
  // Mean of the joints' report errors (nullopt when no joint has a held-out error).
  double mean_train_error_pct() const;
  std::optional<double> mean_heldout_error_pct() const;
};

// Names non-empty and unique inputs, window/stride/hidden >= 1, activation "tanh", sizes of the
// normalisation vectors and weights, finite values, scales > 0, lower < upper.
Expected<void> validate(const JointModel& joint);
Expected<void> validate(const Model& model);  // every joint, and no joint twice

}  // namespace mimic::learning
