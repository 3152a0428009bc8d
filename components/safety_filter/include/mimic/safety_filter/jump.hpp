#pragma once
// Jump rejection (seed 003, docs/safety.md "Jumps"): a target in which a joint moved more than its
// threshold, or a chain tip (wrist, by KDL forward kinematics on the profile's chains) more than
// the Cartesian threshold (10 cm), since the last accepted target is refused. A spike and the
// return from it cost one frame; a step that persists is held, and accepted once the new level has
// lasted jump.settle_frames more targets (each within the thresholds of the one before).
#include <Eigen/Core>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/jntarray.hpp>
#include <memory>
#include <string>
#include <vector>

#include "mimic/robot_model/profile.hpp"
#include "mimic/safety_filter/config.hpp"
#include "mimic/safety_filter/target_check.hpp"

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

struct JumpResult {
  Verdict verdict = Verdict::accepted;  // accepted, joint_jump or cartesian_jump
  bool settled = false;  // a jump whose new level lasted: accept it afresh (through the ramp)
  std::string why;       // for a refused jump
};

class JumpDetector {
 public:
  JumpDetector() = default;
  // thresholds: per joint, in profile order (jump.joint_threshold_rad and its overrides).
  JumpDetector(const robot_model::RobotProfile& profile, const JumpConfig& cfg,
               std::vector<double> thresholds);

  // A stream that was stale starts afresh: no reference; joints never targeted are taken at
  // `where` (profile order) for the forward kinematics.
  void restart(const std::vector<double>& where);
  // A joint no target has named yet is where the robot is (the first joint_state).
  void place_untargeted(size_t joint, double q) {
    if (!ref_valid_[joint]) ref_full_[joint] = q;
  }
  // Checks a well-formed target (idx: profile index of each position) against the last accepted
  // one, and remembers it as the reference of the next target's consistency.
  JumpResult check(const std::vector<size_t>& idx, const std::vector<double>& positions);
  // The target check() passed (or settled) is the new jump reference.
  void accept(const std::vector<size_t>& idx, const std::vector<double>& positions);
  bool holding() const { return step_hold_; }  // a jump that persists
  const std::vector<std::string>& missing_chains() const { return tips_.missing(); }

 private:
  JumpConfig cfg_;
  std::vector<double> thr_;
  std::vector<std::string> names_;
  TipKinematics tips_;
  std::vector<double> ref_q_;  // previous well-formed target per joint (is a step consistent?)
  std::vector<char> ref_valid_;
  std::vector<double> acc_q_;  // last accepted target per joint (the jump reference)
  std::vector<char> acc_valid_;
  std::vector<Eigen::Vector3d> acc_tips_;
  bool acc_tips_valid_ = false;
  int step_frames_ = 0;           // consecutive rejected jumps, each consistent with the one before
  bool step_hold_ = false;        // a jump that persists: holding
  std::vector<double> ref_full_;  // full vector of the previous target (for FK)
  std::vector<Eigen::Vector3d> ref_tips_, new_tips_;
  bool ref_tips_valid_ = false;
  bool have_tips_ = false;  // the last check() computed the tips
  std::vector<double> scratch_full_;
};

}  // namespace mimic::safety_filter
