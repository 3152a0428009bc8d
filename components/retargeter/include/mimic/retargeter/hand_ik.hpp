#pragma once
// Cartesian hand targets (seed 003, method 3): the robot hand moves by the operator's hand
// displacement since tracking started, expressed in the operator's torso frame and scaled; its
// orientation follows the palm frame's rotation since then. Targets are solved to joints by
// orocos-kdl on the profile's chain (Newton-Raphson with joint limits, ChainIkSolverPos_NR_JL),
// seeded with the current joints; chains with fewer than 6 joints are solved for position first
// (orientation weighted in by a damped least-squares pass, ChainIkSolverPos_LMA, then clipped).
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <vector>

#include "mimic/robot_model/profile.hpp"

namespace mimic::retargeter {

struct IkResult {
  std::vector<double> q;  // chain joints, within limits
  double position_error_m = 0;
  double orientation_error_rad = 0;
  bool converged = false;
  int iterations = 0;
};

class ChainIk {
 public:
  ChainIk(const robot_model::RobotProfile& profile, const std::string& chain);
  ~ChainIk();
  ChainIk(ChainIk&&) noexcept;
  // Tip pose of the chain for joint values q (chain order), in the chain's base frame.
  Eigen::Isometry3d forward(const std::vector<double>& q) const;
  // Solves for a tip pose from the seed q0 (chain order). use_orientation=false: position only.
  IkResult solve(const Eigen::Isometry3d& target, const std::vector<double>& q0,
                 bool use_orientation) const;
  const std::vector<size_t>& joints() const;  // profile index of each chain joint
  size_t size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Seed 003 method 3 for one hand.
class HandFollower {
 public:
  // Starts tracking: operator hand pose (torso frame) and robot hand pose (chain base frame) now.
  void start(const Eigen::Isometry3d& operator_hand, const Eigen::Isometry3d& robot_hand);
  bool tracking() const { return tracking_; }
  void stop() { tracking_ = false; }
  // The robot hand target for the operator's hand pose now.
  Eigen::Isometry3d target(const Eigen::Isometry3d& operator_hand, double position_scale,
                           bool orientation) const;

 private:
  bool tracking_ = false;
  Eigen::Isometry3d op0_ = Eigen::Isometry3d::Identity(), robot0_ = Eigen::Isometry3d::Identity();
};

}  // namespace mimic::retargeter
