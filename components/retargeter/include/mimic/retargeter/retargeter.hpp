#pragma once
// The retargeter's logic, without DDS: operator input -> joint targets of one robot, by the
// per-joint mappings of a mapping file. Allocation-free per sample after construction.
#include <Eigen/Geometry>
#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mimic/retargeter/body_input.hpp"
#include "mimic/retargeter/hand_ik.hpp"
#include "mimic/retargeter/joint_map.hpp"
#include "mimic/retargeter/mapping.hpp"
#include "mimic/robot_model/profile.hpp"

namespace mimic::retargeter {

// Joint targets in profile order; set[i] says whether joint i was produced this sample.
struct Targets {
  std::vector<double> q;
  std::vector<uint8_t> set;
  void reset(size_t n) {
    q.assign(n, 0.0);
    set.assign(n, 0);
  }
  void clear() { std::fill(set.begin(), set.end(), 0); }
  size_t count() const;
};

struct GamepadInput {
  uint32_t buttons = 0;
  float left_x = 0, left_y = 0, right_x = 0, right_y = 0, left_trigger = 0, right_trigger = 0;
  float axis(const std::string& name) const;
};

// A learned per-joint model: features (kFeatureCount, see body_input.hpp) -> joint value.
// Implemented by the learning library (libs/learning); the retargeter only calls it.
class LearnedJoints {
 public:
  virtual ~LearnedJoints() = default;
  // Joint names it predicts.
  virtual std::vector<std::string> joints() const = 0;
  // Predicts every joint from one feature sample; out[k] for joints()[k] (NaN if unavailable).
  virtual void predict(const std::array<double, kFeatureCount>& features,
                       std::vector<double>& out) = 0;
};

struct RetargeterStats {
  uint64_t body_samples = 0, skeleton_samples = 0, incomplete_inputs = 0, ik_solves = 0,
           ik_failures = 0;
};

// Index of the ankle's hip/knee partners: a NAO-style leg ("L"/"R" + HipPitch, KneePitch, HipRoll).
struct LegJoints {
  std::optional<size_t> hip_pitch, knee_pitch, hip_roll;
};
LegJoints leg_joints(const robot_model::RobotProfile& p, Side side);

class Retargeter {
 public:
  Retargeter(const robot_model::RobotProfile& profile, Mapping mapping,
             std::unique_ptr<LearnedJoints> learned = nullptr);
  ~Retargeter();

  const robot_model::RobotProfile& profile() const { return profile_; }
  const Mapping& mapping() const { return mapping_; }
  size_t joint_count() const { return profile_.joints().size(); }

  // body_pose / skeleton mappings (and hand IK) of one sample; joints it can compute are set.
  void map_body(const BodyInput& in, Targets& out);
  // headset mappings; q is the head orientation relative to the reference (operator frame).
  void map_headset(const Eigen::Quaterniond& q, Targets& out);
  // gamepad mappings (wrist rate, hand triggers); dt_s since the previous gamepad mapping.
  void map_gamepad(const GamepadInput& pad, double dt_s, Targets& out);
  // derived joints (feet parallel, copies); call after the others.
  void map_derived(Targets& out);

  // Hand tracking (seed 003 method 3) starts from the robot's current joints.
  void start_hands(const std::vector<double>& current_q);
  void stop_hands();
  bool hands_tracking() const;
  // Hand targets of the last map_body (chain base frame), for robot/hand_target.
  const std::optional<Eigen::Isometry3d>& hand_goal(Side s) const {
    return hand_goal_[s == Side::left ? 0 : 1];
  }
  // Sets the current joint values integrators start from (stick-rate joints).
  void set_current(const std::vector<double>& q);
  void reset_deadbands();
  const RetargeterStats& stats() const { return stats_; }

 private:
  struct Compiled {
    size_t index;
    JointSource src;
    JointMap map;
    std::optional<size_t> a,
        b;  // derived: partner joints (hip pitch + knee pitch, hip roll, copied joint)
  };
  struct Hand {
    std::unique_ptr<ChainIk> ik;
    HandFollower follower;
    std::vector<double> q;  // last solution (chain order)
  };
  std::vector<Compiled> compile(const std::map<std::string, JointSource>& group);
  void set(Compiled& c, double value, Targets& out);

  const robot_model::RobotProfile& profile_;
  Mapping mapping_;
  std::unique_ptr<LearnedJoints> learned_;
  std::vector<size_t> learned_index_;  // profile index of each learned joint
  std::vector<double> learned_out_;
  std::vector<Compiled> body_, skeleton_, headset_, gamepad_, derived_;
  std::vector<double> current_;  // integrator state (stick_rate)
  std::array<double, 2> last_elbow_yaw_{0, 0};
  std::array<Hand, 2> hands_;
  std::array<std::optional<Eigen::Isometry3d>, 2> hand_goal_;
  std::array<double, kFeatureCount> features_{};
  RetargeterStats stats_;
};

}  // namespace mimic::retargeter
