#pragma once
// The learned mapping (seed 000): a calibrated model file (libs/learning) behind the
// retargeter's LearnedJoints interface.
#include <memory>
#include <string>

#include "mimic/core/expected.hpp"
#include "mimic/retargeter/retargeter.hpp"

namespace mimic::retargeter {
// Loads a model file made by `mimic calibrate` / `mimic_train` for robot `robot`.
Expected<std::unique_ptr<LearnedJoints>> load_learned(const std::string& model_file,
                                                      const std::string& robot);
}  // namespace mimic::retargeter
