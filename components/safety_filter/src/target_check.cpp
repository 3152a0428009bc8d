#include "mimic/safety_filter/target_check.hpp"

#include <spdlog/fmt/fmt.h>

#include <cmath>

namespace mimic::safety_filter {

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::accepted: return "accepted";
    case Verdict::wrong_robot: return "wrong_robot";
    case Verdict::malformed: return "malformed";
    case Verdict::unknown_joint: return "unknown_joint";
    case Verdict::non_finite: return "non_finite";
    case Verdict::gate: return "gate";
    case Verdict::joint_jump: return "joint_jump";
    case Verdict::cartesian_jump: return "cartesian_jump";
  }
  return "?";
}

TargetCheck::TargetCheck(std::string robot, std::vector<std::string> joint_names, GateConfig gate)
    : robot_(std::move(robot)), joints_(std::move(joint_names)), gate_(gate) {
  seen_.assign(joints_.size(), 0);
}

bool TargetCheck::map_names(const std::vector<std::string>& names, std::string* unknown) {
  if (names == names_) return true;
  const size_t n = joints_.size();
  std::vector<size_t> idx(names.size());
  std::fill(seen_.begin(), seen_.end(), 0);
  for (size_t k = 0; k < names.size(); ++k) {
    size_t found = n;
    for (size_t i = 0; i < n; ++i) {
      if (joints_[i] == names[k]) {
        found = i;
        break;
      }
    }
    if (found == n) {
      *unknown = names[k];
      return false;
    }
    if (seen_[found]) {
      unknown->clear();  // a joint twice
      return false;
    }
    seen_[found] = 1;
    idx[k] = found;
  }
  names_ = names;
  idx_ = std::move(idx);
  return true;
}

Verdict TargetCheck::check(const TargetView& t, Rejection& out) {
  auto refuse = [&out](Verdict v, Kind k, std::string why) {
    out = Rejection{v, k, std::move(why)};
    return v;
  };
  if (t.robot != robot_) {
    return refuse(
        Verdict::wrong_robot, Kind::robot_rejected,
        fmt::format("joint_target for robot '{}', this filter drives '{}'", t.robot, robot_));
  }
  const size_t m = t.names.size();
  if (m == 0 || t.positions.size() != m || (!t.velocities.empty() && t.velocities.size() != m)) {
    return refuse(Verdict::malformed, Kind::malformed_rejected,
                  fmt::format("joint_target with {} names, {} positions, {} velocities", m,
                              t.positions.size(), t.velocities.size()));
  }
  std::string unknown;
  if (!map_names(t.names, &unknown)) {
    if (unknown.empty()) {
      return refuse(Verdict::malformed, Kind::malformed_rejected,
                    "joint_target names a joint twice");
    }
    return refuse(
        Verdict::unknown_joint, Kind::name_rejected,
        fmt::format("joint_target names '{}', which is not a joint of {}", unknown, robot_));
  }
  for (size_t k = 0; k < m; ++k) {
    const bool bad_v = !t.velocities.empty() && !(std::fabs(t.velocities[k]) <= kAbsurdValue);
    if (!(std::fabs(t.positions[k]) <= kAbsurdValue) || bad_v) {  // also false for NaN
      return refuse(
          Verdict::non_finite, Kind::nan_rejected,
          fmt::format("joint_target with a non-finite or absurd (beyond {:g}) value for {}",
                      kAbsurdValue, t.names[k]));
    }
  }
  if (!std::isfinite(t.tracking_confidence)) {
    return refuse(Verdict::non_finite, Kind::nan_rejected,
                  "joint_target with a non-finite tracking_confidence");
  }
  return Verdict::accepted;
}

Verdict TargetCheck::gate(const TargetView& t, Rejection& out) const {
  if (!gate_.enabled) return Verdict::accepted;
  const bool low = t.tracking_confidence < gate_.min_confidence;
  const bool many = t.persons_in_view > static_cast<uint32_t>(gate_.max_persons);
  if (!low && !many) return Verdict::accepted;
  out.verdict = Verdict::gate;
  out.kind = Kind::gate_rejected;
  out.why = many ? fmt::format("tracking untrustworthy: {} persons in view (max {})",
                               t.persons_in_view, gate_.max_persons)
                 : fmt::format("tracking untrustworthy: confidence {:.2f} < {:.2f}",
                               t.tracking_confidence, gate_.min_confidence);
  return Verdict::gate;
}

}  // namespace mimic::safety_filter
