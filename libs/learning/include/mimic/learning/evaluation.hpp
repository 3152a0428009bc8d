#pragma once
// Evaluation as seed 000 reports it: per joint, the mean absolute error as a percentage of the
// joint's range (mean |model - robot| / (upper - lower) * 100), on the training motions and on
// held-out motions. The model is run exactly as at run time (WindowedPredictor, reset at the
// start of every motion).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/learning/dataset.hpp"
#include "mimic/learning/model.hpp"

namespace mimic::learning {

struct JointErrors {
  size_t samples = 0;
  double mean_error_pct = 0.0;  // mean |error| / range * 100
  double max_error_pct = 0.0;
  double rmse_rad = 0.0;
};

// Data vs model over time, the motions back to back (for plots).
struct JointTrace {
  std::vector<double> time_s;     // continuous over the motions
  std::vector<double> data_rad;   // the robot joint in the dataset
  std::vector<double> model_rad;  // the model output
  std::vector<double> motion_start_s;
  std::vector<std::string> motion_labels;  // "name#repetition"
};

// Errors: the dataset lacks the joint or one of its inputs; a dataset without samples.
// Samples whose inputs are not finite are skipped (not counted).
Expected<JointErrors> evaluate(const JointModel& model, const Dataset& dataset,
                               JointTrace* trace = nullptr);

struct ReportRow {
  std::string joint;
  std::string trainer;
  double range_rad = 0.0;
  size_t inputs = 0;  // net inputs (inputs x window)
  size_t train_samples = 0;
  size_t heldout_samples = 0;
  double train_error_pct = 0.0;
  std::optional<double> heldout_error_pct;
  std::optional<double> heldout_max_error_pct;
  double seconds = 0.0;
  uint64_t evaluations = 0;
  bool selected = false;  // this trainer's network is the one in the saved model
};

struct TrainerSummary {
  std::string trainer;
  double mean_train_error_pct = 0.0;
  std::optional<double> mean_heldout_error_pct;  // seed 000 reports 5.55 % over all motors
  double seconds = 0.0;                          // sum over its joints (CPU time, not wall)
};

struct Report {
  std::string robot;
  size_t train_motions = 0, heldout_motions = 0;
  size_t train_samples = 0, heldout_samples = 0;
  std::vector<std::string> heldout;  // "name#repetition" of every held-out motion
  uint32_t hidden = 0, window = 1, stride = 1;
  std::vector<ReportRow> rows;  // joint-major, trainers in config order
  std::vector<TrainerSummary> summary;
  double wall_seconds = 0.0;  // all training
  std::string kernel_isa;
};

std::string to_json(const Report& report);   // a JSON object (keys as the struct fields)
std::string to_table(const Report& report);  // a fixed-width text table plus the summary

}  // namespace mimic::learning
