#pragma once
// Cartesian positions of chain tips (wrists) by KDL forward kinematics on the profile's chains,
// for seed 003's jump rejection: a target that moves a tip more than the threshold (10 cm) since
// the previous target is ignored.
#include <Eigen/Core>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/jntarray.hpp>
#include <memory>
#include <string>
#include <vector>

#include "mimic/robot_model/profile.hpp"

namespace mimic::safety_filter {

class TipKinematics {
 public:
  TipKinematics() = default;
  // Uses the named chains the profile has; the others are listed in missing().
  TipKinematics(const robot_model::RobotProfile& profile, const std::vector<std::string>& chains);
  TipKinematics(TipKinematics&&) noexcept = default;
  TipKinematics& operator=(TipKinematics&&) noexcept = default;

  size_t size() const { return chains_.size(); }
  const std::string& name(size_t i) const { return chains_[i].name; }
  const std::vector<std::string>& missing() const { return missing_; }
  // Tip positions (base frame, metres) for a full joint vector in profile order. False if FK
  // failed.
  bool tips(const std::vector<double>& q, std::vector<Eigen::Vector3d>& out);

 private:
  struct Chain {
    std::string name;
    std::vector<size_t> joints;
    std::unique_ptr<KDL::Chain>
        kdl;  // the solver keeps a reference: keep the chain at a fixed address
    std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk;
    KDL::JntArray q;
  };
  std::vector<Chain> chains_;
  std::vector<std::string> missing_;
};

}  // namespace mimic::safety_filter
