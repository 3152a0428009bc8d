#pragma once
// A simulated operator for calibration runs (seed 000 section 4.2 without a person): it watches
// the robot's demonstration (robot/joint_state) and imitates it as an Xsens MVN body
// (operator/body_pose) with a different body and imperfect imitation. The model
// (docs/retargeting.md):
//   h_j(t) = g_j (q_j(t - lag) - q_rest_j) + o_j + n_j(t)
//     g_j   amplitude error: per joint, uniform in [1 - amplitude_error, 1 + amplitude_error]
//     o_j   the operator's own neutral: per joint, normal with sigma offset_deg
//     lag   reaction delay (lag_s, plus per-repetition jitter lag_jitter_s)
//     n_j   white noise, sigma noise_deg, on every sample
//   then a human skeleton whose kinematics are not the robot's: segments hang down (-z) at rest,
//   shoulders pitch about y and abduct about x, the elbow twists about the upper arm and bends
//   about y; human segment lengths; the whole body turned by heading_deg and placed at (x, y).
#include <Eigen/Geometry>
#include <array>
#include <deque>
#include <random>
#include <string>
#include <vector>

namespace mimic::sim_operator {

struct HumanParams {
  double lag_s = 0.3;
  double lag_jitter_s = 0.05;
  double amplitude_error = 0.15;
  double offset_deg = 4.0;
  double noise_deg = 1.5;
  double heading_deg = 30.0;
  double height_m = 1.75;
  uint32_t seed = 1;
};

struct SegmentOut {
  Eigen::Vector3d position;
  Eigen::Quaterniond orientation;
};

class HumanModel {
 public:
  // robot_joints: the robot's joint names (NAO names are understood; others are ignored).
  HumanModel(HumanParams p, const std::vector<std::string>& robot_joints);
  // Records the robot's joints at time t (seconds, any monotonic origin).
  void observe(double t_s, const std::vector<double>& q);
  // The 23 MVN segments (index = MVN id - 1) of the operator at time t; false before any data.
  bool pose(double t_s, std::array<SegmentOut, 23>& out);
  // Starts a new repetition: a new lag jitter.
  void new_repetition();

 private:
  double angle(const char* joint, const std::vector<double>& q);
  HumanParams p_;
  std::vector<std::string> names_;
  std::vector<double> gain_, offset_;
  std::deque<std::pair<double, std::vector<double>>> history_;
  std::mt19937 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  double lag_now_;
};

}  // namespace mimic::sim_operator
