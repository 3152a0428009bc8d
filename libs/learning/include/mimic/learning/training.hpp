#pragma once
// Training a whole model from a dataset: one network per robot joint, joints in parallel
// (std::thread), each with its own seed, so results do not depend on the thread count.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/learning/dataset.hpp"
#include "mimic/learning/model.hpp"
#include "mimic/learning/trainer.hpp"

namespace mimic::learning {

struct JointSpec {
  std::string joint;
  // Feature names or glob patterns ("LeftShoulder.*"). Empty: the dataset's joint_inputs hint
  // for this joint, else every feature.
  std::vector<std::string> inputs;
};

struct TrainConfig {
  std::vector<Trainer> trainers{Trainer::pso};
  FitOptions fit;       // hidden units, seed, per-trainer options
  uint32_t window = 1;  // seed 004: 30
  uint32_t stride = 1;
  std::vector<JointSpec> joints;  // empty: every joint of the dataset
  unsigned threads = 0;           // 0: std::thread::hardware_concurrency()
};

// The joints and resolved input names the config trains (errors: unknown joint, a pattern that
// matches nothing, a joint listed twice).
Expected<std::vector<JointSpec>> resolve_joints(const Dataset& dataset, const TrainConfig& config);

// The normalised problem for one joint: inputs lag-major over the window (taps before a motion's
// first sample repeat that sample), normalisation from this dataset (input mean / standard
// deviation, output = the joint range).
struct JointProblem {
  Problem problem;
  Normalisation normalisation;
};
Expected<JointProblem> make_problem(const Dataset& dataset, const JointSpec& spec, uint32_t window,
                                    uint32_t stride);

// Seed of one joint's trainer: a hash of the config seed and the joint name.
uint64_t joint_seed(uint64_t seed, std::string_view joint);

struct JointProgress {
  size_t done = 0;   // networks finished so far (including this one)
  size_t total = 0;  // networks to train (joints x trainers)
  std::string joint;
  Trainer trainer = Trainer::pso;
  double train_error_pct = 0.0;
  double seconds = 0.0;
};
// Called from worker threads, one call at a time.
using ProgressFn = std::function<void(const JointProgress&)>;

// One network; fills report.train_error_pct / seconds / evaluations (not the held-out error).
Expected<JointModel> train_joint(const Dataset& train, const JointSpec& spec, Trainer trainer,
                                 const TrainConfig& config);

// Every joint for every trainer in config.trainers: one Model per trainer, in that order.
Expected<std::vector<Model>> train(const Dataset& train, const TrainConfig& config,
                                   const ProgressFn& progress = {});

}  // namespace mimic::learning
