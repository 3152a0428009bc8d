#pragma once
// What the filter reports: the SafetyStatus code and the intervention kinds it counts
// (SafetyStatus.counters, Health counters). No message types: the library needs none.
#include <cstddef>
#include <cstdint>

namespace mimic::safety_filter {

// SafetyStatus codes (idl/safety.idl SAFETY_*).
enum Code : uint8_t {
  kOk = 0,
  kLimited = 1,
  kRejected = 2,
  kHolding = 3,
  kStale = 4,
  kDeadman = 5,
  kEstopped = 6,
  kFault = 7,
};

// Intervention kinds; each has a counter.
enum class Kind : uint8_t {
  nan_rejected,             // target with NaN/inf
  robot_rejected,           // target for another robot profile
  name_rejected,            // target naming a joint the profile does not have
  malformed_rejected,       // sizes differ, no joints, a joint twice
  gate_rejected,            // low confidence / several persons (seed 002)
  jump_rejected,            // a joint moved more than its threshold since the previous target
  cartesian_jump_rejected,  // a chain tip moved more than the threshold (seed 003)
  kalman_bounded,           // the Kalman estimate was projected onto the bounds
  clip_position,            // command clipped at a position limit
  clip_velocity,            // ... at the velocity limit or the measured-state window
  clip_acceleration,        // ... by the acceleration limit (or braking before a limit)
  limit_override,           // the hard limits conflicted: the position won (never expected)
  step_reengaged,  // a rejected jump that lasted (jump.settle_frames): accepted through the ramp
  goal_braked,     // braked so as not to overshoot the recent targets (limits.goal_overshoot_rad)
  stale_hold,      // targets stale: holding
  safe_posture,    // targets stale longer: moving to the safe posture
  deadman,         // deadman released (or its gamepad went silent)
  estop,           // e-stop engaged
  joint_state_stale,     // robot/joint_state stale: holding
  joint_state_rejected,  // joint_state for another robot, missing joints, NaN
  walk_rejected,         // walk target for another robot or with NaN/inf
  walk_clipped,          // walk target clipped to the speed limits
  fault,                 // a non-finite command was computed (never expected)
  count
};
constexpr size_t kKindCount = static_cast<size_t>(Kind::count);
const char* kind_name(Kind k);

}  // namespace mimic::safety_filter
