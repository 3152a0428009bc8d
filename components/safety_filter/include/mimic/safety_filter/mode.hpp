#pragma once
// The filter's operating mode (docs/safety.md, "Modes"), in priority order: e-stop > disabled >
// deadman > robot state > start-up > tracking hold > stale targets > following. One table holds,
// per mode, its name, the SafetyStatus code it reports, the intervention counted when it is
// entered and how its reason is written; evaluate_mode() is the priority order as a pure function.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "mimic/safety_filter/status.hpp"

namespace mimic::safety_filter {

enum class Mode : uint8_t {
  waiting_robot,   // no joint_state yet: nothing is published
  disabled,        // not enabled (start, after an e-stop reset): holding until an operator's enable
  waiting_target,  // no target yet: holding the start position
  following,
  holding,       // stale targets or untrustworthy tracking: stopped
  safe_posture,  // stale for longer: moving to the safe posture
  deadman,
  estop,
  robot_stale,  // joint_state stopped arriving: stopped
  count
};
constexpr size_t kModeCount = static_cast<size_t>(Mode::count);

// The figures a reason is written with (times in seconds).
struct ModeContext {
  double target_age_s = 0;  // since the last accepted target (0 before the first)
  double state_age_s = 0;   // since the last robot/joint_state
  std::string_view estop_source, estop_reason;
  std::string_view reset_by;  // who reset the last e-stop ("" = none since the last enable)
  std::string_view deadman_button;
  size_t live_pads = 0;
  std::string_view safe_posture;
  bool starting = false;  // within the start-up hold
  bool gate_hold = false;
  std::string_view gate_reason;
  bool step_hold = false;
  std::string_view reject_reason;  // the newest rejection
  // following only: what happened recently
  bool recent_reject = false;
  bool ramping = false;
  double ramp_elapsed_s = 0, ramp_time_s = 0;
  bool recent_limit = false;
  std::string_view limit_reason;
};

struct ModeRow {
  Mode mode;
  const char* name;
  uint8_t code;                  // SafetyStatus code (following: see mode_code)
  std::optional<Kind> on_entry;  // counted when the mode is entered (holding: not for the gate)
  std::string (*reason)(const ModeContext&);
};
const ModeRow& mode_row(Mode m);
const char* mode_name(Mode m);
// The code for a mode; following reports kRejected / kLimited after a recent intervention.
uint8_t mode_code(Mode m, const ModeContext& c);
std::string mode_reason(Mode m, const ModeContext& c);

// What the mode depends on, at one time.
struct ModeInputs {
  bool has_robot_state = false;
  bool estop_latched = false;
  bool enabled = false;
  bool deadman_released = false;  // the deadman applies and is not held
  bool robot_state_stale = false;
  bool starting = false;       // within the start-up hold
  bool has_target = false;     // a target was ever accepted
  bool tracking_hold = false;  // untrustworthy tracking, or a jump that persists
  int64_t target_age_ns = 0;   // since the last accepted target
  int64_t hold_after_ns = 0;
  int64_t safe_after_ns = 0;  // 0 = never
};
Mode evaluate_mode(const ModeInputs& in);

}  // namespace mimic::safety_filter
