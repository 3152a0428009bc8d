#include "mimic/safety_filter/mode.hpp"

#include <spdlog/fmt/fmt.h>

namespace mimic::safety_filter {
namespace {

std::string following_reason(const ModeContext& c) {
  if (c.recent_reject) return fmt::format("rejected: {}", c.reject_reason);
  if (c.ramping)
    return fmt::format("activation ramp {:.2f}/{:.2f} s", c.ramp_elapsed_s, c.ramp_time_s);
  if (c.recent_limit) return fmt::format("limited: {}", c.limit_reason);
  return "following";
}

constexpr ModeRow kModeTable[kModeCount] = {
    {Mode::waiting_robot, "waiting_robot", kStale, std::nullopt,
     [](const ModeContext&) -> std::string {
       return "waiting for robot/joint_state (nothing is commanded)";
     }},
    {Mode::disabled, "disabled", kHolding, std::nullopt,
     [](const ModeContext& c) -> std::string {
       if (!c.reset_by.empty())
         return fmt::format("e-stop reset by {}: holding until an operator's enable", c.reset_by);
       return "not enabled: holding until an operator's enable (safety_estop --set action=enable)";
     }},
    {Mode::waiting_target, "waiting_target", kHolding, std::nullopt,
     [](const ModeContext& c) -> std::string {
       if (c.starting) return "starting: holding the start position";
       return "waiting for the first joint_target: holding the start position";
     }},
    {Mode::following, "following", kOk, std::nullopt, following_reason},
    {Mode::holding, "holding", kHolding, Kind::stale_hold,
     [](const ModeContext& c) -> std::string {
       if (c.gate_hold) return fmt::format("{}: holding", c.gate_reason);
       if (c.step_hold) return fmt::format("rejected: {}", c.reject_reason);
       return fmt::format("no fresh joint_target for {:.2f} s: holding", c.target_age_s);
     }},
    {Mode::safe_posture, "safe_posture", kStale, Kind::safe_posture,
     [](const ModeContext& c) -> std::string {
       return fmt::format("no fresh joint_target for {:.2f} s: moving to posture '{}'",
                          c.target_age_s, c.safe_posture);
     }},
    {Mode::deadman, "deadman", kDeadman, Kind::deadman,
     [](const ModeContext& c) -> std::string {
       return fmt::format("deadman '{}' released{}: holding", c.deadman_button,
                          c.live_pads == 0 ? " (no live gamepad)" : "");
     }},
    // counted by the latch when it engages (an e-stop restored at start counts too)
    {Mode::estop, "estop", kEstopped, std::nullopt,
     [](const ModeContext& c) -> std::string {
       return fmt::format("e-stop engaged{}{}{}{}; holding the measured position until a reset",
                          c.estop_source.empty() ? "" : " by ", c.estop_source,
                          c.estop_reason.empty() ? "" : ": ", c.estop_reason);
     }},
    {Mode::robot_stale, "robot_stale", kStale, Kind::joint_state_stale,
     [](const ModeContext& c) -> std::string {
       return fmt::format("robot/joint_state stale for {:.2f} s: holding", c.state_age_s);
     }},
};

constexpr bool table_in_mode_order() {
  for (size_t i = 0; i < kModeCount; ++i) {
    if (static_cast<size_t>(kModeTable[i].mode) != i) return false;
  }
  return true;
}
static_assert(table_in_mode_order(), "kModeTable: one row per Mode, in Mode order");

}  // namespace

const ModeRow& mode_row(Mode m) {
  const auto i = static_cast<size_t>(m);
  return kModeTable[i < kModeCount ? i : static_cast<size_t>(Mode::waiting_robot)];
}

const char* mode_name(Mode m) {
  return static_cast<size_t>(m) < kModeCount ? mode_row(m).name : "?";
}

uint8_t mode_code(Mode m, const ModeContext& c) {
  if (m != Mode::following) return mode_row(m).code;
  if (c.recent_reject) return kRejected;
  if (c.ramping || c.recent_limit) return kLimited;
  return kOk;
}

std::string mode_reason(Mode m, const ModeContext& c) { return mode_row(m).reason(c); }

Mode evaluate_mode(const ModeInputs& in) {
  if (!in.has_robot_state) return Mode::waiting_robot;
  if (in.estop_latched) return Mode::estop;
  if (!in.enabled) return Mode::disabled;
  if (in.deadman_released) return Mode::deadman;
  if (in.robot_state_stale) return Mode::robot_stale;
  if (!in.has_target || in.starting) return Mode::waiting_target;
  if (in.tracking_hold) return Mode::holding;
  if (in.safe_after_ns > 0 && in.target_age_ns > in.safe_after_ns) return Mode::safe_posture;
  if (in.target_age_ns > in.hold_after_ns) return Mode::holding;
  return Mode::following;
}

}  // namespace mimic::safety_filter
