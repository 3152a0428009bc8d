#pragma once
// Synthetic calibration datasets for the learning tests and benchmarks.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "mimic/learning/dataset.hpp"

namespace mimic::learning::test {

// Two features x, y and one joint "a" = 0.8 sin(x) + 0.3 y (range [-1.2, 1.2] rad), sampled at
// 5 Hz along smooth Lissajous-like motions: `motions` names x `reps` repetitions x `samples`,
// each repetition with its own amplitude / phase (so held-out repetitions are new data).
inline Dataset function_dataset(int motions = 3, int reps = 5, int samples = 80) {
  Dataset d;
  d.robot = "test_bot";
  d.feature_names = {"x", "y"};
  d.joint_names = {"a"};
  d.ranges = {{-1.2, 1.2}};
  d.rate_hz = 5.0;
  for (int m = 0; m < motions; ++m) {
    for (int r = 0; r < reps; ++r) {
      Motion mo{"motion" + std::to_string(m), static_cast<uint32_t>(r), {}};
      const double ax = 1.45 - 0.05 * r, ay = 0.95 - 0.04 * ((r + m) % 3);
      const double fx = 1.0 + m, fy = 1.5 + 0.5 * m, ph = 0.3 * r + m;
      for (int s = 0; s < samples; ++s) {
        const double u = 2.0 * M_PI * s / samples;
        const double x = ax * std::sin(fx * u + ph);
        const double y = ay * std::sin(fy * u + 0.7 * ph);
        mo.samples.push_back({int64_t{200'000'000} * s, {x, y}, {0.8 * std::sin(x) + 0.3 * y}});
      }
      d.motions.push_back(std::move(mo));
    }
  }
  return d;
}

// A robot-sized dataset: `joints` joints, each driven by its own 3 features ("j<k>.x/y/z",
// as the relative rotation of one segment pair), 5 Hz, `motions` x `reps` repetitions of
// `samples` samples (defaults: 10 x 5 x 60 = 3000 samples = 10 minutes, seed 000's size).
// joint_inputs tells each joint its 3 features. Joint k = a smooth nonlinear map of its inputs,
// inside its range.
inline Dataset robot_dataset(int joints = 16, int motions = 10, int reps = 5, int samples = 60) {
  Dataset d;
  d.robot = "synthetic16";
  d.rate_hz = 5.0;
  for (int j = 0; j < joints; ++j) {
    const std::string base = "j" + std::to_string(j);
    d.joint_names.push_back("Joint" + std::to_string(j));
    d.ranges.push_back({-1.0 - 0.05 * j, 1.0 + 0.03 * j});
    JointInputs ji{d.joint_names.back(), {}};
    for (const char* ax : {".x", ".y", ".z"}) {
      d.feature_names.push_back(base + ax);
      ji.inputs.push_back(base + ax);
    }
    d.joint_inputs.push_back(ji);
  }
  for (int m = 0; m < motions; ++m)
    for (int r = 0; r < reps; ++r) {
      Motion mo{"motion" + std::to_string(m), static_cast<uint32_t>(r), {}};
      for (int s = 0; s < samples; ++s) {
        Sample smp;
        smp.stamp_ns = int64_t{200'000'000} * s;
        const double u = 2.0 * M_PI * s / samples;
        for (int j = 0; j < joints; ++j) {
          const double ph = 0.4 * j + 0.9 * m + 0.2 * r;
          const double x = 1.2 * std::sin((1 + (m + j) % 3) * u + ph);
          const double y = 0.9 * std::sin((1 + (m + 2 * j) % 2) * u + 1.3 * ph);
          const double z = 0.6 * std::cos(u + 0.5 * ph);
          smp.features.insert(smp.features.end(), {x, y, z});
          const auto& rg = d.ranges[static_cast<size_t>(j)];
          const double v = 0.7 * std::sin(x) + 0.25 * y * z + 0.2 * std::tanh(2.0 * y);
          smp.joints.push_back(std::clamp(v, rg.lower, rg.upper));
        }
        mo.samples.push_back(std::move(smp));
      }
      d.motions.push_back(std::move(mo));
    }
  return d;
}

}  // namespace mimic::learning::test
