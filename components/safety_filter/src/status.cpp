#include "mimic/safety_filter/status.hpp"

namespace mimic::safety_filter {

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::nan_rejected: return "nan_rejected";
    case Kind::robot_rejected: return "robot_rejected";
    case Kind::name_rejected: return "name_rejected";
    case Kind::malformed_rejected: return "malformed_rejected";
    case Kind::gate_rejected: return "gate_rejected";
    case Kind::jump_rejected: return "jump_rejected";
    case Kind::cartesian_jump_rejected: return "cartesian_jump_rejected";
    case Kind::kalman_bounded: return "kalman_bounded";
    case Kind::clip_position: return "clip_position";
    case Kind::clip_velocity: return "clip_velocity";
    case Kind::clip_acceleration: return "clip_acceleration";
    case Kind::limit_override: return "limit_override";
    case Kind::step_reengaged: return "step_reengaged";
    case Kind::goal_braked: return "goal_braked";
    case Kind::stale_hold: return "stale_hold";
    case Kind::safe_posture: return "safe_posture";
    case Kind::deadman: return "deadman";
    case Kind::estop: return "estop";
    case Kind::joint_state_stale: return "joint_state_stale";
    case Kind::joint_state_rejected: return "joint_state_rejected";
    case Kind::walk_rejected: return "walk_rejected";
    case Kind::walk_clipped: return "walk_clipped";
    case Kind::fault: return "fault";
    case Kind::count: break;
  }
  return "?";
}

}  // namespace mimic::safety_filter
