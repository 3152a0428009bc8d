#pragma once
// The robot-led example movements of a calibration session (seed 000 section 4.2), read from
// robots/<id>/calibration.yaml: each motion moves a few joints from a start to an end pose and
// back, `repetitions` times, at the given duration; every other joint holds the neutral posture.
#include <map>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/robot_model/profile.hpp"

namespace mimic::cli {

struct CalibrationMotion {
  std::string name, say;
  double duration_s = 2.0;         // start -> end (and end -> start)
  std::vector<double> start, end;  // full joint vectors, profile order, within limits
};

struct CalibrationScript {
  std::string robot;
  int repetitions = 6;
  double hold_s = 0.4;
  std::map<std::string, std::vector<std::string>> learn;  // joint -> input feature patterns
  std::vector<CalibrationMotion> motions;
  // Joint vector of a motion at time t of one repetition (min-jerk start -> end -> start with
  // holds).
  std::vector<double> at(const CalibrationMotion& m, double t_s) const;
  double repetition_s(const CalibrationMotion& m) const { return 2 * m.duration_s + 2 * hold_s; }
};

Expected<CalibrationScript> load_calibration_script(const std::string& path,
                                                    const robot_model::RobotProfile& profile);

}  // namespace mimic::cli
