#pragma once
// Calibration datasets (seed 000 section 4.2): time series of paired operator features and robot
// joint positions, one Motion per repetition of an example movement. Plain structs; the protobuf
// file format lives in io.hpp.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"

namespace mimic::learning {

inline constexpr uint32_t kDatasetVersion = 1;

struct JointRange {
  double lower = 0.0;  // rad
  double upper = 0.0;  // rad
  double span() const { return upper - lower; }
};

struct Sample {
  int64_t stamp_ns = 0;
  std::vector<double> features;  // Dataset::feature_names order
  std::vector<double> joints;    // Dataset::joint_names order, rad
};

struct Motion {
  std::string name;         // e.g. "bicep_curl"
  uint32_t repetition = 0;  // 0, 1, ... within one name
  std::vector<Sample> samples;
};

// Which features feed one joint's network (a hint written by the calibration tool).
struct JointInputs {
  std::string joint;
  std::vector<std::string> inputs;
};

struct Dataset {
  uint32_t version = kDatasetVersion;
  std::string robot;
  std::vector<std::string> feature_names;
  std::vector<std::string> joint_names;
  std::vector<JointRange> ranges;  // one per joint name
  double rate_hz = 0.0;
  std::vector<Motion> motions;
  std::vector<JointInputs> joint_inputs;  // optional

  size_t sample_count() const;
  // Index of a name, or -1.
  int feature_index(std::string_view name) const;
  int joint_index(std::string_view name) const;
};

// Checks names (non-empty, unique), ranges (finite, lower < upper), sizes of every sample,
// finite values, increasing stamps within a motion, joint_inputs referring to known names.
Expected<void> validate(const Dataset& dataset);

// Merges datasets of one robot (seed 000 merges one dataset per motion into one): feature and
// joint names must be the same sets (their order may differ: samples are reordered to the first
// dataset's order), ranges must agree; motions are appended in order; joint_inputs are united.
Expected<Dataset> merge(std::span<const Dataset> datasets);

// Which motions to hold out for evaluation. Always whole motions (a repetition), never random
// samples: neighbouring samples of one repetition are nearly equal, a random split would measure
// interpolation, not generalisation to a new repetition.
struct HeldoutSpec {
  // Motion names ("squat": every repetition of it) or one repetition ("squat#3").
  std::vector<std::string> motions;
  // Per motion name with R >= 2 repetitions, the last round(fraction * R) repetitions (at least
  // one when fraction > 0, at most R - 1). Used only when `motions` is empty. 0 = no held-out set.
  double repetition_fraction = 0.0;
};

struct Split {
  Dataset train;
  Dataset heldout;  // may have no motions
};
// Errors: an unknown motion name / repetition, fraction outside [0, 1), empty training set.
Expected<Split> split(const Dataset& dataset, const HeldoutSpec& spec);

}  // namespace mimic::learning
