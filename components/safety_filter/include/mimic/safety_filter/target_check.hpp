#pragma once
// The first stage of the chain: a joint_target is checked before anything uses it (docs/safety.md
// "Targets"): the robot it is for, its sizes, its joint names (mapped to profile order, cached
// while the names do not change), finite and sane values; then the tracking gate (seed 002):
// targets from low-confidence or multi-person tracking are refused and the filter holds.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "mimic/safety_filter/config.hpp"
#include "mimic/safety_filter/status.hpp"

namespace mimic::safety_filter {

enum class Verdict : uint8_t {
  accepted,
  wrong_robot,
  malformed,
  unknown_joint,
  non_finite,
  gate,
  joint_jump,
  cartesian_jump,
};
const char* verdict_name(Verdict v);

struct TargetView {
  std::string_view robot;
  const std::vector<std::string>& names;
  const std::vector<double>& positions;
  const std::vector<double>& velocities;
  double tracking_confidence = 1.0;
  uint32_t persons_in_view = 1;
  int64_t source_stamp_ns = 0;
  uint8_t mode = 0;  // JointTarget.mode (MODE_*): whether the deadman applies (deadman.modes)
};

// A refused target: the counter it goes to and why, in words.
struct Rejection {
  Verdict verdict = Verdict::accepted;
  Kind kind = Kind::malformed_rejected;
  std::string why;
};

// |value| beyond this is garbage, not a joint angle (rad, m, rad/s).
inline constexpr double kAbsurdValue = 1000.0;

class TargetCheck {
 public:
  TargetCheck() = default;
  TargetCheck(std::string robot, std::vector<std::string> joint_names, GateConfig gate);

  // Robot, sizes, names, values. accepted: indices() maps the target's joints to profile order.
  Verdict check(const TargetView& t, Rejection& out);
  // The tracking gate (after check()); accepted when disabled.
  Verdict gate(const TargetView& t, Rejection& out) const;
  // Profile index of each joint of the last target check() accepted.
  const std::vector<size_t>& indices() const { return idx_; }

 private:
  bool map_names(const std::vector<std::string>& names, std::string* unknown);

  std::string robot_;
  std::vector<std::string> joints_;  // profile order
  GateConfig gate_;
  std::vector<std::string> names_;  // the names idx_ was made for
  std::vector<size_t> idx_;
  std::vector<char> seen_;
};

}  // namespace mimic::safety_filter
