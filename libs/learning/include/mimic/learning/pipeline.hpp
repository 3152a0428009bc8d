#pragma once
// The whole learned-calibration step (seed 000 sections 4.3, 5): split the merged dataset by
// motion, train every joint with every configured trainer, evaluate on the training and the
// held-out motions, keep per joint the network with the lowest TRAINING error (the held-out set
// never chooses), and plot data vs model per joint. Used by `mimic_train` and `mimic calibrate`.
#include <filesystem>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/learning/dataset.hpp"
#include "mimic/learning/evaluation.hpp"
#include "mimic/learning/model.hpp"
#include "mimic/learning/training.hpp"

namespace mimic::learning {

struct TrainResult {
  Model model;                     // the selected network per joint (reports filled)
  std::vector<Model> per_trainer;  // every trained model, config.trainers order
  Report report;
  Split split;  // the data it was trained / evaluated on
};

Expected<TrainResult> train_and_evaluate(const Dataset& dataset, const HeldoutSpec& heldout,
                                         const TrainConfig& config,
                                         const ProgressFn& progress = {});

// One PNG per joint, `<dir>/<joint>.png` (dir is created): the robot joint in the held-out
// motions (the training motions when none are held out) and each trainer's model output over
// time, joint limits dashed, motion boundaries dotted; like seed 000's figures 5-8.
// Returns the files written.
Expected<std::vector<std::filesystem::path>> write_joint_plots(const TrainResult& result,
                                                               const std::filesystem::path& dir);

}  // namespace mimic::learning
