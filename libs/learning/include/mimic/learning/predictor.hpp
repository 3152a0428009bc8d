#pragma once
// Run-time use of a learned model: call predict(features) once per sample.
//
// WindowedPredictor (one joint) keeps a ring buffer of the joint's inputs over the last
// history() = (window - 1) * stride + 1 samples. Until the buffer has filled, missing past
// samples are taken equal to the oldest sample seen (the training set is built the same way at
// the start of every motion, so the first outputs match what the network was trained on).
// ModelPredictor runs every joint of a Model on one feature vector.
// No allocation and no exception in predict()/reset().
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/learning/mlp.hpp"
#include "mimic/learning/model.hpp"

namespace mimic::learning {

class WindowedPredictor {
 public:
  // feature_names: the order of the vectors later passed to predict(); every model input must be
  // one of them (error names the missing input).
  static Expected<WindowedPredictor> create(const JointModel& model,
                                            std::span<const std::string> feature_names);

  // Pushes one sample and returns the joint position (rad, within the joint range).
  // nullopt, and nothing pushed, if features has the wrong size or one of this joint's inputs is
  // not finite.
  std::optional<double> predict(std::span<const double> features) noexcept;
  void reset() noexcept;  // forget the history (e.g. the operator stream restarted)

  const std::string& joint() const { return joint_; }
  size_t feature_count() const { return feature_count_; }
  size_t history() const { return history_; }
  const Mlp& mlp() const { return mlp_; }

 private:
  WindowedPredictor(Mlp mlp) : mlp_(std::move(mlp)) {}
  Mlp mlp_;
  std::string joint_;
  size_t feature_count_ = 0;
  std::vector<size_t> index_;  // model input i -> feature index
  size_t n_inputs_ = 0, window_ = 1, stride_ = 1, history_ = 1;
  std::vector<double> ring_;  // history_ x n_inputs_
  size_t head_ = 0;           // slot of the newest sample
  size_t count_ = 0;          // samples seen, saturates at history_
  std::vector<double> x_;     // net input scratch (window_ x n_inputs_)
};

class ModelPredictor {
 public:
  static Expected<ModelPredictor> create(const Model& model,
                                         std::span<const std::string> feature_names);

  // out.size() must be joint_count(). Writes out[j] for every joint whose inputs are valid and
  // leaves the others unchanged (hold the last value). Returns the number of joints written
  // (joint_count() when all were; 0 when features has the wrong size).
  size_t predict(std::span<const double> features, std::span<double> out) noexcept;
  void reset() noexcept;

  size_t joint_count() const { return joints_.size(); }
  const std::vector<std::string>& joint_names() const { return names_; }
  const std::string& robot() const { return robot_; }

 private:
  std::vector<WindowedPredictor> joints_;
  std::vector<std::string> names_;
  std::string robot_;
};

}  // namespace mimic::learning
