#pragma once
// A small hand-made model for the io / mlp / predictor tests.
#include "mimic/learning/model.hpp"

namespace mimic::learning::test {

// 2 inputs, window w, h hidden units, weights 0.1 * (k + 1) * (-1)^k.
inline JointModel small_joint(std::string joint = "a", uint32_t window = 1, uint32_t hidden = 3,
                              std::vector<std::string> inputs = {"x", "y"}) {
  JointModel m;
  m.joint = std::move(joint);
  m.inputs = std::move(inputs);
  m.window = window;
  m.stride = 1;
  m.hidden = hidden;
  m.normalisation.input_mean.assign(m.inputs.size(), 0.5);
  m.normalisation.input_scale.assign(m.inputs.size(), 2.0);
  m.normalisation.output_lower = -1.0;
  m.normalisation.output_upper = 2.0;
  m.weights.resize(weight_count(m.input_size(), hidden));
  for (size_t k = 0; k < m.weights.size(); ++k)
    m.weights[k] = 0.1 * static_cast<double>(k + 1) * (k % 2 ? -1.0 : 1.0);
  m.trainer = "pso";
  m.report.train_error_pct = 1.5;
  m.report.heldout_error_pct = 2.5;
  m.report.seconds = 0.25;
  m.report.evaluations = 2550;
  m.seed = 42;
  return m;
}

}  // namespace mimic::learning::test
